// Disturbances added to a synthetic sensor log (synth::simulateSensorLog) with known physics, for
// head_bench and the sensor tests: the head carried back and forth (a world-frame linear
// acceleration the accelerometer feels) and a magnet fixed in the room that the head walks past
// (a dipole field the magnetometer adds). The log's truth is unchanged: neither turns the head.
#pragma once

#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "ilme/synth/sensor_log.hpp"

namespace head_disturbances {

// The head carried back and forth along `axis_world` (east-north-up, any length) from log time
// from_s for whole cycles at `frequency_hz`: position A (1 - cos(w t)), so it starts and ends at
// rest where it started, with peak acceleration `peak_m_per_s2` (2 g: running, a stunt).
inline void addBackAndForth(ilme::synth::SensorLog& log, const glm::dvec3& axis_world,
                            double peak_m_per_s2, double frequency_hz, double from_s,
                            double cycles) {
  const double w = 2.0 * 3.14159265358979323846 * frequency_hz;
  const glm::dvec3 axis = glm::normalize(axis_world);
  const double to_s = from_s + cycles / frequency_hz;
  for (std::size_t i = 0; i < log.samples.size(); ++i) {
    const double t = log.samples[i].time_us * 1e-6;
    if (t < from_s || t >= to_s) continue;
    const glm::dvec3 a_world = axis * (peak_m_per_s2 * std::cos(w * (t - from_s)));
    log.samples[i].accel_m_per_s2 += glm::conjugate(log.world_from_phone[i]) * a_world;
  }
}

// A magnet (dipole moment `moment_am2` A m^2 along `moment_dir_world`) fixed in the room: the
// head walks past it along world x at `speed_m_per_s`, nearest (`closest_m`, along world y) at
// log time at_s. Its field B = mu0 / (4 pi r^3) (3 (m.r) r - m) is added in the phone's axes.
// A 1 cm^3 neodymium magnet is about 1 A m^2: 0.5 A m^2 gives 100 uT at 10 cm, 1 uT at 50 cm.
inline void addMagnetPass(ilme::synth::SensorLog& log, double at_s, double closest_m,
                          double speed_m_per_s, double moment_am2,
                          const glm::dvec3& moment_dir_world) {
  const glm::dvec3 m = glm::normalize(moment_dir_world) * moment_am2;
  for (std::size_t i = 0; i < log.samples.size(); ++i) {
    if (!log.samples[i].has_mag) continue;
    const double t = log.samples[i].time_us * 1e-6;
    // From the magnet to the head.
    const glm::dvec3 r(speed_m_per_s * (t - at_s), -closest_m, 0.0);
    const double d = glm::length(r);
    const glm::dvec3 u = r / d;
    const glm::dvec3 b_tesla = (3.0 * glm::dot(m, u) * u - m) * (1e-7 / (d * d * d));
    log.samples[i].mag_ut += glm::conjugate(log.world_from_phone[i]) * (b_tesla * 1e6);
  }
}

}  // namespace head_disturbances
