// Text exports of takes: BVH (motion capture skeletons), a CSV of every channel, and Live Link
// Face CSV (Epic's ARKit-style face curves). All are written atomically; a take naming a bone the
// character lacks is refused naming the bones, and nothing is left behind.
//
// BVH: HIERARCHY from the character's skeleton (every bone, or only those the takes animate plus
//   their ancestors: the head, neck, jaw and face bones of the default rig), OFFSETs in
//   centimetres in the head frame (+X the actor's left, +Y up, +Z forward). The root has
//   `Xposition Yposition Zposition Yrotation Xrotation Zrotation`; a translating bone has the same
//   six (its positions are the OFFSET plus the take's translation, the usual BVH convention); a
//   rotating bone has `Yrotation Xrotation Zrotation`: yaw, pitch, roll in degrees as in
//   rotation.hpp (R = Ry * Rx * Rz), of rest * rotation. The head sensors' rotation is folded
//   into the `head` joint when the take has no neck or head rotation (foldsHeadSensor()). MOTION
//   has one take (BVH holds one clip) resampled to a constant frame time (BVH has no per-frame
//   times): linear / slerp between the take's samples.
// Channel CSV (`ilme-channels-csv` version 1): `take,time_ms,` then per animated bone
//   `BONE.qw,BONE.qx,BONE.qy,BONE.qz,BONE.yaw_deg,BONE.pitch_deg,BONE.roll_deg` (rotation relative
//   to rest) and/or `BONE.x_m,BONE.y_m,BONE.z_m` (offset from rest, parent frame), then the head
//   sensors' `head_sensor.qw ... head_sensor.roll_deg` when any take has them, then `MORPH.weight`
//   per morph target a take drives (the export onto a character); one row per sample of every
//   take, the take's own times; empty cells for channels a take lacks.
// Live Link Face CSV: `Timecode,BlendShapeCount,` 52 ARKit blendshapes, `HeadYaw,HeadPitch,
//   HeadRoll,` 6 eye angles (interchange.md). One row per sample at the take's own times. The
//   blendshape weights (0..1) are estimated from the face bones' offsets, each divided by the
//   offset that counts as "full" (LiveLinkOptions); docs/export.md lists the mapping. Left and
//   right are the actor's own (+X is the actor's left). Head angles in radians (yaw > 0 turns the
//   face to the actor's left, pitch > 0 tilts it down, roll > 0 toward the right shoulder), from
//   the head sensors' rotation, or without one, the neck's and head's bone rotations composed.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "ilme/character/character.hpp"
#include "ilme/export/take_tracks.hpp"
#include "ilme/model/status.hpp"

namespace ilme::exporter {

struct BvhOptions {
  // Constant frame time of MOTION in ms; 0 (default) = the take's mean sample interval.
  double frame_time_ms = 0.0;
  // false (default): only animated bones and their ancestors; true: the whole skeleton.
  bool all_bones = false;
  Status validate() const;
};

struct TextSummary {
  std::size_t rows = 0;     // motion frames / CSV data rows
  std::size_t columns = 0;  // values per row
  std::string brief() const;
};

TextSummary writeBvh(const character::Character& character, const TakeTracks& take,
                     const BvhOptions& options, const std::filesystem::path& path);
std::string encodeBvh(const character::Character& character, const TakeTracks& take,
                      const BvhOptions& options, TextSummary* summary = nullptr);

TextSummary writeChannelCsv(const character::Character& character,
                            const std::vector<TakeTracks>& takes,
                            const std::filesystem::path& path);

// The 52 ARKit blendshape names in Live Link Face's column order.
const std::vector<std::string>& arkitBlendshapes();

// What offset (or angle) counts as a full (1.0) blendshape; defaults suit the default head and
// rigs with bone scales near 1 (a marker at its calibrated extreme moves its bone about 1 cm).
struct LiveLinkOptions {
  double jaw_open_full_deg = 25.0;     // jaw pitch for JawOpen = 1
  double lip_gap_full_m = 0.025;       // lip separation that cancels MouthClose
  double jaw_hinge_to_lips_m = 0.105;  // converts jaw rotation into lower-lip drop
  double smile_full_m = 0.008;         // mouth corner up (and out) for MouthSmile = 1
  double frown_full_m = 0.006;         // mouth corner down for MouthFrown = 1
  double stretch_full_m = 0.008;       // mouth corner out (not up) for MouthStretch = 1
  double pucker_full_m = 0.006;        // both corners in for MouthPucker = 1
  double funnel_full_m = 0.006;        // lips forward for MouthFunnel = 1
  double brow_up_full_m = 0.008;       // brow up for BrowInnerUp / BrowOuterUp = 1
  double brow_down_full_m = 0.006;     // brow down for BrowDown = 1
  double cheek_puff_full_m = 0.005;    // cheeks out for CheekPuff = 1
  double cheek_squint_full_m = 0.006;  // cheek up for CheekSquint = 1
  double fps = 60.0;                   // the timecode's frame rate (Live Link Face records 60)
  Status validate() const;
};

TextSummary writeLiveLinkCsv(const character::Character& character, const TakeTracks& take,
                             std::int64_t take_start_ms, const LiveLinkOptions& options,
                             const std::filesystem::path& path);
// Rows already computed (liveLinkValues' shape, one per time) written as a Live Link Face CSV: the
// export onto a character puts its bound morph weights in their ARKit columns.
TextSummary writeLiveLinkRows(const std::vector<std::int64_t>& times_ms,
                              const std::vector<std::vector<double>>& rows,
                              std::int64_t take_start_ms, const LiveLinkOptions& options,
                              const std::filesystem::path& path);
// One take's rows without the header, for tests: per sample the 61 values after BlendShapeCount.
std::vector<std::vector<double>> liveLinkValues(const TakeTracks& take,
                                                const LiveLinkOptions& options);
// "HH:MM:SS:FF.mmm" for a time in ms at `fps` (FF the frame in the second, mmm its fraction).
std::string liveLinkTimecode(std::int64_t time_ms, double fps);

}  // namespace ilme::exporter
