// The head CSV (docs/formats.md "Head CSV"):
//   time_ms,yaw_deg,pitch_deg,roll_deg,qw,qx,qy,qz
// one row per head frame on the video's time base, times strictly increasing; Euler angles and
// the unit quaternion as rotation.hpp defines them (the quaternion is the truth, the angles are
// its yaw-pitch-roll reading). Written atomically; numbers in their shortest exact form.
#pragma once

#include <filesystem>

#include "ilme/model/clip.hpp"

namespace ilme::sensors {

// `head` must have the channels of headLayout() (head.hpp).
void writeHeadCsv(const Clip& head, const std::filesystem::path& path);
// Throws InputError naming the file and line for a wrong header, a non-number, a quaternion that
// is not unit length (|q| off by more than 1e-3), or times that do not increase.
Clip readHeadCsv(const std::filesystem::path& path);
// The same from the file's text in memory; `name` stands for the file in messages.
Clip parseHeadCsv(const std::string& text, const std::string& name);

}  // namespace ilme::sensors
