# One Catch2 executable per layer (tests/LAYER/*.cpp), each test case registered with CTest.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(ilme_catch_main STATIC catch_main.cpp)
target_link_libraries(ilme_catch_main PUBLIC Catch2::Catch2)

# ilme_test(LAYER DEPS dep... [ENV var=value...]): test_LAYER from tests/LAYER/*.cpp.
function(ilme_test layer)
  cmake_parse_arguments(T "" "" "DEPS;ENV" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp")
  if(NOT sources)
    return()
  endif()
  add_executable(test_${layer} ${sources})
  target_link_libraries(test_${layer} PRIVATE ilme_catch_main ${T_DEPS})
  add_dependencies(test_${layer} ilme)
  target_include_directories(test_${layer} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_definitions(test_${layer} PRIVATE
    ILME_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    ILME_ASSETS_DIR="${ILME_BUILD_ASSETS_DIR}"
    ILME_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ILME_BINARY="$<TARGET_FILE:ilme>")
  ilme_warnings(test_${layer})
  catch_discover_tests(test_${layer} TEST_PREFIX "${layer}: "
    PROPERTIES ENVIRONMENT "QT_QPA_PLATFORM=offscreen;${T_ENV}")
endfunction()

foreach(layer IN LISTS ILME_LAYERS ITEMS app)
  if(TARGET ilme_${layer} OR layer STREQUAL "app")
    set(deps)
    if(TARGET ilme_${layer})
      set(deps ilme_${layer})
    endif()
    ilme_test(${layer} DEPS ${deps})
  endif()
endforeach()
# The studio's click-throughs use QTest (keyClick for the shortcuts, qWaitForWindowActive).
if(TARGET test_studio)
  target_link_libraries(test_studio PRIVATE Qt6::Test)
endif()

# The export-onto-character tests read the written .glb back with tinygltf (an independent
# reader).
if(TARGET test_export)
  find_package(TinyGLTF REQUIRED)
  target_link_libraries(test_export PRIVATE TinyGLTF::TinyGLTF)
endif()
