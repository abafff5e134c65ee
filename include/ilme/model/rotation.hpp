// Rotation conventions, written once for the whole project.
//
// Quaternions are glm::dquat (w, x, y, z), unit length, and rotate vectors: a quaternion named
// `target_from_source` maps a vector in the source frame into the target frame, so compositions
// read right to left (world_from_head = world_from_phone * phone_from_head).
//
// The head frame (and the character's, as in glTF): +X the actor's left, +Y up, +Z forward (out of
// the face). Right-handed.
//
// Euler angles follow the thesis (§2.4): yaw about Y, then pitch about the new X, then roll about
// the new Z, in the head's local axes:  head = Ry(yaw) * Rx(pitch) * Rz(roll).
//   yaw   > 0: the face turns to the actor's left;
//   pitch > 0: the face tilts down (chin toward the chest);
//   roll  > 0: the head tilts toward the actor's right shoulder.
#pragma once

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace ilme {

struct EulerDeg {
  double yaw_deg = 0.0;
  double pitch_deg = 0.0;
  double roll_deg = 0.0;
};

// Ry(yaw) * Rx(pitch) * Rz(roll).
glm::dquat quatFromEuler(const EulerDeg& euler);
// The inverse of quatFromEuler, with pitch in [-90, 90] and yaw, roll in (-180, 180]. At pitch
// +-90 (gimbal lock) roll is reported as 0 and the whole turn as yaw.
EulerDeg eulerFromQuat(const glm::dquat& rotation);

// Shortest-path spherical interpolation; t in [0, 1].
glm::dquat slerpShortest(const glm::dquat& a, const glm::dquat& b, double t);

}  // namespace ilme
