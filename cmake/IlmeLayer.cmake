# Helpers shared by every layer, test and benchmark target.

option(ILME_WERROR "Treat compiler warnings in Ilme's own code as errors (CI turns it on)" OFF)

# Warnings for our own code (not for third-party headers, which come in as SYSTEM). The flags are
# GCC's and Clang's; other compilers get their own warning level.
function(ilme_warnings target)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow=local
      -Wnon-virtual-dtor -Wno-missing-field-initializers)
  elseif(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow-uncaptured-local
      -Wnon-virtual-dtor -Wno-missing-field-initializers)
  elseif(MSVC)
    target_compile_options(${target} PRIVATE /W4)
  endif()
  if(ILME_WERROR)
    if(MSVC)
      target_compile_options(${target} PRIVATE /WX)
    else()
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
endfunction()

# ilme_layer(NAME DEPS dep...): the static library ilme_NAME from every .cpp in this folder.
# Public headers live in include/ilme/NAME/; private ones beside the sources.
function(ilme_layer name)
  cmake_parse_arguments(L "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
  file(GLOB headers CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/include/ilme/${name}/*.hpp"
       "${CMAKE_CURRENT_SOURCE_DIR}/*.hpp")
  if(NOT sources)
    # A layer whose code is not written yet: an interface target, so its users still link.
    add_library(ilme_${name} INTERFACE)
    target_include_directories(ilme_${name} INTERFACE "${PROJECT_SOURCE_DIR}/include")
    target_link_libraries(ilme_${name} INTERFACE ${L_DEPS})
    return()
  endif()
  add_library(ilme_${name} STATIC ${sources} ${headers})
  target_include_directories(ilme_${name}
    PUBLIC "${PROJECT_SOURCE_DIR}/include"
    PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(ilme_${name} PUBLIC ${L_DEPS})
  ilme_warnings(ilme_${name})
endfunction()
