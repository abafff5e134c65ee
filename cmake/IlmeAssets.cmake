# The build folder's assets/: copies of the source's assets (marker layouts, rigs) beside the
# files the build generates (models/default_head.b3d, src/character), and the marker file that
# lets ilme::assetsDir() recognise the folder. It has the installed share/ilme/assets's layout, so
# `build/ilme` and the installed `ilme` read the same files; the source tree is never written.
set(ILME_BUILD_ASSETS_DIR "${PROJECT_BINARY_DIR}/assets")
file(GLOB_RECURSE ilme_source_assets CONFIGURE_DEPENDS RELATIVE "${PROJECT_SOURCE_DIR}/assets"
     "${PROJECT_SOURCE_DIR}/assets/*")
set(ilme_copied_assets)
foreach(asset IN LISTS ilme_source_assets)
  add_custom_command(OUTPUT "${ILME_BUILD_ASSETS_DIR}/${asset}"
    COMMAND ${CMAKE_COMMAND} -E copy_if_different "${PROJECT_SOURCE_DIR}/assets/${asset}"
            "${ILME_BUILD_ASSETS_DIR}/${asset}"
    DEPENDS "${PROJECT_SOURCE_DIR}/assets/${asset}"
    COMMENT "Copying assets/${asset} into the build folder")
  list(APPEND ilme_copied_assets "${ILME_BUILD_ASSETS_DIR}/${asset}")
endforeach()
file(CONFIGURE OUTPUT "${ILME_BUILD_ASSETS_DIR}/ilme-assets.txt"
  CONTENT "Ilme ${PROJECT_VERSION} assets: marker layouts, rigs and the default head.\n")
add_custom_target(ilme_assets ALL DEPENDS ${ilme_copied_assets})
