#include "ilme/character/character.hpp"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <sstream>

namespace ilme::character {

const std::vector<std::string>& defaultRigBones() {
  static const std::vector<std::string> kBones = {"neck",
                                                  "head",
                                                  "brow_right_inner",
                                                  "brow_right_outer",
                                                  "brow_left_inner",
                                                  "brow_left_outer",
                                                  "cheek_left",
                                                  "cheek_right",
                                                  "lip_upper",
                                                  "mouth_left",
                                                  "mouth_right",
                                                  "jaw",
                                                  "lip_lower",
                                                  "chin"};
  return kBones;
}

std::optional<int> Skeleton::find(std::string_view name) const {
  for (std::size_t i = 0; i < bones.size(); ++i) {
    if (bones[i].name == name) return static_cast<int>(i);
  }
  return std::nullopt;
}

std::vector<std::string> Skeleton::missing(const std::vector<std::string>& required) const {
  std::vector<std::string> out;
  for (const std::string& name : required) {
    if (!find(name)) out.push_back(name);
  }
  return out;
}

namespace {

glm::dmat4 localMatrix(const glm::dvec3& translation, const glm::dquat& rotation) {
  return glm::translate(glm::dmat4(1.0), translation) * glm::mat4_cast(rotation);
}

}  // namespace

std::vector<glm::dmat4> Skeleton::restModelFromBone() const {
  return posedModelFromBone(*this, Pose{});
}

std::vector<glm::dmat4> posedModelFromBone(const Skeleton& skeleton, const Pose& pose) {
  std::vector<glm::dmat4> out(skeleton.bones.size());
  for (std::size_t i = 0; i < skeleton.bones.size(); ++i) {
    const Bone& bone = skeleton.bones[i];
    glm::dvec3 translation = bone.rest_translation_m;
    glm::dquat rotation = bone.rest_rotation;
    if (i < pose.bones.size()) {
      translation += pose.bones[i].translation_m;
      rotation = rotation * glm::normalize(pose.bones[i].rotation);
    }
    glm::dmat4 local = localMatrix(translation, rotation);
    if (bone.rest_scale != glm::dvec3(1.0)) local = glm::scale(local, bone.rest_scale);
    out[i] = bone.parent < 0 ? local : out[static_cast<std::size_t>(bone.parent)] * local;
  }
  return out;
}

std::size_t Character::vertexCount() const {
  std::size_t n = 0;
  for (const Part& part : parts) n += part.vertices.size();
  return n;
}

std::size_t Character::triangleCount() const {
  std::size_t n = 0;
  for (const Part& part : parts) n += part.triangles.size();
  return n;
}

std::vector<std::string> Character::morphNames() const {
  std::vector<std::string> names;
  for (const Part& part : parts) {
    for (const MorphTarget& m : part.morphs) {
      if (std::find(names.begin(), names.end(), m.name) == names.end()) names.push_back(m.name);
    }
  }
  return names;
}

Status Character::validate() const {
  std::ostringstream out;
  const auto& bones = skeleton.bones;
  if (bones.empty()) return Status::invalid("character '" + name + "' has no bones");
  for (std::size_t i = 0; i < bones.size(); ++i) {
    if (bones[i].name.empty()) return Status::invalid("bone " + std::to_string(i) + " has no name");
    if (bones[i].parent >= static_cast<int>(i)) {
      return Status::invalid("bone '" + bones[i].name + "' comes before its parent");
    }
    if (skeleton.find(bones[i].name) != static_cast<int>(i)) {
      return Status::invalid("bone name '" + bones[i].name + "' is used twice");
    }
  }
  for (const Part& part : parts) {
    if (part.material < 0 || part.material >= static_cast<int>(materials.size())) {
      return Status::invalid("part '" + part.name + "' has no material " +
                             std::to_string(part.material));
    }
    for (std::size_t v = 0; v < part.vertices.size(); ++v) {
      const Vertex& vertex = part.vertices[v];
      float sum = 0.0f;
      for (int k = 0; k < 4; ++k) {
        if (vertex.weights[k] < 0.0f) {
          return Status::invalid("part '" + part.name + "' vertex " + std::to_string(v) +
                                 " has a negative weight");
        }
        if (vertex.weights[k] > 0.0f && vertex.joints[k] >= bones.size()) {
          return Status::invalid("part '" + part.name + "' vertex " + std::to_string(v) +
                                 " names bone " + std::to_string(vertex.joints[k]));
        }
        sum += vertex.weights[k];
      }
      if (std::abs(sum - 1.0f) > 1e-5f) {
        return Status::invalid("part '" + part.name + "' vertex " + std::to_string(v) +
                               " has weights summing to " + std::to_string(sum));
      }
      if (std::abs(glm::length(vertex.normal) - 1.0f) > 1e-3f) {
        return Status::invalid("part '" + part.name + "' vertex " + std::to_string(v) +
                               " has a normal that is not unit length");
      }
    }
    for (const MorphTarget& m : part.morphs) {
      if (m.position_deltas_m.size() != part.vertices.size() ||
          (!m.normal_deltas.empty() && m.normal_deltas.size() != part.vertices.size())) {
        return Status::invalid("part '" + part.name + "' morph target '" + m.name + "' has " +
                               std::to_string(m.position_deltas_m.size()) + " offsets for " +
                               std::to_string(part.vertices.size()) + " vertices");
      }
    }
    for (const auto& triangle : part.triangles) {
      for (std::uint32_t index : triangle) {
        if (index >= part.vertices.size()) {
          return Status::invalid("part '" + part.name + "' has a triangle with vertex " +
                                 std::to_string(index) + " of " +
                                 std::to_string(part.vertices.size()));
        }
      }
    }
  }
  return Status::ok();
}

std::vector<glm::vec3> skinPositions(const Character& character, std::size_t part_index,
                                     const Pose& pose) {
  const std::vector<glm::dmat4> rest = character.skeleton.restModelFromBone();
  const std::vector<glm::dmat4> posed = posedModelFromBone(character.skeleton, pose);
  std::vector<glm::dmat4> skin(rest.size());
  for (std::size_t i = 0; i < rest.size(); ++i) skin[i] = posed[i] * glm::inverse(rest[i]);
  const Part& part = character.parts.at(part_index);
  std::vector<glm::vec3> out;
  out.reserve(part.vertices.size());
  for (const Vertex& vertex : part.vertices) {
    glm::dvec4 sum(0.0);
    const glm::dvec4 p(glm::dvec3(vertex.position_m), 1.0);
    for (int k = 0; k < 4; ++k) {
      if (vertex.weights[k] <= 0.0f) continue;
      sum += static_cast<double>(vertex.weights[k]) * (skin[vertex.joints[k]] * p);
    }
    out.emplace_back(glm::vec3(glm::dvec3(sum)));
  }
  return out;
}

std::vector<glm::vec3> morphedPositions(const Part& part,
                                        const std::vector<std::pair<std::string, float>>& weights) {
  std::vector<glm::vec3> out;
  out.reserve(part.vertices.size());
  for (const Vertex& v : part.vertices) out.push_back(v.position_m);
  for (const auto& [name, weight] : weights) {
    if (weight == 0.0f) continue;
    for (const MorphTarget& m : part.morphs) {
      if (m.name != name) continue;
      for (std::size_t i = 0; i < out.size(); ++i) out[i] += weight * m.position_deltas_m[i];
    }
  }
  return out;
}

}  // namespace ilme::character
