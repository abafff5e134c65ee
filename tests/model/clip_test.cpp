#include <catch2/catch.hpp>
#include <cmath>

#include "ilme/model/clip.hpp"
#include "ilme/model/rotation.hpp"

using namespace ilme;

namespace {

Frame frameOf(std::int64_t t, std::vector<double> values) {
  Frame f(t, values.size());
  for (std::size_t i = 0; i < values.size(); ++i) f.set(i, values[i]);
  return f;
}

}  // namespace

TEST_CASE("an empty clip has no value at any time") {
  Clip clip(ChannelLayout({"a"}));
  CHECK(clip.empty());
  CHECK_FALSE(clip.valueAt(0).has_value());
  CHECK_FALSE(clip.indexAtOrBefore(100).has_value());
}

TEST_CASE("a one-frame clip holds its frame at every time") {
  Clip clip(ChannelLayout({"a", "b"}));
  clip.append(frameOf(40, {1.5, -2.0}));
  for (std::int64_t t : {0, 40, 1000}) {
    const auto f = clip.valueAt(t);
    REQUIRE(f.has_value());
    CHECK(f->time_ms == t);
    CHECK(f->values == std::vector<double>{1.5, -2.0});
    CHECK(f->isReal(0));
  }
}

TEST_CASE("appending a frame out of time order is an error") {
  Clip clip(ChannelLayout({"a"}));
  clip.append(frameOf(10, {1}));
  CHECK_THROWS_AS(clip.append(frameOf(10, {2})), std::invalid_argument);
  CHECK_THROWS_AS(clip.append(frameOf(5, {2})), std::invalid_argument);
  CHECK(clip.size() == 1);
}

TEST_CASE("appending a frame with the wrong number of values is an error") {
  Clip clip(ChannelLayout({"a", "b"}));
  CHECK_THROWS_AS(clip.append(frameOf(0, {1})), std::invalid_argument);
}

TEST_CASE("valueAt interpolates linearly between the frames on each side") {
  Clip clip(ChannelLayout({"x", "y"}));
  clip.append(frameOf(0, {0, 10}));
  clip.append(frameOf(100, {10, 30}));
  const auto f = clip.valueAt(25);
  REQUIRE(f);
  CHECK(f->values[0] == Approx(2.5));
  CHECK(f->values[1] == Approx(15.0));
  CHECK(f->states[0] == ValueState::observed);
  const auto exact = clip.valueAt(100);
  CHECK(exact->values[0] == 10.0);
}

TEST_CASE("valueAt holds the first frame before the clip and the last frame after it") {
  Clip clip(ChannelLayout({"x"}));
  clip.append(frameOf(100, {1}));
  clip.append(frameOf(200, {3}));
  CHECK(clip.valueAt(-50)->values[0] == 1.0);
  CHECK(clip.valueAt(-50)->time_ms == -50);
  CHECK(clip.valueAt(999)->values[0] == 3.0);
}

TEST_CASE("interpolation never treats an invalid sample as real") {
  Clip clip(ChannelLayout({"x"}));
  clip.append(frameOf(0, {0}));
  Frame lost = frameOf(100, {50});
  lost.states[0] = ValueState::lost;
  clip.append(lost);
  clip.append(frameOf(200, {20}));

  const auto near_real = clip.valueAt(30);
  CHECK(near_real->states[0] == ValueState::lost);
  CHECK(near_real->values[0] == 0.0);  // the nearer side's value, not a blend with the lost one
  const auto near_lost = clip.valueAt(170);
  CHECK(near_lost->states[0] == ValueState::lost);
  CHECK(near_lost->values[0] == 20.0);
}

TEST_CASE("an interpolated neighbour makes the result interpolated") {
  Clip clip(ChannelLayout({"x"}));
  clip.append(frameOf(0, {0}));
  Frame filled = frameOf(10, {1});
  filled.states[0] = ValueState::interpolated;
  clip.append(filled);
  CHECK(clip.valueAt(5)->states[0] == ValueState::interpolated);
}

TEST_CASE("rotation channels are found by name and interpolated by slerp") {
  const ChannelLayout layout({"jaw.qw", "jaw.qx", "jaw.qy", "jaw.qz", "jaw.tx"});
  REQUIRE(layout.rotationStarts() == std::vector<std::size_t>{0});
  CHECK(layout.isRotationChannel(3));
  CHECK_FALSE(layout.isRotationChannel(4));

  Clip clip(layout);
  const glm::dquat a = quatFromEuler({0, 0, 0});
  const glm::dquat b = quatFromEuler({90, 0, 0});
  clip.append(frameOf(0, {a.w, a.x, a.y, a.z, 0}));
  clip.append(frameOf(100, {b.w, b.x, b.y, b.z, 1}));
  const auto f = clip.valueAt(50);
  const glm::dquat q(f->values[0], f->values[1], f->values[2], f->values[3]);
  CHECK(glm::length(q) == Approx(1.0));  // component-wise lerp would give 0.924
  CHECK(eulerFromQuat(q).yaw_deg == Approx(45.0));
  CHECK(f->values[4] == Approx(0.5));
}

TEST_CASE("rotation interpolation takes the short way when the quaternions have opposite signs") {
  Clip clip(ChannelLayout({"r.qw", "r.qx", "r.qy", "r.qz"}));
  const glm::dquat a = quatFromEuler({10, 0, 0});
  const glm::dquat b = -quatFromEuler({30, 0, 0});  // the same rotation as +q
  clip.append(frameOf(0, {a.w, a.x, a.y, a.z}));
  clip.append(frameOf(10, {b.w, b.x, b.y, b.z}));
  const auto f = clip.valueAt(5);
  const glm::dquat q(f->values[0], f->values[1], f->values[2], f->values[3]);
  CHECK(eulerFromQuat(q).yaw_deg == Approx(20.0));
}

TEST_CASE("a channel layout rejects duplicate and empty names") {
  CHECK_THROWS_AS(ChannelLayout({"a", "a"}), std::invalid_argument);
  CHECK_THROWS_AS(ChannelLayout({""}), std::invalid_argument);
  CHECK(ChannelLayout({"a", "b"}).index("b") == 1);
  CHECK_THROWS_AS(ChannelLayout({"a"}).index("z"), std::out_of_range);
}

TEST_CASE("slice keeps the frames in the half-open time range") {
  Clip clip(ChannelLayout({"x"}));
  for (int i = 0; i < 10; ++i) clip.append(frameOf(i * 10, {double(i)}));
  const Clip part = clip.slice(20, 50);
  REQUIRE(part.size() == 3);
  CHECK(part.startMs() == 20);
  CHECK(part.endMs() == 40);
}

TEST_CASE("euler angles follow yaw about Y, then pitch about X, then roll about Z") {
  const EulerDeg in{30, -20, 10};
  const glm::dquat q = quatFromEuler(in);
  // Yaw first, in the world: a pure yaw of 90 degrees turns forward (+Z) to +X (the actor's left).
  const glm::dvec3 forward = quatFromEuler({90, 0, 0}) * glm::dvec3(0, 0, 1);
  CHECK(forward.x == Approx(1.0));
  // Positive pitch tilts the face down: forward goes to -Y.
  CHECK((quatFromEuler({0, 30, 0}) * glm::dvec3(0, 0, 1)).y < 0);
  // Positive roll tilts the head to the actor's right: up goes toward -X.
  CHECK((quatFromEuler({0, 0, 30}) * glm::dvec3(0, 1, 0)).x < 0);
  const EulerDeg out = eulerFromQuat(q);
  CHECK(out.yaw_deg == Approx(30));
  CHECK(out.pitch_deg == Approx(-20));
  CHECK(out.roll_deg == Approx(10));
}

TEST_CASE("euler decomposition at pitch 90 degrees puts the whole turn into yaw") {
  const glm::dquat q = quatFromEuler({40, 90, 0});
  const EulerDeg out = eulerFromQuat(q);
  CHECK(out.pitch_deg == Approx(90).margin(1e-6));
  CHECK(out.roll_deg == Approx(0).margin(1e-6));
  const glm::dquat back = quatFromEuler(out);
  CHECK(std::abs(glm::dot(back, q)) == Approx(1.0));
}
