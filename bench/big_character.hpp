// A generated character the size issue 13 asks the tools to handle: about 50,000 triangles, 52
// ARKit-named morph targets, 60 bones (character_bench, preview_bench).
#pragma once

#include <algorithm>
#include <string>

#include "ilme/character/character.hpp"
#include "ilme/rig/bindings.hpp"

namespace ilme::bench {

// A character of about 50,000 triangles: a grid face with 52 ARKit-named morph targets (each
// moving a patch) skinned to a chain of 60 bones.
inline character::Character bigCharacter() {
  character::Character c;
  c.name = "big";
  for (int b = 0; b < 60; ++b) {
    c.skeleton.bones.push_back({b == 58 ? "Neck" : (b == 59 ? "Head" : "bone_" + std::to_string(b)),
                                b - 1, glm::dvec3(0.0, b == 0 ? 0.0 : 0.03, 0.0)});
  }
  c.materials = {character::Material{"skin"}};
  character::Part part;
  part.name = "body";
  const int n = 159;  // (n-1)^2 * 2 ~ 50,000 triangles
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      character::Vertex v;
      v.position_m = {i * 0.01f - 0.8f, j * 0.0113f, 0.1f};
      const int bone = std::min(59, j * 60 / n);
      v.joints = {static_cast<std::uint16_t>(bone),
                  static_cast<std::uint16_t>(std::min(59, bone + 1)), 0, 0};
      v.weights = {0.7f, 0.3f, 0.0f, 0.0f};
      part.vertices.push_back(v);
    }
  }
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const auto a = static_cast<std::uint32_t>(j * n + i);
      part.triangles.push_back({a, a + 1, a + static_cast<std::uint32_t>(n)});
      part.triangles.push_back(
          {a + 1, a + static_cast<std::uint32_t>(n) + 1, a + static_cast<std::uint32_t>(n)});
    }
  }
  for (std::size_t m = 0; m < rig::arkitNames().size(); ++m) {
    character::MorphTarget t;
    t.name = rig::arkitNames()[m];
    t.position_deltas_m.assign(part.vertices.size(), glm::vec3(0.0f));
    for (std::size_t v = m * 400; v < m * 400 + 400 && v < part.vertices.size(); ++v) {
      t.position_deltas_m[v] = {0.0f, 0.0f, 0.01f};
    }
    part.morphs.push_back(std::move(t));
  }
  c.parts.push_back(std::move(part));
  return c;
}

}  // namespace ilme::bench
