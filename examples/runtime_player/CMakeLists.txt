# A console example of a game using Ilme's runtime: loads an animation file and plays a take from
# a clock it is handed (the way a game hands the audio clock), printing bone values.
#
# Standalone, as a game would:   cmake -S examples/runtime_player -B build && cmake --build build
#   (pulls the runtime in with add_subdirectory; -DRUNTIME_PLAYER_USE_PACKAGE=ON uses an installed
#   ilme-runtime package instead: find_package(ilme-runtime), CMAKE_PREFIX_PATH pointing at it).
# Inside Ilme's build it reuses the ilme_runtime target.
cmake_minimum_required(VERSION 3.16)
project(runtime_player LANGUAGES CXX)

option(RUNTIME_PLAYER_USE_PACKAGE "Use an installed ilme-runtime package" OFF)
if(RUNTIME_PLAYER_USE_PACKAGE)
  find_package(ilme-runtime 1 REQUIRED)
elseif(NOT TARGET ilme::runtime)
  add_subdirectory("${CMAKE_CURRENT_SOURCE_DIR}/../../src/runtime"
                   "${CMAKE_CURRENT_BINARY_DIR}/ilme_runtime")
endif()

add_executable(runtime_player main.cpp)
set_target_properties(runtime_player PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_link_libraries(runtime_player PRIVATE ilme::runtime)
