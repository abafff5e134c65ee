# Benchmark commands: each prints figures and ratios measured in one run (see bench/README.md).
# They are never part of the test suite and never fail on timing.
file(GLOB bench_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
set(bench_layers)
foreach(layer IN LISTS ILME_LAYERS)
  if(TARGET ilme_${layer})
    list(APPEND bench_layers ilme_${layer})
  endif()
endforeach()
foreach(source IN LISTS bench_sources)
  get_filename_component(name "${source}" NAME_WE)
  add_executable(${name} "${source}")
  target_link_libraries(${name} PRIVATE ${bench_layers})
  target_compile_definitions(${name} PRIVATE ILME_BENCH_DATA="${ILME_SHARED_DATA_DIR}"
                                             ILME_SOURCE_TESTS="${PROJECT_SOURCE_DIR}/tests")
  ilme_warnings(${name})
endforeach()
