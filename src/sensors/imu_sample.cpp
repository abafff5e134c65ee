#include "ilme/sensors/imu_sample.hpp"

#include <algorithm>

#include "ilme/model/csv.hpp"

namespace ilme::sensors {

bool ImuRecording::hasAccel() const {
  return std::any_of(samples.begin(), samples.end(),
                     [](const ImuSample& s) { return s.has_accel; });
}
bool ImuRecording::hasGyro() const {
  return std::any_of(samples.begin(), samples.end(), [](const ImuSample& s) { return s.has_gyro; });
}
bool ImuRecording::hasMag() const {
  return std::any_of(samples.begin(), samples.end(), [](const ImuSample& s) { return s.has_mag; });
}

const DeviceReference* ImuRecording::reference(DeviceReference::Kind kind) const {
  for (const DeviceReference& r : references) {
    if (r.kind == kind) return &r;
  }
  return nullptr;
}

std::string ImuRecording::brief() const {
  std::string out = format + ": " + std::to_string(samples.size()) + " samples";
  auto add = [&out](const char* name, double hz) {
    if (hz > 0) out += std::string(", ") + name + " " + formatFixed(hz, 1) + " Hz";
  };
  add("accelerometer", accel_rate_hz);
  add("gyroscope", gyro_rate_hz);
  add("magnetometer", mag_rate_hz);
  if (!samples.empty()) {
    out += ", " + formatFixed((samples.back().time_us - samples.front().time_us) * 1e-6, 1) + " s";
  }
  for (const DeviceReference& r : references) out += "; reference: " + r.name;
  return out;
}

}  // namespace ilme::sensors
