# The `ilme` executable: the studio when started without a command, else one headless command.
file(GLOB app_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_executable(ilme ${app_sources})
set(app_layers)
foreach(layer IN LISTS ILME_LAYERS)
  if(TARGET ilme_${layer})
    list(APPEND app_layers ilme_${layer})
  endif()
endforeach()
target_link_libraries(ilme PRIVATE ${app_layers} Qt6::Core)
target_compile_definitions(ilme PRIVATE ILME_VERSION="${PROJECT_VERSION}"
  ILME_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
ilme_warnings(ilme)
set_target_properties(ilme PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
