// ControlStick (thesis §10): one per animated bone, like a game pad's analogue stick. Its value is
// a 2D point (the bone's source marker's normalized motion, filters/face_normalize.hpp) shown as a
// knob in a circle with an inner ring of radius 1.0 (the calibration's extreme expressions) and an
// outer ring of radius 1.5. A value beyond the outer ring is scaled back onto it (same direction,
// length 1.5). The bone's animation value is the stick value times the bone's 2D scale (per
// character, tuned live in the studio).
//
// A plain value type the studio's ControlStickWidget edits: set the raw value each frame, read the
// clamped value for the knob, edit the scale with the user.
#pragma once

#include <glm/vec2.hpp>

namespace ilme::rig {

class ControlStick {
 public:
  static constexpr double kInnerRadius = 1.0;  // the calibration's extremes
  static constexpr double kOuterRadius = 1.5;  // values beyond are scaled back onto this ring

  ControlStick() = default;
  explicit ControlStick(glm::dvec2 scale) : scale_(scale) {}

  // `raw` scaled back onto the outer ring when longer than kOuterRadius, else unchanged. A
  // non-finite raw value gives (0, 0).
  static glm::dvec2 clampToOuterRing(glm::dvec2 raw);

  // Sets the stick from a normalized face value (clamped onto the outer ring).
  void setValue(glm::dvec2 raw);
  // The knob's position: the clamped value.
  glm::dvec2 value() const { return value_; }
  // True when the last setValue() was beyond the outer ring.
  bool clamped() const { return clamped_; }
  // True when the knob lies within the inner ring (inside the calibrated range).
  bool insideInnerRing() const;

  glm::dvec2 scale() const { return scale_; }
  void setScale(glm::dvec2 scale) { scale_ = scale; }

  // The bone's animation value: value() * scale() per component (thesis §10).
  glm::dvec2 boneValue() const { return value_ * scale_; }

 private:
  glm::dvec2 scale_{1.0, 1.0};
  glm::dvec2 value_{0.0, 0.0};
  bool clamped_ = false;
};

}  // namespace ilme::rig
