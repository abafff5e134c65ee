# The runtime library a game links: C++17, the standard library and GLM only (no Qt, OpenCV,
# FFmpeg, nor the rest of Ilme). Three ways to use it:
#  - inside Ilme's build (this folder is one of ILME_LAYERS);
#  - from a game's CMake:   add_subdirectory(path/to/ilme/src/runtime ilme_runtime)
#                           target_link_libraries(game PRIVATE ilme::runtime)
#  - installed:             cmake -S src/runtime -B build && cmake --install build --prefix P
#                           then find_package(ilme-runtime REQUIRED) and link ilme::runtime.
cmake_minimum_required(VERSION 3.16)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(ilme-runtime VERSION 1.0.0 LANGUAGES CXX)
  set(ilme_runtime_top_level ON)
else()
  set(ilme_runtime_top_level OFF)
endif()
option(ILME_RUNTIME_INSTALL "Install ilme-runtime's library, headers and CMake package"
       ${ilme_runtime_top_level})

if(NOT TARGET glm::glm)
  find_package(glm REQUIRED)
endif()

set(ilme_runtime_include "${CMAKE_CURRENT_SOURCE_DIR}/../../include")
file(GLOB ilme_runtime_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
file(GLOB ilme_runtime_headers CONFIGURE_DEPENDS "${ilme_runtime_include}/ilme/runtime/*.hpp")
add_library(ilme_runtime STATIC ${ilme_runtime_sources} ${ilme_runtime_headers})
add_library(ilme::runtime ALIAS ilme_runtime)
set_target_properties(ilme_runtime PROPERTIES
  CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF
  POSITION_INDEPENDENT_CODE ON EXPORT_NAME runtime OUTPUT_NAME ilme-runtime)
target_compile_features(ilme_runtime PUBLIC cxx_std_17)
target_include_directories(ilme_runtime PUBLIC
  "$<BUILD_INTERFACE:${ilme_runtime_include}>" "$<INSTALL_INTERFACE:include>")
target_link_libraries(ilme_runtime PUBLIC glm::glm)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(ilme_runtime PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
  if(ILME_WERROR)
    target_compile_options(ilme_runtime PRIVATE -Werror)
  endif()
endif()

if(ILME_RUNTIME_INSTALL)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  install(TARGETS ilme_runtime EXPORT ilme-runtime-targets
    ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}" LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}")
  install(FILES ${ilme_runtime_headers} DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/ilme/runtime")
  set(ilme_runtime_cmake_dir "${CMAKE_INSTALL_LIBDIR}/cmake/ilme-runtime")
  install(EXPORT ilme-runtime-targets NAMESPACE ilme:: DESTINATION "${ilme_runtime_cmake_dir}")
  file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/ilme-runtimeConfig.cmake"
    "include(CMakeFindDependencyMacro)\n"
    "find_dependency(glm)\n"
    "include(\"\${CMAKE_CURRENT_LIST_DIR}/ilme-runtime-targets.cmake\")\n")
  write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/ilme-runtimeConfigVersion.cmake"
    VERSION 1.0.0 COMPATIBILITY SameMajorVersion)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/ilme-runtimeConfig.cmake"
    "${CMAKE_CURRENT_BINARY_DIR}/ilme-runtimeConfigVersion.cmake"
    DESTINATION "${ilme_runtime_cmake_dir}")
endif()
