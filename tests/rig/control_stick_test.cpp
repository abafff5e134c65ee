#include "ilme/rig/control_stick.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

using ilme::rig::ControlStick;

TEST_CASE("a control stick value inside the outer ring is kept as it is") {
  ControlStick stick({2.0, 3.0});
  stick.setValue({0.6, -0.8});
  CHECK(stick.value() == glm::dvec2(0.6, -0.8));
  CHECK_FALSE(stick.clamped());
  CHECK(stick.insideInnerRing());
  CHECK(stick.boneValue().x == Approx(1.2));
  CHECK(stick.boneValue().y == Approx(-2.4));
  stick.setValue({1.2, 0.0});  // between the rings: kept, but outside the calibrated range
  CHECK(stick.value() == glm::dvec2(1.2, 0.0));
  CHECK_FALSE(stick.insideInnerRing());
  CHECK_FALSE(stick.clamped());
}

TEST_CASE("a control stick value beyond the outer ring is scaled back onto it") {
  ControlStick stick({0.01, 0.02});
  stick.setValue({3.0, 4.0});  // length 5 -> 1.5 in the same direction: (0.9, 1.2)
  CHECK(stick.clamped());
  CHECK(stick.value().x == Approx(0.9));
  CHECK(stick.value().y == Approx(1.2));
  CHECK(std::hypot(stick.value().x, stick.value().y) == Approx(ControlStick::kOuterRadius));
  CHECK(stick.boneValue().x == Approx(0.009));
  CHECK(stick.boneValue().y == Approx(0.024));
  stick.setValue({0.0, -1.5});  // exactly on the ring: not clamped
  CHECK_FALSE(stick.clamped());
  CHECK(stick.value().y == -1.5);
}

TEST_CASE("a control stick scale edited live changes the bone value, not the knob") {
  ControlStick stick;
  stick.setValue({0.5, 0.5});
  CHECK(stick.boneValue() == glm::dvec2(0.5, 0.5));
  stick.setScale({0.0, 4.0});
  CHECK(stick.value() == glm::dvec2(0.5, 0.5));
  CHECK(stick.boneValue() == glm::dvec2(0.0, 2.0));
}

TEST_CASE("a control stick given a non-finite value rests at the centre") {
  ControlStick stick;
  stick.setValue({std::numeric_limits<double>::quiet_NaN(), 0.3});
  CHECK(stick.value() == glm::dvec2(0.0, 0.0));
  CHECK(stick.clamped());
  CHECK(ControlStick::clampToOuterRing({std::numeric_limits<double>::infinity(), 0.0}) ==
        glm::dvec2(0.0));
}
