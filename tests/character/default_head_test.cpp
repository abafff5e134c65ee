#include "ilme/character/default_head.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <set>

#include "ilme/model/rotation.hpp"

using namespace ilme::character;

namespace {

const Part& part(const Character& c, const std::string& name) {
  for (const Part& p : c.parts) {
    if (p.name == name) return p;
  }
  FAIL("no part " << name);
  throw;
}

std::string parentOf(const Skeleton& s, const std::string& bone) {
  const int parent = s.bones[*s.find(bone)].parent;
  return parent < 0 ? "" : s.bones[parent].name;
}

Pose poseWith(const Skeleton& s, const std::string& bone, const BonePose& bone_pose) {
  Pose pose;
  pose.bones.resize(s.bones.size());
  pose.bones[*s.find(bone)] = bone_pose;
  return pose;
}

}  // namespace

TEST_CASE("the default head has exactly the rig's bones under the right parents") {
  const Character head = makeDefaultHead();
  std::vector<std::string> names;
  for (const Bone& b : head.skeleton.bones) names.push_back(b.name);
  CHECK(names == defaultRigBones());
  CHECK(parentOf(head.skeleton, "neck").empty());
  CHECK(parentOf(head.skeleton, "head") == "neck");
  for (const char* bone :
       {"brow_right_inner", "brow_right_outer", "brow_left_inner", "brow_left_outer", "cheek_left",
        "cheek_right", "lip_upper", "mouth_left", "mouth_right", "jaw"}) {
    CHECK(parentOf(head.skeleton, bone) == "head");
  }
  CHECK(parentOf(head.skeleton, "lip_lower") == "jaw");
  CHECK(parentOf(head.skeleton, "chin") == "jaw");
}

TEST_CASE("the default head is a mesh of 1.5k to 3k triangles with valid, normalized weights") {
  const Character head = makeDefaultHead();
  INFO(head.validate().message());
  CHECK(head.validate().isOk());
  CHECK(head.triangleCount() >= 1500);
  CHECK(head.triangleCount() <= 3000);
  std::set<std::string> parts;
  for (const Part& p : head.parts) parts.insert(p.name);
  CHECK(parts == std::set<std::string>{"skin", "lips", "eye_white", "iris", "mouth"});
  for (const Part& p : head.parts) {
    for (const Vertex& v : p.vertices) {
      float sum = 0.0f;
      for (float w : v.weights) sum += w;
      REQUIRE(sum == Approx(1.0f).margin(1e-5));
    }
  }
}

TEST_CASE("the actor's left side of the default head is at +X and the face looks toward +Z") {
  const Character head = makeDefaultHead();
  const auto model = head.skeleton.restModelFromBone();
  const auto x_of = [&](const char* bone) { return model[*head.skeleton.find(bone)][3].x; };
  CHECK(x_of("brow_left_inner") > 0.0);
  CHECK(x_of("brow_left_outer") > x_of("brow_left_inner"));
  CHECK(x_of("cheek_left") > 0.0);
  CHECK(x_of("mouth_left") > 0.0);
  CHECK(x_of("brow_right_inner") < 0.0);
  CHECK(x_of("cheek_right") < 0.0);
  CHECK(x_of("mouth_right") < 0.0);
  // The nose tip is the skin's frontmost point, in the middle of the face.
  const Part& skin = part(head, "skin");
  const Vertex front = *std::max_element(
      skin.vertices.begin(), skin.vertices.end(),
      [](const Vertex& a, const Vertex& b) { return a.position_m.z < b.position_m.z; });
  CHECK(front.position_m.x == Approx(0.0).margin(1e-6));
  CHECK(front.position_m.y > 0.15);
  CHECK(front.position_m.y < 0.18);
}

TEST_CASE("every triangle of the skin faces away from the head's vertical axis") {
  const Character head = makeDefaultHead();
  const Part& skin = part(head, "skin");
  for (const auto& t : skin.triangles) {
    const glm::vec3 a = skin.vertices[t[0]].position_m, b = skin.vertices[t[1]].position_m,
                    c = skin.vertices[t[2]].position_m;
    const glm::vec3 centroid = (a + b + c) / 3.0f;
    const glm::vec3 outward = centroid - glm::vec3(0.0f, centroid.y, -0.005f);
    REQUIRE(glm::dot(glm::cross(b - a, c - a), outward) > 0.0f);
  }
}

TEST_CASE("opening the jaw parts the lips: the lower lip drops, the upper lip stays") {
  const Character head = makeDefaultHead();
  BonePose open;
  open.rotation = ilme::quatFromEuler({0.0, 15.0, 0.0});  // positive about +X opens
  const Pose pose = poseWith(head.skeleton, "jaw", open);
  const std::size_t lips =
      static_cast<std::size_t>(std::find_if(head.parts.begin(), head.parts.end(),
                                            [](const Part& p) { return p.name == "lips"; }) -
                               head.parts.begin());
  const auto rest = skinPositions(head, lips, {});
  const auto moved = skinPositions(head, lips, pose);
  double upper_max_move = 0.0, lower_min_drop = 1.0;
  int upper = 0, lower = 0;
  for (std::size_t i = 0; i < rest.size(); ++i) {
    if (std::abs(rest[i].x) > 0.01) continue;  // the middle of the lips
    if (rest[i].y > 0.139) {
      ++upper;
      upper_max_move = std::max<double>(upper_max_move, glm::length(moved[i] - rest[i]));
    } else if (rest[i].y < 0.131) {
      ++lower;
      lower_min_drop = std::min<double>(lower_min_drop, rest[i].y - moved[i].y);
    }
  }
  REQUIRE(upper > 0);
  REQUIRE(lower > 0);
  CHECK(upper_max_move < 0.001);
  // The lower lip is about 0.1 m from the hinge: 15 degrees drop it by about 2.5 cm.
  CHECK(lower_min_drop > 0.015);
}

TEST_CASE("a face bone moves only the skin around it") {
  const Character head = makeDefaultHead();
  BonePose raise;
  raise.translation_m = {0.0, 0.01, 0.0};
  const auto rest = skinPositions(head, 0, {});
  const auto moved = skinPositions(head, 0, poseWith(head.skeleton, "brow_left_outer", raise));
  const glm::dvec3 bone =
      head.skeleton.restModelFromBone()[*head.skeleton.find("brow_left_outer")][3];
  double near_max = 0.0, far_max = 0.0;
  for (std::size_t i = 0; i < rest.size(); ++i) {
    const double move = glm::length(moved[i] - rest[i]);
    const double distance = glm::length(glm::dvec3(rest[i]) - bone);
    if (distance < 0.006) near_max = std::max(near_max, move);
    if (distance > 0.05) far_max = std::max(far_max, move);
  }
  CHECK(near_max > 0.006);
  CHECK(far_max < 1e-4);
}

TEST_CASE("the default head is the same every time it is made") {
  const Character a = makeDefaultHead();
  const Character b = makeDefaultHead();
  REQUIRE(a.parts.size() == b.parts.size());
  for (std::size_t p = 0; p < a.parts.size(); ++p) {
    REQUIRE(a.parts[p].vertices.size() == b.parts[p].vertices.size());
    for (std::size_t v = 0; v < a.parts[p].vertices.size(); ++v) {
      REQUIRE(a.parts[p].vertices[v].position_m == b.parts[p].vertices[v].position_m);
      REQUIRE(a.parts[p].vertices[v].weights == b.parts[p].vertices[v].weights);
    }
  }
}

TEST_CASE("default head options outside their range are refused with the field's name") {
  DefaultHeadOptions options;
  options.segments = 4;
  CHECK_FALSE(options.validate().isOk());
  CHECK(options.validate().message().find("segments") != std::string::npos);
  CHECK_THROWS_AS(makeDefaultHead(options), ilme::InputError);
}
