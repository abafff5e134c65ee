// ImuSample: one instant of inertial and magnetic measurements, in SI units, in the sensor's own
// axes. Every reader (src/sensors/readers.cpp) produces these, whatever the file's format.
//
// Time: integer microseconds on the recording's own clock (`time_us`); readers keep the file's
// zero (a phone app's "seconds elapsed", a camera's media time), they do not shift it to the first
// sample. Sync (sync.hpp) maps this clock onto the video's time base.
//
// Axes: the device's right-handed axes as the file gives them (Android / iOS: +X right of the
// screen, +Y toward the top, +Z out of the screen). Mounting (mounting.hpp) turns them into the
// head's axes.
//
// Units:
//   accel_m_per_s2  specific force INCLUDING gravity (a device at rest reads about +9.81 on the
//                   axis pointing up). Readers of files that store gravity and user acceleration
//                   separately (Sensor Logger) add them.
//   gyro_rad_per_s  angular rate, right-handed about each axis.
//   mag_ut          magnetic flux density in microtesla.
// Each is optional: `has_*` says whether the sample carries it.
#pragma once

#include <cstdint>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

#include "ilme/sensors/reference.hpp"

namespace ilme::sensors {

struct ImuSample {
  std::int64_t time_us = 0;
  glm::dvec3 accel_m_per_s2{0.0};
  glm::dvec3 gyro_rad_per_s{0.0};
  glm::dvec3 mag_ut{0.0};
  bool has_accel = false;
  bool has_gyro = false;
  bool has_mag = false;
};

// Standard gravity, m/s^2.
inline constexpr double kStandardGravity = 9.80665;

// A recording: samples in strictly increasing time, and where they came from.
struct ImuRecording {
  std::vector<ImuSample> samples;
  std::string format;  // "generic-csv", "sensor-logger", "phyphox", "gpmf"
  std::string source;  // the file or folder read
  // True when the sensor clock IS the video's clock (a camera that writes its own telemetry,
  // GoPro GPMF): no sync offset is needed.
  bool clock_is_video = false;
  // Mean rates of the streams found, Hz (0 when absent).
  double accel_rate_hz = 0.0;
  double gyro_rate_hz = 0.0;
  double mag_rate_hz = 0.0;
  // The device's own orientation recorded beside the sensors (reference.hpp): the phone's
  // attitude, a GoPro's CORI and GRAV. Empty when the recording has none.
  std::vector<DeviceReference> references;
  // What the reader decided or left out, for the user: the platform's sign convention and how it
  // was told, a stream of an unexpected layout left out, a reference file that could not be read.
  std::vector<std::string> notes;

  bool hasAccel() const;
  bool hasGyro() const;
  bool hasMag() const;
  // The first reference of this kind, or nullptr.
  const DeviceReference* reference(DeviceReference::Kind kind) const;
  // "phyphox: 10577 samples, accelerometer 100.4 Hz, gyroscope 100.2 Hz, magnetometer 100.2 Hz".
  std::string brief() const;
};

}  // namespace ilme::sensors
