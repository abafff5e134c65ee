#include "ilme/rig/mapping.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <tuple>

#include "ilme/model/rotation.hpp"
#include "test_support.hpp"

using namespace ilme;
using namespace ilme::rig;

namespace {

// A normalized face clip: per frame, marker -> (x, y).
Clip faceClip(const std::vector<std::string>& markers,
              const std::vector<std::map<std::string, glm::dvec2>>& frames,
              std::int64_t step = 40) {
  std::vector<std::string> names;
  for (const auto& m : markers) names.insert(names.end(), {m + ".x", m + ".y", m + ".area"});
  Clip clip{ChannelLayout(names)};
  std::int64_t t = 0;
  for (const auto& values : frames) {
    Frame f(t, names.size());
    t += step;
    for (std::size_t i = 0; i < markers.size(); ++i) {
      const auto v = values.count(markers[i]) ? values.at(markers[i]) : glm::dvec2(0.0);
      f.set(3 * i, v.x);
      f.set(3 * i + 1, v.y);
      f.set(3 * i + 2, 40.0);
    }
    clip.append(f);
  }
  return clip;
}

glm::dvec3 translation(const Clip& bones, std::size_t frame, const std::string& bone) {
  const auto& l = bones.channels();
  const auto& v = bones[frame].values;
  return {v[l.index(bone + ".tx")], v[l.index(bone + ".ty")], v[l.index(bone + ".tz")]};
}

glm::dquat rotation(const Clip& bones, std::size_t frame, const std::string& bone) {
  const auto& l = bones.channels();
  const auto& v = bones[frame].values;
  return {v[l.index(bone + ".qw")], v[l.index(bone + ".qx")], v[l.index(bone + ".qy")],
          v[l.index(bone + ".qz")]};
}

// Degrees between two rotations (acos near 1 resolves about 2e-6 degrees).
double angleBetweenDeg(const glm::dquat& a, const glm::dquat& b) {
  const double d = std::min(1.0, std::abs(glm::dot(a, b)));
  return 2.0 * std::acos(d) * 180.0 / 3.14159265358979;
}

RigBone translateBone(const std::string& name, const std::string& source, glm::dvec2 scale) {
  RigBone b;
  b.bone = name;
  b.source = source;
  b.mode = BoneMode::translate;
  b.scale = scale;
  return b;
}

RigBone jawBone() {
  RigBone jaw;
  jaw.bone = "jaw";
  jaw.source = "chin";
  jaw.mode = BoneMode::rotate;
  jaw.stick_x = {1, 1.0};   // chin sideways -> about +Y
  jaw.stick_y = {0, -1.0};  // chin down (y < 0) -> positive about +X: opens
  jaw.scale = {6.0, 18.0};
  jaw.limits[0] = Range{-3.0, 25.0};
  return jaw;
}

}  // namespace

TEST_CASE("a translate bone moves by the stick value times its scale along its axes") {
  RigProfile rig;
  rig.bones = {translateBone("brow", "brow_left_a", {0.005, 0.008})};
  RigBone swapped = translateBone("odd", "brow_left_a", {0.01, 0.02});
  swapped.stick_x = {2, -1.0};  // stick x -> -Z
  swapped.stick_y = {0, 1.0};   // stick y -> +X
  rig.bones.push_back(swapped);
  const Clip face =
      faceClip({"brow_left_a"}, {{{"brow_left_a", {0.4, 0.5}}}, {{"brow_left_a", {3.0, 4.0}}}});
  const RigMapping m = mapToBones(rig, face);
  CHECK(m.bones.channels().names() ==
        std::vector<std::string>{"brow.tx", "brow.ty", "brow.tz", "odd.tx", "odd.ty", "odd.tz"});
  CHECK(translation(m.bones, 0, "brow").x == Approx(0.002));
  CHECK(translation(m.bones, 0, "brow").y == Approx(0.004));
  CHECK(translation(m.bones, 0, "brow").z == 0.0);
  CHECK(translation(m.bones, 0, "odd").z == Approx(-0.004));
  CHECK(translation(m.bones, 0, "odd").x == Approx(0.01));
  // (3, 4) lies beyond the outer ring: scaled back to (0.9, 1.2) first.
  CHECK(translation(m.bones, 1, "brow").x == Approx(0.0045));
  CHECK(translation(m.bones, 1, "brow").y == Approx(0.0096));
  CHECK(m.summary.stick_clamped == 2);  // both bones, frame 1
  CHECK(m.bones[1].time_ms == 40);
}

TEST_CASE("the jaw opens about +X as the chin moves down, within its limits") {
  RigProfile rig;
  rig.bones = {jawBone()};
  const Clip face = faceClip({"chin"}, {{{"chin", {0.0, -1.0}}},
                                        {{"chin", {0.5, -0.5}}},
                                        {{"chin", {0.0, -1.5}}},
                                        {{"chin", {0.0, 1.0}}}});
  const RigMapping m = mapToBones(rig, face);
  // Chin down by its calibrated extreme: 18 degrees about +X, i.e. (cos 9, sin 9, 0, 0).
  const glm::dquat open = rotation(m.bones, 0, "jaw");
  CHECK(open.w == Approx(std::cos(9.0 * 3.14159265358979 / 180.0)));
  CHECK(open.x == Approx(std::sin(9.0 * 3.14159265358979 / 180.0)));
  CHECK(open.y == Approx(0.0).margin(1e-12));
  // Sideways and down: yaw 3 then pitch 9 (Ry Rx).
  CHECK(angleBetweenDeg(rotation(m.bones, 1, "jaw"), quatFromEuler({3.0, 9.0, 0.0})) < 1e-5);
  // 1.5 down would be 27 degrees: limited to 25.
  CHECK(angleBetweenDeg(rotation(m.bones, 2, "jaw"), quatFromEuler({0.0, 25.0, 0.0})) < 1e-5);
  // Chin up: -18 limited to -3.
  CHECK(angleBetweenDeg(rotation(m.bones, 3, "jaw"), quatFromEuler({0.0, -3.0, 0.0})) < 1e-5);
  CHECK(m.summary.limited == 2);
  // The opening really moves a point in front of the hinge down: the chin (0, -0.066, 0.084).
  const glm::dvec3 chin_rest(0.0, -0.066, 0.084);
  CHECK((open * chin_rest).y < chin_rest.y - 0.02);
}

TEST_CASE("a child of the jaw moves only by what the jaw does not explain") {
  RigProfile rig;
  RigBone chin = translateBone("chin", "chin", {0.01, 0.0228});
  chin.parent = "jaw";
  chin.offset_from_parent_m = {0.0, -0.066, 0.0842};
  RigBone lip = translateBone("lip_lower", "lip_lower", {0.006, 0.028});
  lip.parent = "jaw";
  lip.offset_from_parent_m = {0.0, -0.0425, 0.0957};
  rig.bones = {chin, lip, jawBone()};  // order does not matter
  const Clip face =
      faceClip({"chin", "lip_lower"}, {{{"chin", {0.0, -1.0}}, {"lip_lower", {0.2, -0.6}}},
                                       {{"chin", {0.0, 0.0}}, {"lip_lower", {0.2, -0.6}}}});
  const RigMapping m = mapToBones(rig, face);
  for (std::size_t frame = 0; frame < 2; ++frame) {
    const glm::dquat jaw = rotation(m.bones, frame, "jaw");
    for (const RigBone* bone : {&rig.bones[0], &rig.bones[1]}) {
      INFO(bone->bone << " frame " << frame);
      const glm::dvec3 r = bone->offset_from_parent_m;
      const glm::dvec3 t = translation(m.bones, frame, bone->bone);
      // Where the bone ends up relative to the jaw's hinge, in the head frame...
      const glm::dvec3 placed = jaw * (r + t);
      // ...is the rest position moved by the marker in x and y, and by the jaw in depth.
      const auto v = face[frame].values;
      const std::size_t x = face.channels().index(bone->source + ".x");
      CHECK(placed.x == Approx(r.x + v[x] * bone->scale.x).margin(1e-12));
      CHECK(placed.y == Approx(r.y + v[x + 1] * bone->scale.y).margin(1e-12));
      CHECK(placed.z == Approx((jaw * r).z).margin(1e-12));
    }
  }
  // The chin, driven by the same marker as the jaw, with a scale matching the jaw's motion at its
  // place, hardly moves relative to the jaw (18 degrees moves it 22.8 mm down).
  CHECK(glm::length(translation(m.bones, 0, "chin")) < 0.001);
  // With the jaw at rest the child's translation is just the marker's.
  CHECK(translation(m.bones, 1, "lip_lower").x == Approx(0.0012));
  CHECK(translation(m.bones, 1, "lip_lower").y == Approx(-0.0168));
}

TEST_CASE("the neck follows the head clip at the face's times, clamped to the neck's range") {
  RigProfile rig;
  RigBone neck;
  neck.bone = "neck";
  neck.source = kHeadSource;
  neck.mode = BoneMode::rotate;
  neck.limits[1] = Range{-80.0, 80.0};  // yaw
  rig.bones = {neck};
  Clip head{ChannelLayout({"yaw_deg", "pitch_deg", "roll_deg"})};
  for (auto [t, yaw, pitch, roll] :
       {std::tuple{0, 10.0, 20.0, -5.0}, {80, 30.0, 0.0, 5.0}, {160, 100.0, 0.0, 0.0}}) {
    Frame f(t, 3);
    f.set(0, yaw);
    f.set(1, pitch);
    f.set(2, roll);
    head.append(f);
  }
  const Clip face = faceClip({"chin"}, {{}, {}, {}, {}, {}}, 40);  // 0, 40, ..., 160 ms
  const RigMapping m = mapToBones(rig, face, &head);
  CHECK(angleBetweenDeg(rotation(m.bones, 0, "neck"), quatFromEuler({10, 20, -5})) < 1e-5);
  // 40 ms: halfway between the first two head samples.
  CHECK(angleBetweenDeg(rotation(m.bones, 1, "neck"), quatFromEuler({20, 10, 0})) < 1e-5);
  CHECK(m.bones[1].states[0] == ValueState::observed);  // between two observed head samples
  // 160 ms: yaw 100 clamped to 80.
  CHECK(angleBetweenDeg(rotation(m.bones, 4, "neck"), quatFromEuler({80, 0, 0})) < 1e-5);
  CHECK(m.summary.limited == 1);
  // Without a head clip the neck stays at rest and the summary says so.
  const RigMapping still = mapToBones(rig, face);
  CHECK(rotation(still.bones, 2, "neck") == glm::dquat(1, 0, 0, 0));
  CHECK(still.summary.head_missing);
  CHECK_THAT(still.summary.brief(), Catch::Contains("no head data"));
}

TEST_CASE("a bone whose marker is lost carries the lost state and is counted") {
  RigProfile rig;
  rig.bones = {translateBone("mouth_left", "mouth_left", {0.01, 0.01})};
  Clip face =
      faceClip({"mouth_left"}, {{{"mouth_left", {0.5, 0.0}}}, {{"mouth_left", {0.5, 0.0}}}});
  face.frameAt(1).states[0] = ValueState::lost;
  const RigMapping m = mapToBones(rig, face);
  CHECK(m.bones[0].states[0] == ValueState::observed);
  CHECK(m.bones[1].states[0] == ValueState::lost);
  CHECK(m.bones[1].states[2] == ValueState::lost);
  CHECK(translation(m.bones, 1, "mouth_left").x == Approx(0.005));
  CHECK(m.summary.unreal == 1);
  // The actor's left corner moving to the actor's left (+x) moves the bone toward +X.
  CHECK(translation(m.bones, 0, "mouth_left").x > 0.0);
}

TEST_CASE("mapping refuses a face clip without a rig's marker or a head clip without angles") {
  const RigProfile rig = readRigProfile(test::assets() / "rigs" / "default.json");
  const Clip face = faceClip({"chin", "control"}, {{}});
  CHECK_THROWS_WITH(mapToBones(rig, face), Catch::Contains("rig 'default-head'") &&
                                               Catch::Contains("it has: chin, control"));
  RigProfile jaw_only;
  jaw_only.bones = {jawBone()};
  RigBone neck;
  neck.bone = "neck";
  neck.source = kHeadSource;
  neck.mode = BoneMode::rotate;
  jaw_only.bones.push_back(neck);
  Clip head{ChannelLayout({"accel.x"})};
  Frame f(0, 1);
  f.set(0, 1.0);
  head.append(f);
  CHECK_THROWS_WITH(mapToBones(jaw_only, face, &head), Catch::Contains("yaw_deg"));
}
