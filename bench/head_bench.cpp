// Head accuracy (bench/README.md "Head accuracy"): RMS error per axis of tilt, imu6 and imu9 on
// synthetic sensor logs with truth over several seeds and motions, the 10-minute rest yaw drift,
// the tap-sync error, and the orientation RMSE on the real BROAD recordings scored as
// ../shared/data/imu/README.md says (ILME_SHARED_DATA_DIR at configure time), and the devices'
// own orientation (head_bench_references.hpp): build/bench/head_bench
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "head_bench_references.hpp"  // the devices' own orientation (phones, GoPro)
#include "head_disturbances.hpp"      // the head carried, a magnet in the room
#include "ilme/model/csv.hpp"
#include "ilme/model/rotation.hpp"
#include "ilme/sensors/head.hpp"
#include "ilme/sensors/readers.hpp"
#include "ilme/sensors/sync.hpp"
#include "ilme/synth/sensor_log.hpp"

#ifndef ILME_BENCH_DATA
#define ILME_BENCH_DATA "../shared/data"  // CMake passes ILME_SHARED_DATA_DIR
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

// A BROAD trial: the IMU samples, the reference orientation (w = nan while occluded) and which
// samples are scored.
struct BroadTrial {
  std::vector<ImuSample> samples;
  std::vector<glm::dquat> reference;
  std::vector<bool> scored;
};

BroadTrial loadBroad(const std::filesystem::path& path) {
  BroadTrial trial;
  trial.samples = readSensors({path}).samples;
  CsvReader csv(path);
  const std::size_t c[5] = {csv.requireColumn("ref_qw"), csv.requireColumn("ref_qx"),
                            csv.requireColumn("ref_qy"), csv.requireColumn("ref_qz"),
                            csv.requireColumn("movement")};
  while (csv.next()) {
    double v[5];
    for (int k = 0; k < 5; ++k) v[k] = std::strtod(std::string(csv.field(c[k])).c_str(), nullptr);
    trial.reference.emplace_back(v[0], v[1], v[2], v[3]);
    trial.scored.push_back(v[4] == 1.0 && !std::isnan(v[0]));
  }
  return trial;
}

// The dataset's score: RMS of the error angle of q_est * conj(q_ref) over the scored samples,
// and of its inclination part alone (the angle between the two "up" directions).
struct BroadScore {
  double total_deg = 0, inclination_deg = 0;
  FusionDiagnostics diagnostics;
};

BroadScore broadScore(const BroadTrial& trial, const FusionOptions& options,
                      double* estimate_s = nullptr) {
  BroadScore score;
  const auto started = std::chrono::steady_clock::now();
  const std::vector<glm::dquat> q = estimateOrientation(trial.samples, options, &score.diagnostics);
  if (estimate_s) {
    *estimate_s +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  }
  double se = 0, se_inclination = 0;
  long n = 0;
  for (std::size_t i = 0; i < q.size() && i < trial.reference.size(); ++i) {
    if (!trial.scored[i]) continue;
    const glm::dquat e = q[i] * glm::conjugate(trial.reference[i]);
    const double a = 2.0 * std::acos(std::min(1.0, std::abs(e.w)));
    const glm::dvec3 up = glm::conjugate(q[i]) * glm::dvec3(0, 0, 1);
    const glm::dvec3 up_ref = glm::conjugate(trial.reference[i]) * glm::dvec3(0, 0, 1);
    const double b = std::acos(std::clamp(glm::dot(up, up_ref), -1.0, 1.0));
    se += a * a, se_inclination += b * b, ++n;
  }
  score.total_deg = std::sqrt(se / n) * 180.0 / 3.14159265358979323846;
  score.inclination_deg = std::sqrt(se_inclination / n) * 180.0 / 3.14159265358979323846;
  return score;
}

double broadRmse(const BroadTrial& trial, const FusionOptions& options) {
  return broadScore(trial, options).total_deg;
}

// How long the gyroscope lags the optical reference, s: the shift that best matches the
// gyroscope to the body rate between consecutive reference orientations (least squares over
// whole-sample shifts, refined by a parabola through the best three).
double gyroLagAgainstReference(const BroadTrial& trial) {
  const std::size_t n = std::min(trial.samples.size(), trial.reference.size());
  const double dt = (trial.samples[n - 1].time_us - trial.samples[0].time_us) * 1e-6 / (n - 1);
  std::vector<glm::dvec3> w_ref(n, glm::dvec3(NAN)), w_gyro(n);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    w_gyro[i] = (trial.samples[i].gyro_rad_per_s + trial.samples[i + 1].gyro_rad_per_s) * 0.5;
    glm::dquat d = glm::conjugate(trial.reference[i]) * trial.reference[i + 1];
    if (d.w < 0) d = -d;
    w_ref[i] = glm::dvec3(d.x, d.y, d.z) * (2.0 / dt);
  }
  constexpr int kMaxShift = 10;
  double cost[2 * kMaxShift + 1];
  for (int s = -kMaxShift; s <= kMaxShift; ++s) {
    double sum = 0;
    long count = 0;
    for (std::size_t i = kMaxShift; i + kMaxShift + 1 < n; ++i) {
      if (std::isnan(w_ref[i].x)) continue;
      const glm::dvec3 e = w_ref[i] - w_gyro[i + s];
      sum += glm::dot(e, e), ++count;
    }
    cost[s + kMaxShift] = sum / count;
  }
  int best = 1;
  for (int k = 1; k < 2 * kMaxShift; ++k) best = cost[k] < cost[best] ? k : best;
  const double y0 = cost[best - 1], y1 = cost[best], y2 = cost[best + 1];
  return (best - kMaxShift + 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)) * dt;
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

  // The head carried back and forth at 2 g, 1 Hz, for 60 s along a slanting line (up and
  // sideways) while it looks around slowly; and a magnet (0.5 A m^2) in the room that the head
  // walks past at 10 cm, 0.2 m/s (5 s within 0.5 m of it).
  {
    double worst_tilt = 0, sum2_tilt = 0, worst_heading = 0;
    long n = 0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      synth::SensorLogOptions o;
      o.seed = seed;
      o.duration_s = 70;
      synth::SensorLog log = synth::simulateSensorLog(o);
      head_disturbances::addBackAndForth(log, glm::dvec3(1.0, 0.3, 1.0), 2.0 * 9.80665, 1.0, 5.0,
                                         60.0);
      HeadOptions h;
      h.mode = HeadMode::imu9;
      h.offset_ms = static_cast<double>(o.sensor_lead_ms);
      h.limits.enabled = false;
      const HeadResult r = estimateHead(recordingOf(log), h);
      for (const Frame& f : r.head.frames()) {
        const auto t = log.head_truth.valueAt(f.time_ms);
        const glm::dquat q(f.values[3], f.values[4], f.values[5], f.values[6]);
        const glm::dquat q_true(t->values[3], t->values[4], t->values[5], t->values[6]);
        const glm::dvec3 up = glm::conjugate(q) * glm::dvec3(0, 1, 0);
        const glm::dvec3 up_true = glm::conjugate(q_true) * glm::dvec3(0, 1, 0);
        const double e = std::acos(std::clamp(glm::dot(up, up_true), -1.0, 1.0)) * 180.0 /
                         3.14159265358979323846;
        worst_tilt = std::max(worst_tilt, e), sum2_tilt += e * e, ++n;
      }

      synth::SensorLogOptions m = o;
      m.duration_s = 40;
      synth::SensorLog clean = synth::simulateSensorLog(m);
      synth::SensorLog passed = clean;
      head_disturbances::addMagnetPass(passed, 20.0, 0.10, 0.2, 0.5, glm::dvec3(0.3, -0.5, 0.8));
      const HeadResult a = estimateHead(recordingOf(clean), h);
      const HeadResult b = estimateHead(recordingOf(passed), h);
      for (std::size_t i = 0; i < a.head.size() && i < b.head.size(); ++i) {
        double d = std::abs(a.head[i].values[0] - b.head[i].values[0]);
        worst_heading = std::max(worst_heading, std::min(d, 360.0 - d));
      }
    }
    std::printf(
        "Head carried back and forth at 2 g for 60 s, imu9, 4 seeds: tilt error RMS %.2f, max "
        "%.2f deg (goal max <= 2)\n",
        std::sqrt(sum2_tilt / double(n)), worst_tilt);
    std::printf(
        "A magnet passed at 10 cm (0.5 A m^2, 5 s within 0.5 m), imu9, 4 seeds: heading "
        "changed by at most %.2f deg (goal <= 2)\n",
        worst_heading);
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
  head_bench_references::run(data);

  // The seven shared BROAD trials (../shared/data/imu/README.md), defaults, as
  // `ilme head FILE --frame world --rate 0` scores them: Ilme before issue 12 and the published
  // Madgwick figures (beta 0.12 tuned over all 39 trials) beside.
  struct TrialInfo {
    const char* file;
    const char* what;
    double before_deg;    // Ilme before issue 12 (main at e893645), total RMSE
    double madgwick_deg;  // published
  };
  const TrialInfo trials[] = {
      {"broad_02_slow_rotation.csv", "02 slow rotation", 0.75, 1.50},
      {"broad_16_fast_translation.csv", "16 fast translation", 28.87, 4.82},
      {"broad_24_tapping.csv", "24 tapping", 1.04, 1.77},
      {"broad_25_tapping_translation.csv", "25 tapping during translation", 2.21, 3.92},
      {"broad_27_phone_vibration.csv", "27 phone vibration", 3.90, 10.62},
      {"broad_31_stationary_magnet.csv", "31 stationary magnet", 7.96, 3.49},
      {"broad_33_attached_magnet.csv", "33 magnet attached 2 cm away", 1.66, 7.09},
  };
  std::vector<BroadTrial> loaded;
  for (const TrialInfo& trial : trials) {
    const auto p = data / "imu" / trial.file;
    if (!std::filesystem::exists(p)) {
      std::printf("BROAD %s: not found under %s\n", trial.file, data.string().c_str());
      return 0;
    }
    loaded.push_back(loadBroad(p));
  }
  HeadOptions defaults;
  std::printf(
      "\nBROAD imu9, defaults, total RMSE in deg (`ilme head FILE --frame world --rate 0`; "
      "goals: each at most Madgwick's, mean at most 1.5)\n");
  std::printf(
      "| trial | Ilme before | Ilme | of which inclination | Madgwick (published) | "
      "accelerometer / magnetometer ignored, s |\n|---|---:|---:|---:|---:|---:|\n");
  double sum_before = 0, sum_now = 0, sum_madgwick = 0;
  std::int64_t samples = 0;
  double offline_s = 0;
  for (std::size_t k = 0; k < loaded.size(); ++k) {
    const BroadScore score = broadScore(loaded[k], defaults.fusion, &offline_s);
    samples += static_cast<std::int64_t>(loaded[k].samples.size());
    double accel_s = 0, mag_s = 0;
    for (const TimeSpan& span : score.diagnostics.accel_ignored_spans) accel_s += span.length();
    for (const TimeSpan& span : score.diagnostics.mag_ignored_spans) mag_s += span.length();
    std::printf("| %s | %.2f | %.2f | %.2f | %.2f | %.0f / %.0f |\n", trials[k].what,
                trials[k].before_deg, score.total_deg, score.inclination_deg,
                trials[k].madgwick_deg, accel_s, mag_s);
    sum_before += trials[k].before_deg, sum_now += score.total_deg;
    sum_madgwick += trials[k].madgwick_deg;
  }
  const double n_trials = static_cast<double>(loaded.size());
  std::printf("| mean of the seven | %.2f | %.2f | | %.2f | |\n", sum_before / n_trials,
              sum_now / n_trials, sum_madgwick / n_trials);

  // Cost: the causal filter's update alone (what a live preview would run) and the whole offline
  // estimate (offset and lag fits, three passes), per imu9 sample, over all seven trials.
  double update_s = 0;
  for (const BroadTrial& trial : loaded) {
    OrientationFusion filter(defaults.fusion);
    filter.initialize(trial.samples.front().accel_m_per_s2, &trial.samples.front().mag_ut);
    double checksum = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < trial.samples.size(); ++i) {
      const double dt =
          i == 0 ? 0.0 : (trial.samples[i].time_us - trial.samples[i - 1].time_us) * 1e-6;
      filter.update(trial.samples[i], dt);
      checksum += filter.world_from_sensor().w;
    }
    update_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!std::isfinite(checksum)) std::printf("(non-finite orientation)\n");
  }
  std::printf(
      "Cost per imu9 sample: filter update %.3f us (goal <= 1); whole offline estimate %.3f us "
      "(%lld samples)\n",
      update_s / double(samples) * 1e6, offline_s / double(samples) * 1e6,
      static_cast<long long>(samples));

  // The sensor's gyroscope lags the optical reference: measured on trials 02 and 24, one constant
  // for the sensor (the mean), given to the filter as its gyro delay.
  const std::size_t lag_trials[] = {0, 2};
  double lag_sum_s = 0;
  std::printf("BROAD gyroscope lag behind the optical reference (rate cross-correlation):");
  for (std::size_t k : lag_trials) {
    const double lag_s = gyroLagAgainstReference(loaded[k]);
    lag_sum_s += lag_s;
    std::printf(" trial %.2s %.2f ms", trials[k].what, lag_s * 1e3);
  }
  const double sensor_lag_s = lag_sum_s / 2.0;
  std::printf("; the sensor's constant %.2f ms\n", sensor_lag_s * 1e3);
  FusionOptions delayed = defaults.fusion;
  delayed.gyro_delay_s = sensor_lag_s;
  for (std::size_t k : lag_trials) {
    std::printf("BROAD %s: imu9 total RMSE %.3f deg with --gyro-delay-ms %.2f\n", trials[k].what,
                broadRmse(loaded[k], delayed), sensor_lag_s * 1e3);
  }
  return 0;
}
