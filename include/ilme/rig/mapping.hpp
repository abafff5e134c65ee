// The rig mapping (thesis §10): a normalized face clip and a head clip become per-bone channels,
// through one ControlStick per marker-driven bone and the rig profile's scales and limits
// (rig_profile.hpp has the exact rules per mode).
//
// Input:
//  - face: the output of FaceNormalizeFilter (channels MARKER.x, MARKER.y in normalized units,
//    +x the actor's left, +y up; other channels ignored);
//  - head: optional, a head clip with channels yaw_deg, pitch_deg, roll_deg (sensors/head.hpp;
//    model/rotation.hpp's conventions), sampled at the face clip's times (linear interpolation,
//    the nearest end held outside it). Without one, head bones stay at rest.
// Output: a Clip on the face clip's times, per rig bone in rig order:
//  - rotate bones:    BONE.qw, BONE.qx, BONE.qy, BONE.qz  (parent_from_bone relative to rest);
//  - translate bones: BONE.tx, BONE.ty, BONE.tz            (metres, in the parent bone's frame).
// A value's state is its source's: unreal (lost, missing) when the source marker's x or y (or, for
// a child of the jaw, the jaw's source) is unreal in that frame, the value still computed from
// what the clip holds; head bones take the head clip's states at that time (Clip::valueAt).
#pragma once

#include <cstdint>
#include <string>

#include "ilme/model/clip.hpp"
#include "ilme/rig/rig_profile.hpp"

namespace ilme::rig {

struct RigMappingSummary {
  std::int64_t frames = 0;
  std::int64_t bones = 0;
  std::int64_t stick_clamped = 0;  // stick samples beyond the outer ring, scaled back onto it
  std::int64_t limited = 0;        // bone samples a limit clamped (any axis)
  std::int64_t unreal = 0;         // bone samples whose source was not real in that frame
  bool head_missing = false;       // the rig has head bones but no head clip was given
  std::string brief() const;
};

struct RigMapping {
  Clip bones;
  RigMappingSummary summary;
};

// The channel names of one rig bone's output ("jaw.qw" ... or "lip_upper.tx" ...).
std::vector<std::string> boneChannels(const RigBone& bone);

// Throws InputError when the rig is invalid or names a marker the face clip does not have (the
// message lists the markers it has), or the head clip lacks yaw_deg / pitch_deg / roll_deg.
RigMapping mapToBones(const RigProfile& rig, const Clip& face, const Clip* head = nullptr);

}  // namespace ilme::rig
