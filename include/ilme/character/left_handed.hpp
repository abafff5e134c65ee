// The one conversion between Ilme's head frame and left-handed engines (Irrlicht, Blitz3D's .b3d).
//
// Ilme (rotation.hpp, glTF): +X the actor's left, +Y up, +Z forward, right-handed. Irrlicht and
// B3D are left-handed with +X right, +Y up, +Z into the screen. The mapping mirrors z:
//   p_lh = (x, y, -z);   a rotation q = (w, x, y, z) becomes (w, -x, -y, z).
// A head that faces +Z in Ilme faces -Z there, and its jaw opens with a negative rotation about
// X, as platform-notes says. Seen through a camera mirrored the same way, the image is unchanged,
// so a triangle counter-clockwise on screen in Ilme (glTF's front face) stays counter-clockwise;
// Irrlicht's front faces are clockwise, so writers for it reverse each triangle's index order.
// The mapping is its own inverse.
#pragma once

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace ilme::character {

template <typename T>
glm::vec<3, T, glm::defaultp> leftHandedFromHead(const glm::vec<3, T, glm::defaultp>& p) {
  return {p.x, p.y, -p.z};
}

template <typename T>
glm::qua<T, glm::defaultp> leftHandedFromHead(const glm::qua<T, glm::defaultp>& q) {
  return glm::qua<T, glm::defaultp>(q.w, -q.x, -q.y, q.z);
}

}  // namespace ilme::character
