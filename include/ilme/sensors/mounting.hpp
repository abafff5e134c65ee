// Mounting: how the phone's axes sit on the head (docs/head.md).
//
// The rig holds the phone on an arm about 0.25 m in front of the face, its rear camera looking
// back at the actor. Phone axes (Android / iOS): +X right of the screen, +Y toward the top, +Z out
// of the screen. Head axes (rotation.hpp): +X the actor's left, +Y up, +Z forward.
//
//   portrait         (default) phone upright, screen facing away from the actor:
//                    phone +X = head +X, +Y = head +Y, +Z = head +Z (head_from_phone = identity)
//   landscape-left   phone on its side, its top toward the actor's left:
//                    phone +Y = head +X, +X = head -Y (a -90 deg turn about Z)
//   landscape-right  its top toward the actor's right: phone +Y = head -X, +X = head +Y (+90 deg)
//   selfie           portrait with the screen (front camera) facing the actor:
//                    phone +X = head -X, +Z = head -Z (180 deg about Y)
//   custom           any unit quaternion head_from_phone given as "qw,qx,qy,qz"
#pragma once

#include <glm/gtc/quaternion.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace ilme::sensors {

struct Mounting {
  std::string name = "portrait";
  glm::dquat head_from_phone{1.0, 0.0, 0.0, 0.0};
};

// The default mounting (portrait, identity).
Mounting defaultMounting();
// A named mounting ("portrait", "landscape-left", "landscape-right", "selfie") or a quaternion
// "qw,qx,qy,qz" (normalized). Throws InputError listing the names for anything else.
Mounting mountingFromString(std::string_view text);
// The names mountingFromString accepts.
std::vector<std::string> mountingNames();

}  // namespace ilme::sensors
