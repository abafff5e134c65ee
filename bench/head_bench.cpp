// Head accuracy (bench/README.md "Head accuracy"): RMS error per axis of tilt, imu6 and imu9 on
// synthetic sensor logs with truth over several seeds and motions, the 10-minute rest yaw drift,
// the tap-sync error, and the orientation RMSE on the real BROAD recordings scored as
// ../shared/data/imu/README.md says. Run from the repository root: build-*/bench/head_bench
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "ilme/model/csv.hpp"
#include "ilme/model/rotation.hpp"
#include "ilme/sensors/head.hpp"
#include "ilme/sensors/readers.hpp"
#include "ilme/sensors/sync.hpp"
#include "ilme/synth/sensor_log.hpp"

#ifndef ILME_BENCH_DATA
#define ILME_BENCH_DATA "../shared/data"  // run from the repository root
#endif

using namespace ilme;
using namespace ilme::sensors;

namespace {

struct Rms {
  double yaw = 0, pitch = 0, roll = 0;
  long n = 0;
  void add(const EulerDeg& e) {
    yaw += e.yaw_deg * e.yaw_deg, pitch += e.pitch_deg * e.pitch_deg,
        roll += e.roll_deg * e.roll_deg;
    ++n;
  }
  void print(const char* label) const {
    std::printf("  %-26s yaw %6.2f  pitch %6.2f  roll %6.2f deg RMS\n", label, std::sqrt(yaw / n),
                std::sqrt(pitch / n), std::sqrt(roll / n));
  }
};

ImuRecording recordingOf(const synth::SensorLog& log) {
  ImuRecording r;
  r.samples = log.samples;
  r.format = r.source = "synthetic";
  return r;
}

void scoreInto(Rms& rms, const Clip& head, const Clip& truth, bool tilt) {
  for (const Frame& f : head.frames()) {
    const auto t = truth.valueAt(f.time_ms);
    if (tilt) {
      // Tilt has no yaw: compare the angles (yaw error = truth's yaw).
      rms.add(EulerDeg{t->values[0], f.values[1] - t->values[1], f.values[2] - t->values[2]});
      continue;
    }
    const glm::dquat q(f.values[3], f.values[4], f.values[5], f.values[6]);
    const glm::dquat q_true(t->values[3], t->values[4], t->values[5], t->values[6]);
    rms.add(eulerFromQuat(glm::conjugate(q_true) * q));
  }
}

double broadRmse(const std::filesystem::path& path) {
  const ImuRecording rec = readSensors({path});
  HeadOptions h;
  h.mode = HeadMode::imu9;
  h.frame = HeadFrame::world;
  h.output_rate_hz = 0;
  FusionDiagnostics d;
  FusionOptions f = h.fusion;
  const std::vector<glm::dquat> q = estimateOrientation(rec.samples, f, &d);
  CsvReader csv(path);
  const std::size_t c[5] = {csv.requireColumn("ref_qw"), csv.requireColumn("ref_qx"),
                            csv.requireColumn("ref_qy"), csv.requireColumn("ref_qz"),
                            csv.requireColumn("movement")};
  double se = 0;
  long n = 0;
  std::size_t i = 0;
  while (csv.next() && i < q.size()) {
    double v[5];
    for (int k = 0; k < 5; ++k) v[k] = std::strtod(std::string(csv.field(c[k])).c_str(), nullptr);
    const std::size_t row = i++;
    if (v[4] != 1.0 || std::isnan(v[0])) continue;
    const glm::dquat e = q[row] * glm::conjugate(glm::dquat(v[0], v[1], v[2], v[3]));
    const double a = 2.0 * std::acos(std::min(1.0, std::abs(e.w)));
    se += a * a, ++n;
  }
  return std::sqrt(se / n) * 180.0 / 3.14159265358979323846;
}

}  // namespace

int main() {
  std::printf("Head accuracy (synthetic logs: 60 s, 100 Hz, gyro bias 0.5 deg/s, 3 taps)\n");
  const std::pair<synth::HeadMotion, const char*> motions[] = {{synth::HeadMotion::slow, "slow"},
                                                               {synth::HeadMotion::fast, "fast"},
                                                               {synth::HeadMotion::walk, "walk"}};
  for (const auto& [motion, name] : motions) {
    for (bool disturbed : {false, true}) {
      Rms tilt, imu6, imu9;
      for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        synth::SensorLogOptions o;
        o.seed = seed;
        o.duration_s = 60;
        o.motion = motion;
        o.tap_times_s = {0.5, 1.0, 1.5};
        if (disturbed) o.disturbance_start_s = 20, o.disturbance_duration_s = 10;
        const synth::SensorLog log = synth::simulateSensorLog(o);
        for (HeadMode m : {HeadMode::tilt, HeadMode::imu6, HeadMode::imu9}) {
          HeadOptions h;
          h.mode = m;
          h.offset_ms = static_cast<double>(o.sensor_lead_ms);
          h.limits.enabled = false;
          const HeadResult r = estimateHead(recordingOf(log), h);
          scoreInto(m == HeadMode::tilt   ? tilt
                    : m == HeadMode::imu6 ? imu6
                                          : imu9,
                    r.head, log.head_truth, m == HeadMode::tilt);
        }
      }
      std::printf(" %s motion%s, 4 seeds:\n", name,
                  disturbed ? " + 30 uT magnetic disturbance" : "");
      tilt.print("tilt (thesis)");
      imu6.print("imu6");
      imu9.print("imu9");
    }
  }

  // Rest drift: 10 minutes still, imu6 (no magnetometer) and imu9.
  for (bool mag : {false, true}) {
    synth::SensorLogOptions o;
    o.duration_s = 600;
    o.rate_hz = 50;
    o.motion = synth::HeadMotion::rest;
    o.with_magnetometer = mag;
    const synth::SensorLog log = synth::simulateSensorLog(o);
    HeadOptions h;
    h.mode = mag ? HeadMode::imu9 : HeadMode::imu6;
    h.offset_ms = static_cast<double>(o.sensor_lead_ms);
    const HeadResult r = estimateHead(recordingOf(log), h);
    double worst = 0;
    for (const Frame& f : r.head.frames()) worst = std::max(worst, std::abs(f.values[0]));
    std::printf("Rest 10 min, %s: max |yaw| %.3f deg (goal < 2)\n", mag ? "imu9" : "imu6", worst);
  }

  // Sync: taps vs clicks, several leads.
  double worst_sync = 0, sum_sync = 0;
  int ok = 0, runs = 0;
  for (int k = 0; k < 8; ++k) {
    synth::SensorLogOptions o;
    o.seed = 100 + k;
    o.duration_s = 6;
    o.sensor_lead_ms = 200 + 173 * k;
    o.tap_times_s = {0.8, 1.25, 1.9};
    o.motion = synth::HeadMotion::slow;
    const synth::SensorLog log = synth::simulateSensorLog(o);
    const int rate = 48000;
    std::vector<float> audio(static_cast<std::size_t>(rate * o.duration_s));
    std::mt19937 rng(k);
    std::normal_distribution<float> noise(0.0f, 0.01f);
    for (auto& a : audio) a = noise(rng);
    for (double t : o.tap_times_s) {
      const auto at = static_cast<std::size_t>(t * rate);
      for (int i = 0; i < 1200; ++i)
        audio[at + i] += 0.5f * std::exp(-i / 240.0f) * noise(rng) * 60;
    }
    const SyncResult s = estimateSyncOffset(log.samples, audio, rate, {});
    ++runs;
    if (s.estimated) {
      ++ok;
      const double err = std::abs(s.offset_ms - o.sensor_lead_ms);
      worst_sync = std::max(worst_sync, err), sum_sync += err;
    }
  }
  std::printf(
      "Sync from 3 taps: %d/%d found, mean error %.1f ms, worst %.1f ms (one frame at 30 "
      "fps = 33.3 ms)\n",
      ok, runs, ok ? sum_sync / ok : 0.0, worst_sync);

  const std::filesystem::path data = ILME_BENCH_DATA;
  for (const char* name : {"broad_02_slow_rotation.csv", "broad_24_tapping.csv"}) {
    const auto p = data / "imu" / name;
    if (!std::filesystem::exists(p)) {
      std::printf("BROAD %s: not found under %s\n", name, data.string().c_str());
      continue;
    }
    std::printf("BROAD %s: imu9 total RMSE %.3f deg (Madgwick baseline %s, goal <= 1.0)\n", name,
                broadRmse(p), std::string(name).find("02") != std::string::npos ? "1.50" : "1.77");
  }
  return 0;
}
