ilme_layer(character DEPS ilme_model ilme_runtime)
# The animator's own character (import.hpp): glTF and VRM through tinygltf (it keeps more of the
# file: extras, extensions, morph target names), FBX and Collada through assimp.
find_package(TinyGLTF REQUIRED)
find_package(assimp 5.2 REQUIRED)
target_link_libraries(ilme_character PRIVATE TinyGLTF::TinyGLTF assimp::assimp)

# The default head as a .b3d (for Irrlicht and other engines), generated from code at build time
# into the build folder's assets (installed with them), so the repository holds no binary of
# unknown origin and the build writes nothing into the source tree.
add_executable(ilme_make_default_head tools/make_default_head.cpp)
target_link_libraries(ilme_make_default_head PRIVATE ilme_character)
ilme_warnings(ilme_make_default_head)
set(default_head_b3d "${ILME_BUILD_ASSETS_DIR}/models/default_head.b3d")
add_custom_command(OUTPUT "${default_head_b3d}"
  COMMAND ${CMAKE_COMMAND} -E make_directory "${ILME_BUILD_ASSETS_DIR}/models"
  COMMAND ilme_make_default_head "${default_head_b3d}"
  DEPENDS ilme_make_default_head
  COMMENT "Generating assets/models/default_head.b3d in the build folder")
add_custom_target(ilme_default_head_asset ALL DEPENDS "${default_head_b3d}")
