# What `cmake --install` puts where (prefix-relative, GNU layout), and the .deb CPack builds from
# it (scripts/package.sh). An installed `ilme` finds share/ilme/assets from its own location
# (src/model/assets.cpp): nothing of the source or build tree is compiled into it.

# The program and its assets.
install(TARGETS ilme RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
install(DIRECTORY "${ILME_BUILD_ASSETS_DIR}/" DESTINATION "${CMAKE_INSTALL_DATADIR}/ilme/assets")

# The desktop: a menu entry that opens the studio (and project files and videos through "Open
# with"), the project file's MIME type, and the icon, drawn as SVG with PNGs rendered from it.
set(ilme_packaging "${PROJECT_SOURCE_DIR}/packaging")
install(FILES "${ilme_packaging}/ilme.desktop" DESTINATION "${CMAKE_INSTALL_DATADIR}/applications")
install(FILES "${ilme_packaging}/ilme-project.xml"
        DESTINATION "${CMAKE_INSTALL_DATADIR}/mime/packages")
install(FILES "${ilme_packaging}/icons/ilme.svg"
        DESTINATION "${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps")
foreach(size 32 48 128 256)
  install(FILES "${ilme_packaging}/icons/ilme-${size}.png"
          DESTINATION "${CMAKE_INSTALL_DATADIR}/icons/hicolor/${size}x${size}/apps"
          RENAME ilme.png)
endforeach()

# The man page, generated from `ilme --help` and every command's --help (gzip -9n, as Debian
# installs man pages).
find_program(GZIP_PROGRAM gzip REQUIRED)
set(ilme_man "${PROJECT_BINARY_DIR}/man/ilme.1")
add_custom_command(OUTPUT "${ilme_man}" "${ilme_man}.gz"
  COMMAND ${CMAKE_COMMAND} -DILME=$<TARGET_FILE:ilme> -DVERSION=${PROJECT_VERSION}
          -DOUTPUT=${ilme_man} -P "${PROJECT_SOURCE_DIR}/cmake/ManPage.cmake"
  COMMAND "${GZIP_PROGRAM}" -9nkf "${ilme_man}"
  DEPENDS ilme "${PROJECT_SOURCE_DIR}/cmake/ManPage.cmake"
  COMMENT "Generating the man page ilme.1 from ilme --help")
add_custom_target(ilme_man ALL DEPENDS "${ilme_man}" "${ilme_man}.gz")
install(FILES "${ilme_man}.gz" DESTINATION "${CMAKE_INSTALL_MANDIR}/man1")

# The documentation.
install(FILES "${PROJECT_SOURCE_DIR}/README.md" DESTINATION "${CMAKE_INSTALL_DOCDIR}")
install(DIRECTORY "${PROJECT_SOURCE_DIR}/docs/" DESTINATION "${CMAKE_INSTALL_DOCDIR}")

# The .deb. Its dependencies are the Debian runtime packages of the libraries `ilme` links
# (dpkg-shlibdeps finds them), plus what it loads at run time without linking: Qt's platform
# plugins (the studio's window) and the GStreamer plugins Qt Multimedia plays sound through.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME ilme)
set(CPACK_PACKAGE_VENDOR "Ilme")
set(CPACK_PACKAGE_CONTACT "Ilme developers <ilme@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "facial motion capture studio for indie game developers")
set(CPACK_PACKAGE_DESCRIPTION
  "Ilme turns a helmet-phone recording of a face with reflective markers into facial and head "
  "animation for a game character: a Qt studio and headless commands (ilme --help), and the "
  "ilme-runtime library (headers, static library and CMake package) that plays the animation "
  "in a game in sync with its audio.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "qt6-qpa-plugins, gstreamer1.0-plugins-base, gstreamer1.0-plugins-good")
# The runtime's CMake package finds GLM (header-only) when a game builds against it.
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "libglm-dev")
include(CPack)
