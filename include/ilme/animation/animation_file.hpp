// What a take becomes (thesis §11): the rig mapping's bone channels, cut into takes, as the
// runtime's Animation (include/ilme/runtime/animation.hpp), and its file (docs/formats.md,
// "Animation file"), written atomically.
//
// A bone clip (rig/mapping.hpp's output) has, per bone, either BONE.qw, BONE.qx, BONE.qy, BONE.qz
// (a rotation relative to rest), or BONE.tx, BONE.ty, BONE.tz (a translation from rest, metres), or
// both; any other channel is an error. Bones keep the order of their first channel.
//
// Building a take from one: sample times become ms from the take's start (time_ms - start_ms);
// values become floats (quaternions renormalized and kept on one hemisphere, so the runtime's
// interpolation never flips). A value that is not real is handled by its state: `lost` and
// `interpolated` keep their value (a lost marker keeps its last position, as the thesis does);
// `missing` and `hidden` hold the bone's previous sample (the rest pose before the first).
// Each is counted in the summary.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "ilme/model/clip.hpp"
#include "ilme/runtime/animation.hpp"

namespace ilme::animation {

struct TakeSource {
  std::string name;             // unique in the file, e.g. the cut list's take name
  std::int64_t start_ms = 0;    // the take's start on the video's time base (the cut's start)
  const Clip* bones = nullptr;  // the take's bone channels on the video's time base, already cut:
                                // every frame at or after start_ms
  const Clip* head = nullptr;   // optional: yaw_deg, pitch_deg, roll_deg (sensors/head.hpp),
                                // sampled at the bone clip's times into the take's head rotation
};

struct BuildSummary {
  std::int64_t takes = 0;
  std::int64_t bones = 0;
  std::int64_t samples = 0;      // over all takes
  std::int64_t unreal_kept = 0;  // bone samples lost or interpolated, value kept
  std::int64_t unreal_held = 0;  // bone samples missing or hidden, previous sample held
  std::string brief() const;
};

struct AnimationBuild {
  runtime::Animation animation;
  BuildSummary summary;
};

// The runtime bones of a bone clip's layout; throws InputError for a channel that is no bone
// channel or an incomplete group (names the channel).
std::vector<runtime::BoneInfo> bonesOfLayout(const ChannelLayout& layout);

// Throws InputError (naming the take) for no takes, an empty or missing bone clip, takes whose
// bones differ, a frame before the take's start or beyond 2^31 ms from it, duplicate take names, a
// head clip without the angle channels.
AnimationBuild buildAnimation(const std::vector<TakeSource>& takes);

// A take's bone channels back as a Clip on the video's time base (start_ms + sample time), all
// `observed`; the same layout as the bone clip it was built from.
Clip takeToClip(const runtime::Animation& animation, const runtime::Take& take);

// Atomic write; InputError naming the file if the animation breaks a format rule or the write
// fails (nothing is left behind).
void writeAnimationFile(const runtime::Animation& animation, const std::filesystem::path& path);
// InputError naming the file for a missing, foreign, damaged or other-version file.
runtime::Animation readAnimationFile(const std::filesystem::path& path);

}  // namespace ilme::animation
