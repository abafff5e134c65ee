#include "ilme/rig/control_stick.hpp"

#include <cmath>

namespace ilme::rig {

glm::dvec2 ControlStick::clampToOuterRing(glm::dvec2 raw) {
  if (!std::isfinite(raw.x) || !std::isfinite(raw.y)) return glm::dvec2(0.0);
  const double length = std::hypot(raw.x, raw.y);
  if (length <= kOuterRadius) return raw;
  return raw * (kOuterRadius / length);
}

void ControlStick::setValue(glm::dvec2 raw) {
  value_ = clampToOuterRing(raw);
  clamped_ = value_ != raw;
}

bool ControlStick::insideInnerRing() const {
  return std::hypot(value_.x, value_.y) <= kInnerRadius;
}

}  // namespace ilme::rig
