// A rigged character: skeleton, skinned mesh parts and materials, in the head frame of
// include/ilme/model/rotation.hpp (+X the actor's left, +Y up, +Z forward out of the face,
// right-handed, metres). The exporters (glTF, BVH) and the preview build on it; the default head
// (default_head.hpp) is one, made by code.
//
// Bones have a rest pose (a translation from the parent bone and a rotation, parent_from_bone).
// A Pose moves bones relative to rest the way the animation runtime does (thesis §11): the bone's
// local rotation is rest_rotation * pose.rotation, its local translation is rest_translation +
// pose.translation (in the parent's frame). Mesh vertices are bound to at most four bones with
// weights that sum to 1 (linear blend skinning, as glTF and Irrlicht do it).
#pragma once

#include <array>
#include <cstdint>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "ilme/model/status.hpp"

namespace ilme::character {

// The bones of Ilme's default rig, parents before children (the default head has exactly these).
// neck (root) -> head -> {brows, cheeks, lip_upper, mouth corners, jaw -> {lip_lower, chin}}.
const std::vector<std::string>& defaultRigBones();

struct Bone {
  std::string name;
  int parent = -1;                               // index into Skeleton::bones, -1 for the root
  glm::dvec3 rest_translation_m{0.0};            // from the parent's origin, in the parent's frame
  glm::dquat rest_rotation{1.0, 0.0, 0.0, 0.0};  // parent_from_bone at rest
  glm::dvec3 rest_scale{1.0};                    // an imported node's scale (1 for Ilme's rigs)
};

struct Skeleton {
  std::vector<Bone> bones;  // parents come before their children

  // Index of the bone with that name, or nullopt.
  std::optional<int> find(std::string_view name) const;
  // model_from_bone at rest for every bone (the inverse bind matrices are their inverses).
  std::vector<glm::dmat4> restModelFromBone() const;
  // The names of `required` that this skeleton lacks, in `required`'s order.
  std::vector<std::string> missing(const std::vector<std::string>& required) const;
};

// A bone's pose relative to rest (the runtime's BoneTransform, in doubles).
struct BonePose {
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};  // parent_from_bone relative to rest
  glm::dvec3 translation_m{0.0};            // offset from the rest position, parent's frame
};

// One BonePose per skeleton bone, in Skeleton::bones order; an empty Pose is the rest pose.
struct Pose {
  std::vector<BonePose> bones;
};

// model_from_bone of every bone in `pose` (rest where pose.bones is empty).
std::vector<glm::dmat4> posedModelFromBone(const Skeleton& skeleton, const Pose& pose);

// A metal-free, plastic-like surface (glTF metallic-roughness), optionally with a base-colour
// texture (an imported character's; the default head has none).
struct Material {
  std::string name;
  glm::dvec4 base_color{0.8, 0.8, 0.8, 1.0};   // linear RGBA, 0..1
  double roughness = 0.7;                      // 0 mirror .. 1 matte
  std::string base_color_image;                // the image's name or file, empty for none
  std::vector<std::uint8_t> base_color_bytes;  // the encoded image (PNG, JPEG), empty if missing
  std::string base_color_mime;                 // "image/png" or "image/jpeg"
};

struct Vertex {
  glm::vec3 position_m{0.0f};
  glm::vec3 normal{0.0f, 0.0f, 1.0f};                    // unit
  std::array<std::uint16_t, 4> joints{0, 0, 0, 0};       // bone indices
  std::array<float, 4> weights{1.0f, 0.0f, 0.0f, 0.0f};  // sum 1, unused slots 0
  glm::vec2 uv{0.0f};                                    // texture coordinates (glTF's TEXCOORD_0)
};

// A morph target (blendshape): per-vertex offsets of its part at weight 1, in the model frame.
// The shape at weights w is rest + sum_i w_i * offset_i (glTF morph targets), then skinned.
struct MorphTarget {
  std::string name;                          // e.g. "jawOpen"
  std::vector<glm::vec3> position_deltas_m;  // one per part vertex
  std::vector<glm::vec3> normal_deltas;      // one per part vertex, or empty
};

// Triangles wound counter-clockwise seen from outside (glTF's front face).
struct Part {
  std::string name;
  int material = 0;  // index into Character::materials
  std::vector<Vertex> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<MorphTarget> morphs;  // this part's morph targets (names unique within the part)
};

struct Character {
  std::string name;
  Skeleton skeleton;
  std::vector<Material> materials;
  std::vector<Part> parts;

  std::size_t vertexCount() const;
  std::size_t triangleCount() const;
  // The distinct morph target names over all parts, in first-seen order.
  std::vector<std::string> morphNames() const;
  // Checks bone parents, vertex joint indices, weight sums, normals and triangle indices;
  // names the part, vertex or bone that breaks a rule.
  Status validate() const;
};

// Linear blend skinning of one part's vertex positions under `pose` (model frame, metres).
std::vector<glm::vec3> skinPositions(const Character& character, std::size_t part,
                                     const Pose& pose);

// One part's rest positions with its morph targets blended in: rest + sum w * delta for each
// (name, weight) in `weights` that the part has (others are 0); weights of 0 cost nothing.
std::vector<glm::vec3> morphedPositions(const Part& part,
                                        const std::vector<std::pair<std::string, float>>& weights);

}  // namespace ilme::character
