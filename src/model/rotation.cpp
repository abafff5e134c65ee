#include "ilme/model/rotation.hpp"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/mat3x3.hpp>

namespace ilme {

namespace {
constexpr double kPi = 3.14159265358979323846;
double toRad(double deg) { return deg * kPi / 180.0; }
double toDeg(double rad) { return rad * 180.0 / kPi; }
}  // namespace

glm::dquat quatFromEuler(const EulerDeg& euler) {
  const glm::dquat yaw = glm::angleAxis(toRad(euler.yaw_deg), glm::dvec3(0, 1, 0));
  const glm::dquat pitch = glm::angleAxis(toRad(euler.pitch_deg), glm::dvec3(1, 0, 0));
  const glm::dquat roll = glm::angleAxis(toRad(euler.roll_deg), glm::dvec3(0, 0, 1));
  return yaw * pitch * roll;
}

EulerDeg eulerFromQuat(const glm::dquat& rotation) {
  // R = Ry(a) Rx(b) Rz(c) gives R[1][2] = -sin b, R[1][0] = cos b sin c, R[1][1] = cos b cos c,
  // R[0][2] = sin a cos b, R[2][2] = cos a cos b (row, column). glm stores m[column][row].
  const glm::dmat3 m = glm::mat3_cast(glm::normalize(rotation));
  auto r = [&m](int row, int col) { return m[col][row]; };
  const double sin_pitch = std::clamp(-r(1, 2), -1.0, 1.0);
  EulerDeg out;
  out.pitch_deg = toDeg(std::asin(sin_pitch));
  if (std::abs(sin_pitch) > 1.0 - 1e-12) {
    out.roll_deg = 0.0;
    out.yaw_deg = toDeg(std::atan2(-r(2, 0), r(0, 0)));
  } else {
    out.roll_deg = toDeg(std::atan2(r(1, 0), r(1, 1)));
    out.yaw_deg = toDeg(std::atan2(r(0, 2), r(2, 2)));
  }
  auto wrap = [](double deg) { return deg <= -180.0 ? deg + 360.0 : deg; };
  out.yaw_deg = wrap(out.yaw_deg);
  out.roll_deg = wrap(out.roll_deg);
  return out;
}

glm::dquat slerpShortest(const glm::dquat& a, const glm::dquat& b, double t) {
  glm::dquat target = b;
  if (glm::dot(a, b) < 0.0) target = -b;
  return glm::normalize(glm::slerp(a, target, t));
}

}  // namespace ilme
