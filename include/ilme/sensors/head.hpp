// Head rotation from a sensor recording: tilt (the thesis), imu6 or imu9 fusion, mounting,
// neutral zeroing, neck clamping and the shift onto the video's time base (docs/head.md).
//
// Tilt (thesis §2.4, §3.5): MovingAverage(60) over the accelerometer samples, then
//   roll  theta = atan(-G_x / sqrt(G_y^2 + G_z^2))                       (2.4)
//   pitch phi   = atan(G_y / sqrt(G_z^2 + mu G_x^2)), mu = 0.001          (2.7)
// carried from (-pi/2, pi/2) to (-pi, pi] by the signs of G_y and G_z; yaw stays 0. G_p is the
// accelerometer in the thesis's axes, Z up at the neutral pose: with h the accelerometer in head
// axes (mounting applied), G = (-h_x, -h_z, h_y), so a nod down is +pitch and a tilt toward the
// right shoulder +roll, as rotation.hpp defines them.
//
// Output frames:
//  - head (default): the head's rotation in a level world, Euler angles yaw (Y), pitch (X),
//    roll (Z) as rotation.hpp; yaw 0 is the heading at the first sample. With a neutral time the
//    pose at that time (averaged over +-0.25 s) becomes the identity. Then neck clamping.
//  - world: the sensor's own orientation, quaternion rotating sensor-frame vectors into
//    east-north-up; no mounting, zeroing or clamping (how reference recordings are scored).
// Time: video time_ms = sensor time - offset_ms; frames before video time 0 are dropped.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ilme/model/clip.hpp"
#include "ilme/model/progress.hpp"
#include "ilme/model/status.hpp"
#include "ilme/sensors/fusion.hpp"
#include "ilme/sensors/imu_sample.hpp"
#include "ilme/sensors/mounting.hpp"
#include "ilme/sensors/reference.hpp"

namespace ilme::sensors {

// phone: the device's own attitude (Sensor Logger's Orientation.csv) as the head source, for
// recordings whose raw sensors are missing.
enum class HeadMode { tilt, imu6, imu9, phone };
enum class HeadFrame { head, world };
std::string_view toString(HeadMode mode);
// "tilt", "imu6", "imu9", "phone"; throws InputError otherwise.
HeadMode headModeFromString(std::string_view text);

// Thesis roll (2.4) and pitch (2.7) of an accelerometer reading in the thesis's axes, radians;
// pitch in (-pi, pi], roll in [-pi/2, pi/2].
struct TiltRad {
  double pitch_rad = 0.0;
  double roll_rad = 0.0;
};
TiltRad thesisTilt(const glm::dvec3& g, double mu = 0.001);

// What a neck can do (degrees). Defaults: a little inside the typical adult range of motion
// (rotation about 80, flexion 50 to 60, extension 60 to 70, lateral bend about 45).
struct NeckLimits {
  bool enabled = true;           // false: no clamping
  double yaw_deg = 80.0;         // |yaw| at most this
  double pitch_down_deg = 60.0;  // chin toward the chest (pitch > 0) at most this
  double pitch_up_deg = 60.0;    // looking up (pitch < 0) at most this
  double roll_deg = 45.0;        // |roll| at most this
};

struct HeadOptions {
  std::optional<HeadMode> mode;  // default: imu9 with a magnetometer, imu6 with a gyroscope, else
                                 // tilt; phone when there is no accelerometer but the phone's
                                 // attitude
  HeadFrame frame = HeadFrame::head;
  Mounting mounting = defaultMounting();  // phone axes on the head (mounting.hpp)
  std::optional<double> neutral_s;        // video time of the neutral pose, s; none: level + yaw 0
  NeckLimits limits;
  double offset_ms = 0.0;         // the sensor log started this long before the video (thesis 500)
  double output_rate_hz = 100.0;  // head frames per second, resampled; 0 = one per sensor sample
  int tilt_window = 60;           // tilt: MovingAverage window, samples each side (thesis 60)
  double tilt_mu = 0.001;         // tilt: mu of (2.7)
  FusionOptions fusion;           // imu6 / imu9 filter settings
  // The phone's position relative to the neck pivot, head axes, m (about 0.25 m in front of the
  // face): its swing acceleration is removed before gravity is trusted (frame head only, used
  // when fusion.lever_arm_m is zero). (0, 0, 0) turns it off.
  glm::dvec3 rig_lever_arm_head_m{0.0, 0.12, 0.37};

  Status validate() const;
};

struct HeadSummary {
  HeadMode mode = HeadMode::tilt;
  HeadFrame frame = HeadFrame::head;
  std::int64_t samples = 0;  // sensor samples used
  std::int64_t frames = 0;   // head frames written
  std::int64_t clamped = 0;  // frames whose angles were clamped to the neck limits
  double offset_ms = 0.0;
  FusionDiagnostics fusion;  // imu6 / imu9 only
  // The estimate against each of the recording's own references (reference.hpp), and what the
  // reader noted (ImuRecording::notes).
  std::vector<ReferenceAgreement> references;
  std::vector<std::string> notes;
  std::string brief() const;
  // Plain sentences for the animator when the filter ignored the accelerometer or the
  // magnetometer for long spans (FusionDiagnostics::accel_ignored_spans, mag_ignored_spans),
  // on the video's time base: "the accelerometer was ignored for 84.2 s in 6 spans of 2 s or
  // more (the longest 40.1 .. 70.3 s): the tilt there follows the gyroscope alone and may be
  // less sure". Empty when there were none.
  std::vector<std::string> cautions() const;
  // The agreement with the references alone, "" without any: "vs GoPro GRAV: inclination ...".
  std::string referencesBrief() const;
};

struct HeadResult {
  // Channels yaw_deg, pitch_deg, roll_deg, qw, qx, qy, qz (head CSV, head_csv.hpp).
  Clip head;
  HeadSummary summary;
};

// Throws InputError when the recording lacks what the mode needs (no accelerometer; imu6 / imu9
// without a gyroscope; imu9 without a magnetometer; phone without the phone's attitude) or the
// neutral time is outside it. The estimate (world_from_sensor per sample) is compared with each
// of the recording's references (HeadSummary::references).
HeadResult estimateHead(const ImuRecording& recording, const HeadOptions& options,
                        const Progress& progress = {});

// The head CSV channel layout: yaw_deg, pitch_deg, roll_deg, qw, qx, qy, qz.
ChannelLayout headLayout();

}  // namespace ilme::sensors
