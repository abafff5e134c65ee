// Loading the animator's own character: glTF 2.0 (.glb, .gltf) and VRM 0.x / 1.0 (.vrm, a glTF)
// through tinygltf, FBX and Collada (.fbx, .dae) through assimp, into a Character in Ilme's head
// frame (character.hpp: +X the actor's left, +Y up, +Z forward, metres).
//
// What comes in: every node as a bone (so meshes, skins and the file's own animations keep their
// places; parents before children), the meshes' triangles as parts with positions and normals in
// the model frame at rest (skinned meshes through their inverse bind matrices), up to four joint
// weights per vertex (unskinned meshes bound to their node), morph targets with their names
// (glTF: mesh.extras.targetNames, else the primitive's; assimp: the anim meshes' names), materials
// with base colour and the base-colour texture's encoded bytes (embedded or beside the file).
// Units: glTF and VRM are metres; FBX uses its UnitScaleFactor (centimetres by default), Collada
// its <unit>. Axes: glTF and VRM 1.0 face +Z with +Y up (Ilme's frame); VRM 0.x faces -Z, so
// `head_from_model` turns it half a turn about +Y; FBX's UpAxis / FrontAxis are applied.
//
// What it cannot use is named in `notes` and left out while the rest loads: an extension it does
// not know, a mesh compressed with Draco or meshopt (not decodable here), a primitive that is not
// triangles, a texture file that is missing. A file that is not a model, a model with no mesh, or
// one with neither bones nor morph targets is an InputError naming the file and what it has.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "ilme/character/character.hpp"

namespace ilme::character {

enum class CharacterFormat { gltf, vrm0, vrm1, fbx, collada, other };

// One source mesh with morph targets: which bone (node) holds it, which parts came from it, and
// its morph target names in the file's order (a glTF weights channel lists them in this order).
struct MorphMesh {
  std::string name;
  int mesh = -1;                       // the glTF mesh index (or assimp's), -1 when unknown
  std::vector<int> bones;              // indices into skeleton.bones of the nodes that show it
  std::vector<std::string> targets;    // its morph target names, in order
  std::vector<float> default_weights;  // mesh.weights, or zeros
};

// A node's transform as the file has it (its own frame, before any conversion).
struct NodeRest {
  glm::dvec3 translation{0.0};
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};
  glm::dvec3 scale{1.0};
};

// One of the file's own animations as assimp reads it (FBX, Collada; a glTF keeps its own in the
// file), on the skeleton's bones: per channel the node's local translation and rotation keys as
// the file has them, the root's axis and unit conversion applied, times in seconds.
struct FileAnimation {
  struct Channel {
    int bone = -1;  // index into skeleton.bones
    std::vector<double> translation_times_s;
    std::vector<glm::dvec3> translations;
    std::vector<double> rotation_times_s;
    std::vector<glm::dquat> rotations;
  };
  std::string name;
  std::vector<Channel> channels;
};

struct LoadedCharacter {
  std::filesystem::path path;
  CharacterFormat format = CharacterFormat::other;
  Character character;
  // Rotation taking model-frame directions into the head frame (identity unless the file faces
  // another way; VRM 0.x: half a turn about +Y). The character's data is already converted.
  glm::dquat head_from_model{1.0, 0.0, 0.0, 0.0};
  std::vector<MorphMesh> morph_meshes;
  // glTF node index per skeleton bone (-1 for assimp files) and the node's own transform.
  std::vector<int> bone_node;
  std::vector<NodeRest> file_rest;
  // Humanoid bone names from VRM (e.g. "head" -> "J_Bip_C_Head"), when the file has them.
  std::map<std::string, std::string> humanoid;
  std::vector<std::string> notes;              // what was left out or is missing, one sentence each
  std::size_t animations = 0;                  // the file's own animations
  std::vector<FileAnimation> file_animations;  // assimp formats only (see FileAnimation)
  std::size_t images = 0;                      // images the file declares
  bool skinned = false;                        // some mesh is bound to a skeleton

  // Bone names in skeleton order; morph target names over all meshes (first-seen order).
  std::vector<std::string> boneNames() const;
  std::vector<std::string> morphNames() const;
  std::string brief() const;  // "RobotExpressive.glb: 43 bones, 3 morph targets, ..."
};

struct ImportOptions {
  // Refuse a model with neither bones (other than the mesh nodes) nor morph targets; default on.
  bool require_rig = true;
};

// Loads by extension (.glb, .gltf, .vrm, .fbx, .dae, .obj ...). Throws InputError naming the file.
LoadedCharacter loadCharacter(const std::filesystem::path& path, const ImportOptions& options = {});

// A Character made in memory (Ilme's default head) as a LoadedCharacter named `name`; its data is
// already in the head frame. The export writes it from the Character.
LoadedCharacter fromCharacter(const Character& character, const std::string& name);

// The two readers (loadCharacter picks one by extension).
LoadedCharacter loadGltfCharacter(const std::filesystem::path& path, const ImportOptions& options);
LoadedCharacter loadAssimpCharacter(const std::filesystem::path& path,
                                    const ImportOptions& options);

}  // namespace ilme::character
