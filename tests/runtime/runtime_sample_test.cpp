#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "ilme/runtime/animation.hpp"

using namespace ilme::runtime;

namespace {

constexpr float kPi = 3.14159265358979f;

glm::quat aboutX(float degrees) {
  const float half = degrees * kPi / 360.0f;
  return glm::quat(std::cos(half), std::sin(half), 0.0f, 0.0f);
}

float angleAboutXDeg(const glm::quat& q) { return 2.0f * std::atan2(q.x, q.w) * 180.0f / kPi; }

// Two bones: "jaw" rotates 0 -> 90 deg about X between 0 and 100 ms, then back to 0 at 300 ms;
// "lip" translates (0,0,0) -> (1,2,3) cm -> (0,0,0) on the same times.
Animation twoBoneAnimation() {
  Animation animation;
  animation.bones = {{"jaw", kRotation}, {"lip", kTranslation}};
  Take take;
  take.name = "t";
  take.start_ms = 1000;
  take.times_ms = {0, 100, 300};
  take.rotations = {{aboutX(0), aboutX(90), aboutX(0)}, {}};
  take.translations = {{}, {glm::vec3(0), glm::vec3(0.01f, 0.02f, 0.03f), glm::vec3(0)}};
  animation.takes.push_back(take);
  return animation;
}

}  // namespace

TEST_CASE("sampling lerps translations between samples by hand-worked weights") {
  const Animation animation = twoBoneAnimation();
  BoneTransform out[2];
  sample(animation.takes[0], 25.0, out, 2);
  CHECK(out[1].translation.x == Approx(0.0025f));
  CHECK(out[1].translation.y == Approx(0.005f));
  CHECK(out[1].translation.z == Approx(0.0075f));
  sample(animation.takes[0], 200.0, out, 2);  // halfway from 100 to 300 ms
  CHECK(out[1].translation.z == Approx(0.015f));
  // A bone without a translation channel reads zero; without rotation, identity.
  CHECK(out[0].translation == glm::vec3(0.0f));
  CHECK(out[1].rotation.w == 1.0f);
}

TEST_CASE("slerp turns at constant speed and nlerp stays within a degree of it at 90 degrees") {
  const Animation animation = twoBoneAnimation();
  BoneTransform out[2];
  sample(animation.takes[0], 25.0, out, 2, nullptr, RotationInterpolation::slerp);
  CHECK(angleAboutXDeg(out[0].rotation) == Approx(22.5f).margin(1e-3));
  sample(animation.takes[0], 50.0, out, 2, nullptr, RotationInterpolation::slerp);
  CHECK(angleAboutXDeg(out[0].rotation) == Approx(45.0f).margin(1e-3));
  // nlerp is exact at the midpoint and off by at most ~1.1 deg elsewhere across 90 degrees.
  sample(animation.takes[0], 50.0, out, 2, nullptr, RotationInterpolation::nlerp);
  CHECK(angleAboutXDeg(out[0].rotation) == Approx(45.0f).margin(1e-3));
  sample(animation.takes[0], 25.0, out, 2, nullptr, RotationInterpolation::nlerp);
  CHECK(std::abs(angleAboutXDeg(out[0].rotation) - 22.5f) < 1.2f);
  CHECK(std::abs(angleAboutXDeg(out[0].rotation) - 22.5f) > 0.1f);  // it really is nlerp
}

TEST_CASE("sampling before the first sample holds the first and after the last holds the last") {
  Animation animation = twoBoneAnimation();
  animation.takes[0].translations[1].back() = glm::vec3(0.5f, 0.0f, 0.0f);
  BoneTransform out[2];
  sample(animation.takes[0], -500.0, out, 2);
  CHECK(angleAboutXDeg(out[0].rotation) == Approx(0.0f).margin(1e-4));
  CHECK(out[1].translation.x == 0.0f);
  sample(animation.takes[0], 300.0, out, 2);
  CHECK(out[1].translation.x == 0.5f);
  sample(animation.takes[0], 1e9, out, 2);
  CHECK(out[1].translation.x == 0.5f);
  sample(animation.takes[0], 100.0, out, 2);  // exactly on a sample
  CHECK(angleAboutXDeg(out[0].rotation) == Approx(90.0f).margin(1e-3));
}

TEST_CASE("interpolation takes the short way when neighbouring quaternions have opposite signs") {
  Animation animation = twoBoneAnimation();
  auto& rotations = animation.takes[0].rotations[0];
  rotations[1] = -rotations[1];  // the same 90 degree rotation, other hemisphere
  for (auto mode : {RotationInterpolation::nlerp, RotationInterpolation::slerp}) {
    BoneTransform out[2];
    sample(animation.takes[0], 50.0, out, 2, nullptr, mode);
    glm::quat q = out[0].rotation;
    if (q.w < 0) q = -q;
    CHECK(angleAboutXDeg(q) == Approx(45.0f).margin(1e-3));
  }
}

TEST_CASE("a take with a single sample gives that sample at every time") {
  Animation animation;
  animation.bones = {{"jaw", kRotation | kTranslation}};
  Take take;
  take.name = "one";
  take.times_ms = {40};
  take.rotations = {{aboutX(10)}};
  take.translations = {{glm::vec3(1, 2, 3)}};
  animation.takes.push_back(take);
  REQUIRE(animation.check());
  SampleCursor cursor;
  for (double t : {-10.0, 40.0, 1000.0}) {
    BoneTransform out[1];
    sample(animation.takes[0], t, out, 1, &cursor);
    CHECK(angleAboutXDeg(out[0].rotation) == Approx(10.0f).margin(1e-4));
    CHECK(out[0].translation == glm::vec3(1, 2, 3));
  }
}

TEST_CASE("a cursor gives the same pose as a binary search for forward play, seeks and rewinds") {
  Animation animation;
  animation.bones = {{"b", kTranslation}};
  Take take;
  take.name = "ramp";
  std::mt19937 random(7);
  std::int32_t t = 0;
  for (int i = 0; i < 500; ++i) {
    take.times_ms.push_back(t);
    t += 20 + static_cast<std::int32_t>(random() % 30);  // variable frame rate
    take.translations.resize(1);
    take.translations[0].push_back(glm::vec3(static_cast<float>(random() % 1000), 0, 0));
  }
  take.rotations.resize(1);
  animation.takes.push_back(take);
  REQUIRE(animation.check());
  const Take& k = animation.takes[0];

  SampleCursor cursor;
  std::uniform_real_distribution<double> anywhere(-100.0, k.durationMs() + 100.0);
  std::vector<double> times;
  for (double s = 0; s < k.durationMs() + 50; s += 16.7) times.push_back(s);  // play
  for (int i = 0; i < 200; ++i) times.push_back(anywhere(random));            // seek around
  for (double s = k.durationMs(); s > 0; s -= 33.0) times.push_back(s);       // rewind
  int mismatches = 0;
  for (double time : times) {
    BoneTransform with_cursor[1], without[1];
    sample(k, time, with_cursor, 1, &cursor);
    sample(k, time, without, 1, nullptr);
    if (with_cursor[0].translation != without[0].translation) ++mismatches;
  }
  CHECK(mismatches == 0);
  // And the value is the lerp of the right neighbours at a known time.
  BoneTransform out[1];
  const double mid = 0.5 * (k.times_ms[10] + k.times_ms[11]);
  sample(k, mid, out, 1, &cursor);
  CHECK(out[0].translation.x == Approx(0.5f * (k.translations[0][10].x + k.translations[0][11].x)));
}

TEST_CASE("a pose holds every bone and the head rotation of a take") {
  Animation animation = twoBoneAnimation();
  animation.takes[0].head_rotations = {aboutX(0), aboutX(20), aboutX(40)};
  Pose pose = makePose(animation);
  REQUIRE(pose.bones.size() == 2);
  SampleCursor cursor;
  sample(animation.takes[0], 200.0, pose, &cursor);
  CHECK(angleAboutXDeg(pose.head) == Approx(30.0f).margin(0.2));
  CHECK(angleAboutXDeg(pose.bones[0].rotation) == Approx(45.0f).margin(1e-3));
  CHECK(angleAboutXDeg(sampleHead(animation.takes[0], 100.0)) == Approx(20.0f).margin(1e-3));
}
