#include "ilme/character/import.hpp"

#include <algorithm>
#include <glm/gtc/matrix_transform.hpp>
#include <sstream>

#include "character_import_support.hpp"

namespace ilme::character {

namespace {

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::string listOf(const std::vector<std::string>& names, std::size_t most = 12) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < most; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > most) out += ", ... (" + std::to_string(names.size()) + " in all)";
  return out.empty() ? "none" : out;
}

}  // namespace

std::vector<std::string> LoadedCharacter::boneNames() const {
  std::vector<std::string> names;
  for (const Bone& b : character.skeleton.bones) names.push_back(b.name);
  return names;
}

std::vector<std::string> LoadedCharacter::morphNames() const {
  std::vector<std::string> names;
  for (const MorphMesh& m : morph_meshes) {
    for (const std::string& t : m.targets) {
      if (std::find(names.begin(), names.end(), t) == names.end()) names.push_back(t);
    }
  }
  return names;
}

std::string LoadedCharacter::brief() const {
  std::ostringstream out;
  out << path.filename().string() << ": " << character.skeleton.bones.size() << " nodes, "
      << character.parts.size() << " mesh parts, " << character.triangleCount() << " triangles, "
      << morphNames().size() << " morph targets, " << character.materials.size() << " materials, "
      << images << " images, " << animations << " animations";
  if (!notes.empty()) out << "; " << notes.size() << (notes.size() == 1 ? " note" : " notes");
  return out.str();
}

NodeRest decompose(const glm::dmat4& m) {
  NodeRest rest;
  rest.translation = glm::dvec3(m[3]);
  glm::dmat3 basis(m);
  for (int c = 0; c < 3; ++c) {
    rest.scale[c] = glm::length(basis[c]);
    if (rest.scale[c] > 0.0) basis[c] /= rest.scale[c];
  }
  if (glm::determinant(basis) < 0.0) {
    rest.scale.x = -rest.scale.x;
    basis[0] = -basis[0];
  }
  rest.rotation = glm::normalize(glm::quat_cast(basis));
  return rest;
}

void finishImport(LoadedCharacter& loaded, const ImportOptions& options) {
  const std::string file = loaded.path.string();
  Character& c = loaded.character;
  if (c.parts.empty() || c.triangleCount() == 0) {
    std::string why;
    for (const std::string& n : loaded.notes) why += "; " + n;
    throw InputError(file + ": the model has no mesh Ilme can show (" +
                     std::to_string(c.skeleton.bones.size()) + " nodes, no triangles" + why +
                     "); export the character with its mesh");
  }
  if (options.require_rig && !loaded.skinned && loaded.morphNames().empty()) {
    throw InputError(file +
                     ": the model has neither a skeleton its mesh is bound to nor morph "
                     "targets, so nothing can move its face (it has " +
                     std::to_string(c.parts.size()) + " mesh parts and the nodes " +
                     listOf(loaded.boneNames()) +
                     "); export it with its armature or its blendshapes");
  }
  if (c.materials.empty()) c.materials.push_back(Material{"default"});
  throwIfInvalid(c.validate(), file);
}

LoadedCharacter fromCharacter(const Character& character, const std::string& name) {
  LoadedCharacter out;
  out.path = name;
  out.character = character;
  for (const Bone& b : character.skeleton.bones) {
    out.bone_node.push_back(-1);
    out.file_rest.push_back({b.rest_translation_m, b.rest_rotation, b.rest_scale});
  }
  const std::vector<std::string> morphs = character.morphNames();
  if (!morphs.empty()) {
    MorphMesh mesh;
    mesh.name = character.name;
    mesh.targets = morphs;
    mesh.default_weights.assign(morphs.size(), 0.0f);
    out.morph_meshes.push_back(std::move(mesh));
  }
  out.skinned = true;
  return out;
}

LoadedCharacter loadCharacter(const std::filesystem::path& path, const ImportOptions& options) {
  const std::string ext = lower(path.extension().string());
  if (!std::filesystem::is_regular_file(path)) {
    throw InputError(path.string() + ": no such character file; check the path");
  }
  if (ext == ".glb" || ext == ".gltf" || ext == ".vrm") return loadGltfCharacter(path, options);
  if (ext == ".fbx" || ext == ".dae" || ext == ".obj" || ext == ".blend" || ext == ".x" ||
      ext == ".3ds" || ext == ".ms3d" || ext == ".b3d") {
    return loadAssimpCharacter(path, options);
  }
  throw InputError(path.string() + ": '" + ext +
                   "' is not a character format Ilme reads; give a .glb, .gltf, .vrm, .fbx or "
                   ".dae file");
}

}  // namespace ilme::character
