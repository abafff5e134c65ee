// The device's own orientation, recorded beside its raw sensors, as a reference for Ilme's
// estimate (docs/head.md "The device's own orientation"):
//  - a phone's fused attitude (Sensor Logger's Orientation.csv): world_from_sensor in a level
//    world with z up; its heading is magnetic only when the phone used its magnetometer;
//  - a GoPro's camera orientation (GPMF CORI): the rotation since the start of the take, in an
//    unknown fixed frame (the camera's own at the start), so only relative rotations compare;
//  - a GoPro's gravity vector (GPMF GRAV): which way is up in the camera's axes.
// Readers (readers.hpp) attach these to the ImuRecording; estimateHead compares its estimate with
// each one and reports the agreement (HeadSummary::references), so a recording read wrongly (a
// platform's sign convention, an axis order) shows at once.
//
// Frames: sensor axes are the recording's (ImuSample); world_from_sensor rotates sensor-frame
// vectors into the world (east-north-up for an attitude with north).
#pragma once

#include <cstdint>
#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

namespace ilme::sensors {

struct ImuSample;

struct DeviceReference {
  enum class Kind {
    attitude,           // world_from_sensor, world level with z up
    relative_rotation,  // world_from_sensor in an unknown fixed frame
    gravity,            // up_sensor only
  };
  Kind kind = Kind::attitude;
  std::string name;    // what it is, for messages: "the phone's attitude (Orientation.csv)"
  std::string source;  // the file it came from
  std::vector<std::int64_t> time_us;          // on the recording's clock, strictly increasing
  std::vector<glm::dquat> world_from_sensor;  // attitude, relative_rotation: one per time
  std::vector<glm::dvec3> up_sensor;          // gravity: unit vector opposite gravity, per time
  bool has_north = false;  // attitude: its heading is magnetic (x east, y north), else arbitrary

  bool empty() const { return time_us.empty(); }
};

// Beyond this many degrees (RMS) Ilme's estimate and the device's own are not the same motion:
// the recording was most likely read wrongly.
inline constexpr double kReferenceDisagreementDeg = 5.0;

struct ReferenceAgreement {
  std::string name;           // the reference's name
  std::int64_t compared = 0;  // reference samples compared (inside the estimate's time span)
  // The angle between the two "up" directions (attitude, gravity), deg.
  std::optional<double> inclination_rms_deg, inclination_max_deg;
  // Attitude with north, estimate with a magnetometer: the heading difference about its mean
  // (RMS), and that mean (a constant: the phone's reference frame, the declination), deg.
  std::optional<double> heading_rms_deg, heading_offset_deg;
  // Relative rotation: the rotation error after the best constant frame change, deg; and the
  // error of the rotation over each 0.1 s (timing and the gyroscope's scale, not drift).
  std::optional<double> rotation_rms_deg, rotation_max_deg, rotation_step_rms_deg;

  // The inclination (or, without one, the relative rotation) RMS exceeds
  // kReferenceDisagreementDeg.
  bool disagrees() const;
  // "GoPro GRAV (gravity vector): inclination 0.62 deg RMS (max 1.90) over 316 samples".
  std::string brief() const;
  // One short clause for a status line: "agrees with GoPro GRAV (gravity vector) to 0.62 deg"
  // or "disagrees with the phone's attitude (Orientation.csv) by 178.4 deg: ...".
  std::string headline() const;
};

// Compares an orientation estimate (world_from_sensor at `time_us`, east-north-up; its heading
// magnetic when `estimate_has_north`) with a reference, at the reference's times inside the
// estimate's span (the estimate interpolated). Nothing compared leaves `compared` 0.
ReferenceAgreement compareWithReference(const std::vector<std::int64_t>& time_us,
                                        const std::vector<glm::dquat>& world_from_sensor,
                                        bool estimate_has_north, const DeviceReference& reference);

// Which way a recorded quaternion turns, told by the gyroscope: the body rate of
// conj(q_k) q_(k+1) matches the gyroscope when q is world_from_sensor; that of its conjugate
// when q is sensor_from_world. nullopt when the samples turn too little (under 2 s faster than
// 10 deg/s) or neither reading matches clearly.
enum class QuaternionSense { world_from_sensor, sensor_from_world };
std::optional<QuaternionSense> quaternionSenseFromGyro(const std::vector<ImuSample>& samples,
                                                       const std::vector<std::int64_t>& time_us,
                                                       const std::vector<glm::dquat>& q);

// How long the gyroscope's timestamps lag a reference's rotation (attitude or relative), s: the
// shift that best matches the gyroscope to the reference's body rate (least squares over 1 ms
// steps within +-50 ms, refined by a parabola). nullopt when the samples turn too little or the
// best shift is at the edge of the search.
std::optional<double> gyroLagBehindReference(const std::vector<ImuSample>& samples,
                                             const DeviceReference& reference);

}  // namespace ilme::sensors
