// The default head's 52 ARKit morph targets, made from its own rig: each shape is the skin's
// offset under a pose of the face bones at the extent the Live Link export counts as 1.0
// (LiveLinkOptions' defaults), so driving the morphs and driving the bones look alike; the eye
// shapes close, widen and turn the eyeballs about their centres.
#include <algorithm>
#include <cmath>
#include <glm/gtc/quaternion.hpp>

#include "ilme/character/default_head.hpp"
#include "ilme/model/rotation.hpp"

namespace ilme::character {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct BoneMove {
  const char* bone;
  glm::dvec3 translation_m{0.0};
  EulerDeg rotation{0.0, 0.0, 0.0};  // yaw, pitch, roll
};

// An eye shape: which eye (+1 the actor's left, +X; -1 right; 0 both), vertical scale about the
// eye's centre, and a turn (yaw, pitch).
struct EyeMove {
  int side = 0;
  double vertical_scale = 1.0;
  double yaw_deg = 0.0;
  double pitch_deg = 0.0;
};

struct Shape {
  const char* name;
  std::vector<BoneMove> bones;
  std::vector<EyeMove> eyes;
};

const std::vector<Shape>& shapes() {
  // +X is the actor's left; "out" for the left corner is +X. Pitch > 0 opens the jaw.
  static const std::vector<Shape> kShapes = {
      {"EyeBlinkLeft", {}, {{1, 0.08}}},
      {"EyeLookDownLeft", {}, {{1, 1.0, 0.0, 25.0}}},
      {"EyeLookInLeft", {}, {{1, 1.0, -25.0, 0.0}}},
      {"EyeLookOutLeft", {}, {{1, 1.0, 25.0, 0.0}}},
      {"EyeLookUpLeft", {}, {{1, 1.0, 0.0, -25.0}}},
      {"EyeSquintLeft", {{"cheek_left", {0.0, 0.002, 0.0}}}, {{1, 0.55}}},
      {"EyeWideLeft", {}, {{1, 1.2}}},
      {"EyeBlinkRight", {}, {{-1, 0.08}}},
      {"EyeLookDownRight", {}, {{-1, 1.0, 0.0, 25.0}}},
      {"EyeLookInRight", {}, {{-1, 1.0, 25.0, 0.0}}},
      {"EyeLookOutRight", {}, {{-1, 1.0, -25.0, 0.0}}},
      {"EyeLookUpRight", {}, {{-1, 1.0, 0.0, -25.0}}},
      {"EyeSquintRight", {{"cheek_right", {0.0, 0.002, 0.0}}}, {{-1, 0.55}}},
      {"EyeWideRight", {}, {{-1, 1.2}}},
      {"JawForward", {{"jaw", {0.0, 0.0, 0.006}}}, {}},
      {"JawRight", {{"jaw", {}, {-8.0, 0.0, 0.0}}}, {}},
      {"JawLeft", {{"jaw", {}, {8.0, 0.0, 0.0}}}, {}},
      {"JawOpen", {{"jaw", {}, {0.0, 25.0, 0.0}}}, {}},
      {"MouthClose", {{"lip_lower", {0.0, 0.012, 0.0}}, {"lip_upper", {0.0, -0.006, 0.0}}}, {}},
      {"MouthFunnel", {{"lip_upper", {0.0, 0.0, 0.006}}, {"lip_lower", {0.0, 0.0, 0.006}}}, {}},
      {"MouthPucker",
       {{"mouth_left", {-0.006, 0.0, 0.002}}, {"mouth_right", {0.006, 0.0, 0.002}}},
       {}},
      {"MouthRight",
       {{"mouth_left", {-0.006, 0.0, 0.0}},
        {"mouth_right", {-0.006, 0.0, 0.0}},
        {"lip_upper", {-0.004, 0.0, 0.0}},
        {"lip_lower", {-0.004, 0.0, 0.0}}},
       {}},
      {"MouthLeft",
       {{"mouth_left", {0.006, 0.0, 0.0}},
        {"mouth_right", {0.006, 0.0, 0.0}},
        {"lip_upper", {0.004, 0.0, 0.0}},
        {"lip_lower", {0.004, 0.0, 0.0}}},
       {}},
      {"MouthSmileLeft", {{"mouth_left", {0.003, 0.008, 0.0}}}, {}},
      {"MouthSmileRight", {{"mouth_right", {-0.003, 0.008, 0.0}}}, {}},
      {"MouthFrownLeft", {{"mouth_left", {0.0, -0.006, 0.0}}}, {}},
      {"MouthFrownRight", {{"mouth_right", {0.0, -0.006, 0.0}}}, {}},
      {"MouthDimpleLeft", {{"mouth_left", {0.003, 0.0, -0.003}}}, {}},
      {"MouthDimpleRight", {{"mouth_right", {-0.003, 0.0, -0.003}}}, {}},
      {"MouthStretchLeft", {{"mouth_left", {0.008, -0.002, 0.0}}}, {}},
      {"MouthStretchRight", {{"mouth_right", {-0.008, -0.002, 0.0}}}, {}},
      {"MouthRollLower", {{"lip_lower", {0.0, 0.002, -0.004}}}, {}},
      {"MouthRollUpper", {{"lip_upper", {0.0, -0.002, -0.004}}}, {}},
      {"MouthShrugLower", {{"lip_lower", {0.0, 0.004, 0.002}}, {"chin", {0.0, 0.003, 0.0}}}, {}},
      {"MouthShrugUpper", {{"lip_upper", {0.0, 0.003, 0.001}}}, {}},
      {"MouthPressLeft", {{"mouth_left", {-0.002, -0.002, 0.0}}}, {}},
      {"MouthPressRight", {{"mouth_right", {0.002, -0.002, 0.0}}}, {}},
      {"MouthLowerDownLeft", {{"lip_lower", {0.002, -0.005, 0.0}}}, {}},
      {"MouthLowerDownRight", {{"lip_lower", {-0.002, -0.005, 0.0}}}, {}},
      {"MouthUpperUpLeft", {{"lip_upper", {0.002, 0.005, 0.0}}}, {}},
      {"MouthUpperUpRight", {{"lip_upper", {-0.002, 0.005, 0.0}}}, {}},
      {"BrowDownLeft",
       {{"brow_left_inner", {-0.001, -0.006, 0.0}}, {"brow_left_outer", {0.0, -0.006, 0.0}}},
       {}},
      {"BrowDownRight",
       {{"brow_right_inner", {0.001, -0.006, 0.0}}, {"brow_right_outer", {0.0, -0.006, 0.0}}},
       {}},
      {"BrowInnerUp",
       {{"brow_left_inner", {0.0, 0.008, 0.0}}, {"brow_right_inner", {0.0, 0.008, 0.0}}},
       {}},
      {"BrowOuterUpLeft", {{"brow_left_outer", {0.0, 0.008, 0.0}}}, {}},
      {"BrowOuterUpRight", {{"brow_right_outer", {0.0, 0.008, 0.0}}}, {}},
      {"CheekPuff",
       {{"cheek_left", {0.005, 0.0, 0.002}}, {"cheek_right", {-0.005, 0.0, 0.002}}},
       {}},
      {"CheekSquintLeft", {{"cheek_left", {0.0, 0.006, 0.0}}}, {}},
      {"CheekSquintRight", {{"cheek_right", {0.0, 0.006, 0.0}}}, {}},
      {"NoseSneerLeft",
       {{"cheek_left", {-0.001, 0.004, 0.001}}, {"lip_upper", {0.001, 0.002, 0.0}}},
       {}},
      {"NoseSneerRight",
       {{"cheek_right", {0.001, 0.004, 0.001}}, {"lip_upper", {-0.001, 0.002, 0.0}}},
       {}},
      {"TongueOut", {{"jaw", {}, {0.0, 10.0, 0.0}}, {"lip_lower", {0.0, -0.002, 0.004}}}, {}},
  };
  return kShapes;
}

}  // namespace

const std::vector<std::string>& defaultHeadMorphNames() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> names;
    for (const Shape& s : shapes()) names.emplace_back(s.name);
    return names;
  }();
  return kNames;
}

void addArkitMorphs(Character& head) {
  const Skeleton& skeleton = head.skeleton;
  // The eyes' centres: the middle of each side's eye parts.
  glm::dvec3 eye_min[2] = {glm::dvec3(1e9), glm::dvec3(1e9)};
  glm::dvec3 eye_max[2] = {glm::dvec3(-1e9), glm::dvec3(-1e9)};
  const auto is_eye = [&](const Part& p) {
    const std::string& m = head.materials.at(static_cast<std::size_t>(p.material)).name;
    return m == "eye_white" || m == "iris";
  };
  for (const Part& p : head.parts) {
    if (!is_eye(p)) continue;
    for (const Vertex& v : p.vertices) {
      const int side = v.position_m.x > 0.0f ? 0 : 1;
      eye_min[side] = glm::min(eye_min[side], glm::dvec3(v.position_m));
      eye_max[side] = glm::max(eye_max[side], glm::dvec3(v.position_m));
    }
  }
  const glm::dvec3 eye_centre[2] = {0.5 * (eye_min[0] + eye_max[0]),
                                    0.5 * (eye_min[1] + eye_max[1])};
  for (const Shape& shape : shapes()) {
    Pose pose;
    pose.bones.resize(skeleton.bones.size());
    for (const BoneMove& move : shape.bones) {
      const std::optional<int> b = skeleton.find(move.bone);
      if (!b) continue;
      pose.bones[static_cast<std::size_t>(*b)].translation_m = move.translation_m;
      pose.bones[static_cast<std::size_t>(*b)].rotation = quatFromEuler(move.rotation);
    }
    for (std::size_t p = 0; p < head.parts.size(); ++p) {
      Part& part = head.parts[p];
      MorphTarget morph;
      morph.name = shape.name;
      morph.position_deltas_m.assign(part.vertices.size(), glm::vec3(0.0f));
      if (!shape.bones.empty()) {
        const std::vector<glm::vec3> posed = skinPositions(head, p, pose);
        for (std::size_t i = 0; i < posed.size(); ++i) {
          morph.position_deltas_m[i] = posed[i] - part.vertices[i].position_m;
        }
      }
      if (!shape.eyes.empty() && is_eye(part)) {
        for (const EyeMove& eye : shape.eyes) {
          const glm::dquat turn = quatFromEuler({eye.yaw_deg, eye.pitch_deg, 0.0});
          for (std::size_t i = 0; i < part.vertices.size(); ++i) {
            const glm::dvec3 v(part.vertices[i].position_m);
            const int side = v.x > 0.0 ? 1 : -1;
            if (eye.side != 0 && eye.side != side) continue;
            const glm::dvec3& c = eye_centre[side > 0 ? 0 : 1];
            glm::dvec3 moved = c + turn * (v - c);
            moved.y = c.y + (moved.y - c.y) * eye.vertical_scale;
            morph.position_deltas_m[i] += glm::vec3(moved - v);
          }
        }
      }
      const bool moves = std::any_of(morph.position_deltas_m.begin(), morph.position_deltas_m.end(),
                                     [](const glm::vec3& d) { return glm::length(d) > 1e-7f; });
      if (moves) part.morphs.push_back(std::move(morph));
    }
  }
}

}  // namespace ilme::character
