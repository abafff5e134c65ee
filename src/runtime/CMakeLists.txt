# The runtime library a game links: C++17, the standard library and GLM only (no Qt, OpenCV or
# FFmpeg). Usable from Ilme's build and, through add_subdirectory, from a game's own CMake.
file(GLOB runtime_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
if(NOT runtime_sources)
  add_library(ilme_runtime INTERFACE)
  target_include_directories(ilme_runtime INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}/../../include")
  target_link_libraries(ilme_runtime INTERFACE glm::glm)
  return()
endif()
add_library(ilme_runtime STATIC ${runtime_sources})
target_include_directories(ilme_runtime PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/../../include")
target_link_libraries(ilme_runtime PUBLIC glm::glm)
