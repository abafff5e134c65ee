// head_bench's section on the devices' own orientation (issue 17; bench/README.md "Head accuracy"):
//  - synthetic Sensor Logger exports made from known truth in each platform's real layout (iOS:
//    AccelerometerUncalibrated in g and gravity toward the Earth in m/s^2, no magnetometer;
//    Android: +9.81 up, with magnetometer), their Orientation.csv the true attitude: Ilme's
//    inclination (and heading) against it, read back through the readers;
//  - the real GoPro clips in ../shared/data/gpmf: Ilme against the camera's own CORI (relative
//    rotation) and GRAV (inclination), with what the reader noted (the IMU's lag, MAGN).
// Set ILME_BENCH_KEEP_EXPORTS=DIR to keep the synthetic exports (for running other builds of
// `ilme head` on them).
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "ilme/sensors/head.hpp"
#include "ilme/sensors/readers.hpp"
#include "ilme/synth/sensor_log.hpp"

namespace head_bench_references {

namespace detail {

using namespace ilme;
using namespace ilme::sensors;

inline void writeCsv(const std::filesystem::path& path, const std::string& header,
                     const std::vector<std::vector<double>>& rows) {
  std::ofstream out(path);
  out << header << '\n';
  char buf[48];
  for (const auto& row : rows) {
    // time (ns since the epoch), seconds_elapsed, values.
    std::snprintf(buf, sizeof buf, "%lld,%.6f",
                  1663326946000000000LL + static_cast<long long>(std::llround(row[0] * 1e9)),
                  row[0]);
    out << buf;
    for (std::size_t k = 1; k < row.size(); ++k) {
      std::snprintf(buf, sizeof buf, ",%.9g", row[k]);
      out << buf;
    }
    out << '\n';
  }
}

// One export of `log` in the platform's real layout, its Orientation.csv the truth.
inline void writeExport(const std::filesystem::path& dir, const synth::SensorLog& log, bool ios) {
  std::filesystem::create_directories(dir);
  constexpr double g = kStandardGravity;
  std::vector<std::vector<double>> user, gravity, gyro, mag, raw, orient;
  for (std::size_t i = 0; i < log.samples.size(); ++i) {
    const ImuSample& s = log.samples[i];
    const double t = s.time_us * 1e-6;
    const glm::dquat& q = log.world_from_phone[i];
    const glm::dvec3 up_g = glm::conjugate(q) * glm::dvec3(0, 0, g);  // gravity's reading, up
    const glm::dvec3 lin = s.accel_m_per_s2 - up_g;
    const double sign = ios ? -1.0 : 1.0;  // iOS: toward the Earth
    const glm::dvec3 gr = up_g * sign, us = lin * sign;
    gravity.push_back({t, gr.z, gr.y, gr.x});
    user.push_back({t, us.z, us.y, us.x});
    gyro.push_back({t, s.gyro_rad_per_s.z, s.gyro_rad_per_s.y, s.gyro_rad_per_s.x});
    if (ios) {
      const glm::dvec3 r = -s.accel_m_per_s2 / g;
      raw.push_back({t, r.z, r.y, r.x});
      // time,seconds_elapsed,yaw,qx,qz,roll,qw,qy,pitch
      orient.push_back({t, 0.0, q.x, q.z, 0.0, q.w, q.y, 0.0});
    } else {
      mag.push_back({t, s.mag_ut.z, s.mag_ut.y, s.mag_ut.x});
      // time,seconds_elapsed,qz,qy,qx,qw,roll,pitch,yaw
      orient.push_back({t, q.z, q.y, q.x, q.w, 0.0, 0.0, 0.0});
    }
  }
  const std::string zyx = "time,seconds_elapsed,z,y,x";
  writeCsv(dir / "Accelerometer.csv", zyx, user);
  writeCsv(dir / "Gravity.csv", zyx, gravity);
  writeCsv(dir / "Gyroscope.csv", zyx, gyro);
  std::ofstream meta(dir / "Metadata.csv");
  meta << "version,device name,recording time,platform,appVersion,device id,sensors,"
          "sampleRateMs\n";
  if (ios) {
    writeCsv(dir / "AccelerometerUncalibrated.csv", zyx, raw);
    writeCsv(dir / "GyroscopeUncalibrated.csv", zyx, gyro);
    writeCsv(dir / "Orientation.csv", "time,seconds_elapsed,yaw,qx,qz,roll,qw,qy,pitch", orient);
    meta << "3,iPhone 12 mini,2022-09-16_11-15-46,ios,1.10.4,0,"
            "Accelerometer|Gravity|Gyroscope|Orientation|GyroscopeUncalibrated|"
            "AccelerometerUncalibrated,10|10|10|10|10|10\n";
  } else {
    writeCsv(dir / "Magnetometer.csv", zyx, mag);
    writeCsv(dir / "Orientation.csv", "time,seconds_elapsed,qz,qy,qx,qw,roll,pitch,yaw", orient);
    meta << "3,Pixel 6,2022-09-16_11-15-46,android,1.10.4,0,"
            "Accelerometer|Gravity|Gyroscope|Magnetometer|Orientation,10|10|10|10|10\n";
  }
}

// As `ilme head` estimates by default (the head frame: the rig's lever arm removed), or the
// sensor's own orientation (--frame world, no lever arm).
inline HeadResult estimate(const ImuRecording& r, HeadFrame frame) {
  HeadOptions o;
  o.frame = frame;
  o.output_rate_hz = 0;
  return estimateHead(r, o);
}

struct Acc {
  double sum = 0, worst = 0;
  int n = 0;
  void add(double rms, double max) { sum += rms * rms, worst = std::max(worst, max), ++n; }
  double rms() const { return n ? std::sqrt(sum / n) : NAN; }
};

}  // namespace detail

inline void run(const std::filesystem::path& data) {
  using namespace detail;
  const char* keep = std::getenv("ILME_BENCH_KEEP_EXPORTS");
  const std::filesystem::path root =
      keep ? std::filesystem::path(keep)
           : std::filesystem::temp_directory_path() /
                 ("ilme-head-bench-exports-" + std::to_string(std::random_device{}()));
  std::printf(
      "The devices' own orientation (synthetic Sensor Logger exports from known truth, 30 s, "
      "100 Hz, 3 seeds; Orientation.csv = the truth; read back through the readers)\n");
  const std::pair<synth::HeadMotion, const char*> motions[] = {{synth::HeadMotion::slow, "slow"},
                                                               {synth::HeadMotion::fast, "fast"},
                                                               {synth::HeadMotion::walk, "walk"}};
  for (bool ios : {true, false}) {
    for (const auto& [motion, name] : motions) {
      Acc incl[2], heading[2];  // default (head frame), --frame world
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        synth::SensorLogOptions o;
        o.seed = seed;
        o.duration_s = 30;
        o.motion = motion;
        o.with_magnetometer = !ios;
        const synth::SensorLog log = synth::simulateSensorLog(o);
        const auto dir =
            root / ((ios ? "ios-" : "android-") + std::string(name) + "-" + std::to_string(seed));
        writeExport(dir, log, ios);
        const ImuRecording recording = readSensors({dir});
        for (int f = 0; f < 2; ++f) {
          const HeadResult h = estimate(recording, f == 0 ? HeadFrame::head : HeadFrame::world);
          for (const auto& r : h.summary.references) {
            incl[f].add(*r.inclination_rms_deg, *r.inclination_max_deg);
            if (r.heading_rms_deg) heading[f].add(*r.heading_rms_deg, *r.heading_rms_deg);
          }
        }
      }
      for (int f = 0; f < 2; ++f) {
        std::printf("  %-7s %-4s %-14s vs its Orientation.csv: inclination %.2f deg RMS (max %.2f)",
                    ios ? "iOS" : "Android", name, f == 0 ? "(default)" : "(--frame world)",
                    incl[f].rms(), incl[f].worst);
        if (heading[f].n) std::printf(", heading %.2f deg RMS", heading[f].rms());
        std::printf("%s\n", f == 0 ? " (goal: inclination <= 1.0)" : "");
      }
    }
  }
  if (keep) {
    std::printf("  exports kept in %s\n", root.string().c_str());
  } else {
    std::error_code ec;
    std::filesystem::remove_all(root, ec);
  }

  for (const char* clip : {"hero7.mp4", "max-heromode.mp4"}) {
    const auto path = data / "gpmf" / clip;
    if (!std::filesystem::exists(path)) {
      std::printf("GoPro %s: not found under %s\n", clip, data.string().c_str());
      continue;
    }
    const ImuRecording r = readSensors({path});
    const HeadResult h = estimate(r, HeadFrame::world);
    std::printf("GoPro %s (%s, %s):\n", clip, r.brief().c_str(),
                std::string(toString(h.summary.mode)).c_str());
    for (const auto& note : r.notes) std::printf("  note: %s\n", note.c_str());
    if (h.summary.references.empty()) std::printf("  no CORI or GRAV in this clip\n");
    for (const auto& a : h.summary.references) {
      std::printf("  vs %s%s\n", a.brief().c_str(), a.inclination_rms_deg ? " (goal <= 1.0)" : "");
    }
  }
}

}  // namespace head_bench_references
