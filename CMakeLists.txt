# Ilme: facial motion capture studio for indie game developers.
# One executable (`ilme`), one static library per stage (see docs/architecture.md).
cmake_minimum_required(VERSION 3.25)
project(ilme VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(ILME_BUILD_TESTS "Build the Catch2 test suite" ON)
option(ILME_BUILD_BENCH "Build the benchmark commands in bench/" ON)
option(ILME_FUZZ "Build the libFuzzer targets in fuzz/ (Clang; scripts/fuzz.sh)" OFF)
# Sanitizers for the whole build, e.g. address,undefined (scripts/test.sh --sanitize).
set(ILME_SANITIZE "" CACHE STRING "Sanitizers to build everything with, e.g. address,undefined")
if(ILME_SANITIZE)
  add_compile_options(-fsanitize=${ILME_SANITIZE} -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${ILME_SANITIZE})
endif()
if(ILME_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ILME_FUZZ needs Clang (libFuzzer): configure with "
      "-DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14, or run scripts/fuzz.sh")
  endif()
  # Everything is instrumented for coverage and checked by ASan and UBSan; only the fuzz targets
  # link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# The full real recordings in ../shared/data are read by bench/ only (the tests use the excerpts
# in tests/data); a benchmark says so when they are absent.
set(ILME_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Real recordings read by the benchmarks in bench/ (read-only, never copied into the tree)")

find_package(Threads REQUIRED)
find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets Multimedia Test)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET
  libavformat libavcodec libavutil libswscale libswresample)
find_package(glm REQUIRED)
# Debian's libirrlicht-dev ships neither a pkg-config file nor a CMake config.
find_library(IRRLICHT_LIBRARY NAMES Irrlicht REQUIRED)
find_path(IRRLICHT_INCLUDE_DIR NAMES irrlicht/irrlicht.h REQUIRED)
add_library(Irrlicht::Irrlicht UNKNOWN IMPORTED)
set_target_properties(Irrlicht::Irrlicht PROPERTIES
  IMPORTED_LOCATION "${IRRLICHT_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${IRRLICHT_INCLUDE_DIR}")

include(GNUInstallDirs)
include(cmake/IlmeLayer.cmake)
include(cmake/IlmeAssets.cmake)

# The runtime installs its library, headers and CMake package with Ilme (src/runtime).
set(ILME_RUNTIME_INSTALL ON CACHE BOOL "Install ilme-runtime's library, headers and CMake package")
# Layers, in dependency order: a layer may use those listed before it, never those after.
set(ILME_LAYERS model filters media markers sensors rig runtime animation character synth export
    preview pipeline studio)
foreach(layer IN LISTS ILME_LAYERS)
  if(EXISTS "${PROJECT_SOURCE_DIR}/src/${layer}/CMakeLists.txt")
    add_subdirectory(src/${layer})
  endif()
endforeach()
add_subdirectory(src/app)

if(ILME_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ILME_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# A game-side example: plays an animation file through the runtime from a handed-in clock.
add_subdirectory(examples/runtime_player)
if(ILME_FUZZ)
  add_subdirectory(fuzz)
endif()

# cmake --install and the .deb (scripts/package.sh).
include(cmake/IlmeInstall.cmake)
