// Fusion, tilt, head output and sync against synthetic sensor logs with truth.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <glm/geometric.hpp>
#include <random>

#include "ilme/model/rotation.hpp"
#include "ilme/sensors/fusion.hpp"
#include "ilme/sensors/head.hpp"
#include "ilme/sensors/head_csv.hpp"
#include "ilme/sensors/sync.hpp"
#include "test_support.hpp"
// test_sensors links only ilme_sensors; the synthetic sensor log (synth/, a later layer) is
// compiled in here so these tests can score against its truth.
#include "../../src/synth/sensor_log.cpp"

using namespace ilme;
using namespace ilme::sensors;

namespace {
constexpr double kRad = 3.14159265358979323846 / 180.0;

struct AxisRms {
  double yaw = 0, pitch = 0, roll = 0;
};

// RMS per axis of the head clip against the truth, on the head clip's frames.
AxisRms score(const Clip& head, const Clip& truth) {
  AxisRms r;
  int n = 0;
  for (const Frame& f : head.frames()) {
    const auto t = truth.valueAt(f.time_ms);
    const glm::dquat q(f.values[3], f.values[4], f.values[5], f.values[6]);
    const glm::dquat q_true(t->values[3], t->values[4], t->values[5], t->values[6]);
    const EulerDeg e = eulerFromQuat(glm::conjugate(q_true) * q);
    r.yaw += e.yaw_deg * e.yaw_deg, r.pitch += e.pitch_deg * e.pitch_deg;
    r.roll += e.roll_deg * e.roll_deg, ++n;
  }
  r.yaw = std::sqrt(r.yaw / n), r.pitch = std::sqrt(r.pitch / n), r.roll = std::sqrt(r.roll / n);
  return r;
}

ImuRecording recordingOf(const synth::SensorLog& log) {
  ImuRecording r;
  r.samples = log.samples;
  r.format = "synthetic";
  r.source = "synthetic";
  return r;
}

HeadOptions headOptions(const synth::SensorLogOptions& o, HeadMode mode) {
  HeadOptions h;
  h.mode = mode;
  h.offset_ms = static_cast<double>(o.sensor_lead_ms);
  h.limits.enabled = false;
  return h;
}
}  // namespace

TEST_CASE("imu9 follows slow head motion with a 0.5 deg/s gyro bias within 1 deg per axis") {
  synth::SensorLogOptions o;
  o.seed = 3;
  o.duration_s = 40;
  o.tap_times_s = {0.5, 1.0, 1.5};
  const synth::SensorLog log = simulateSensorLog(o);
  const HeadResult r = estimateHead(recordingOf(log), headOptions(o, HeadMode::imu9));
  const AxisRms e = score(r.head, log.head_truth);
  CHECK(e.yaw < 1.0);
  CHECK(e.pitch < 1.0);
  CHECK(e.roll < 1.0);
  CHECK(r.summary.fusion.accel_rejected > 0);  // the taps
}

TEST_CASE("imu6 learns the gyroscope bias at rest to within 0.02 deg/s despite taps") {
  synth::SensorLogOptions o;
  o.seed = 5;
  o.duration_s = 20;
  o.motion = synth::HeadMotion::rest;
  o.with_magnetometer = false;
  o.tap_times_s = {1.0, 1.5, 2.0, 2.5};
  const synth::SensorLog log = simulateSensorLog(o);
  FusionOptions f;
  f.use_magnetometer = false;
  FusionDiagnostics d;
  estimateOrientation(log.samples, f, &d);
  CHECK(glm::length(d.gyro_bias_rad_per_s - log.gyro_bias_rad_per_s) < 0.02 * kRad);
  CHECK(d.rest_samples > 1000);
}

TEST_CASE("imu6 yaw stays within 2 degrees over 10 minutes at rest") {
  synth::SensorLogOptions o;
  o.seed = 7;
  o.duration_s = 600;
  o.rate_hz = 50;
  o.motion = synth::HeadMotion::rest;
  o.with_magnetometer = false;
  const synth::SensorLog log = simulateSensorLog(o);
  const HeadResult r = estimateHead(recordingOf(log), headOptions(o, HeadMode::imu6));
  double worst = 0;
  for (const Frame& f : r.head.frames()) worst = std::max(worst, std::abs(f.values[0]));
  CHECK(worst < 2.0);
}

TEST_CASE("imu9 ignores a magnetic disturbance instead of turning the head") {
  synth::SensorLogOptions o;
  o.seed = 11;
  o.duration_s = 30;
  o.disturbance_start_s = 10;
  o.disturbance_duration_s = 8;
  o.disturbance_ut = 30;
  const synth::SensorLog log = simulateSensorLog(o);
  const HeadResult r = estimateHead(recordingOf(log), headOptions(o, HeadMode::imu9));
  CHECK(r.summary.fusion.mag_rejected > 400);
  CHECK(score(r.head, log.head_truth).yaw < 1.0);
}

TEST_CASE("tilt mode recovers small pitch and roll and leaves yaw at zero") {
  synth::SensorLogOptions o;
  o.seed = 2;
  o.duration_s = 30;
  o.motion_scale = 0.4;
  const synth::SensorLog log = simulateSensorLog(o);
  const HeadResult r = estimateHead(recordingOf(log), headOptions(o, HeadMode::tilt));
  double pitch = 0, roll = 0;
  int n = 0;
  for (const Frame& f : r.head.frames()) {
    const auto t = log.head_truth.valueAt(f.time_ms);
    CHECK(std::abs(f.values[0]) < 1e-9);
    pitch += std::pow(f.values[1] - t->values[1], 2),
        roll += std::pow(f.values[2] - t->values[2], 2);
    ++n;
  }
  CHECK(std::sqrt(pitch / n) < 3.0);
  CHECK(std::sqrt(roll / n) < 3.0);
}

TEST_CASE("the neutral pose becomes zero and the neck limits clamp") {
  synth::SensorLogOptions o;
  o.seed = 4;
  o.duration_s = 20;
  const synth::SensorLog log = simulateSensorLog(o);
  HeadOptions h = headOptions(o, HeadMode::imu9);
  h.neutral_s = 8.0;
  h.limits.enabled = true;
  h.limits.yaw_deg = 20;
  const HeadResult r = estimateHead(recordingOf(log), h);
  const auto at = r.head.valueAt(8000);
  CHECK(std::abs(at->values[0]) < 2.0);
  CHECK(std::abs(at->values[1]) < 2.0);
  double worst = 0;
  for (const Frame& f : r.head.frames()) worst = std::max(worst, std::abs(f.values[0]));
  CHECK(worst <= 20.0 + 1e-9);
  CHECK(r.summary.clamped > 0);
}

TEST_CASE("sync recovers the sensor lead from taps and clicks within one video frame") {
  synth::SensorLogOptions o;
  o.seed = 9;
  o.duration_s = 8;
  o.sensor_lead_ms = 730;
  o.tap_times_s = {1.0, 1.4, 2.1};
  const synth::SensorLog log = simulateSensorLog(o);
  // Audio on the video clock: noise plus a sharp click at each tap.
  const int rate = 16000;
  std::vector<float> audio(static_cast<std::size_t>(rate * o.duration_s));
  std::mt19937 rng(1);
  std::normal_distribution<float> noise(0.0f, 0.005f);
  for (auto& a : audio) a = noise(rng);
  for (double t : o.tap_times_s) {
    const auto at = static_cast<std::size_t>(t * rate);
    for (int k = 0; k < 400; ++k) audio[at + k] += 0.6f * std::exp(-k / 80.0f) * (k % 2 ? 1 : -1);
  }
  SyncOptions s;
  s.fallback_offset_ms = 500;
  const SyncResult found = estimateSyncOffset(log.samples, audio, rate, s);
  CHECK(found.estimated);
  CHECK(found.matched == 3);
  CHECK(std::abs(found.offset_ms - 730.0) < 33.0);

  // No gesture: the fallback, and it says so.
  std::vector<float> quiet(audio.size());
  for (auto& a : quiet) a = noise(rng);
  const SyncResult none = estimateSyncOffset(log.samples, quiet, rate, s);
  CHECK_FALSE(none.estimated);
  CHECK(none.offset_ms == 500.0);
  CHECK_THAT(none.brief(), Catch::Contains("no sync gesture"));
}

TEST_CASE("head CSV writes and reads back exactly, and refuses a non-unit quaternion") {
  ilme::test::TempDir dir;
  Clip head(headLayout());
  for (int i = 0; i < 3; ++i) {
    const glm::dquat q = quatFromEuler(EulerDeg{10.0 * i, -5.0, 3.0});
    const EulerDeg e = eulerFromQuat(q);
    Frame f(i * 10, 7);
    const double v[7] = {e.yaw_deg, e.pitch_deg, e.roll_deg, q.w, q.x, q.y, q.z};
    for (std::size_t c = 0; c < 7; ++c) f.set(c, v[c]);
    head.append(f);
  }
  writeHeadCsv(head, dir / "head.csv");
  CHECK(ilme::test::readText(dir / "head.csv")
            .rfind("time_ms,yaw_deg,pitch_deg,roll_deg,qw,qx,qy,qz\n", 0) == 0);
  const Clip back = readHeadCsv(dir / "head.csv");
  REQUIRE(back.size() == 3);
  CHECK(back[2].values == head[2].values);
  ilme::test::writeText(dir / "bad.csv",
                        "time_ms,yaw_deg,pitch_deg,roll_deg,qw,qx,qy,qz\n0,0,0,0,2,0,0,0\n");
  CHECK_THROWS_WITH(readHeadCsv(dir / "bad.csv"), Catch::Contains("bad.csv:2:"));
}

TEST_CASE("ilme head writes a head CSV and exits 1 naming the file and line on bad input") {
  ilme::test::TempDir dir;
  const std::string bin = ILME_BINARY;
  const auto out = (dir / "head.csv").string();
  const std::string broad =
      (ilme::test::testData() / "imu" / "broad_02_slow_rotation_30-50s.csv").string();
  int rc = std::system(
      (bin + " head '" + broad + "' -o '" + out + "' > '" + (dir / "log.txt").string() + "' 2>&1")
          .c_str());
  CHECK(WEXITSTATUS(rc) == 0);
  CHECK(ilme::test::readText(out).rfind("time_ms,yaw_deg,pitch_deg,roll_deg,qw,qx,qy,qz\n", 0) ==
        0);

  ilme::test::writeText(
      dir / "nan.csv",
      "time_s,accel_x_m_s2,accel_y_m_s2,accel_z_m_s2\n0,0,0,9.8\n0.01,nan,0,9.8\n");
  rc = std::system((bin + " head '" + (dir / "nan.csv").string() + "' -o '" + out + "' > '" +
                    (dir / "err.txt").string() + "' 2>&1")
                       .c_str());
  CHECK(WEXITSTATUS(rc) == 1);
  CHECK_THAT(ilme::test::readText(dir / "err.txt"), Catch::Contains("nan.csv:3:"));

  rc = std::system(
      (bin + " head '" + broad + "' -o '" + out + "' --mode spin > /dev/null 2>&1").c_str());
  CHECK(WEXITSTATUS(rc) == 2);
}

TEST_CASE("imu9 survives fast turns and nods within 1 deg per axis (arm swing removed)") {
  synth::SensorLogOptions o;
  o.seed = 6;
  o.duration_s = 30;
  o.motion = synth::HeadMotion::fast;
  o.tap_times_s = {0.5, 1.0};
  const synth::SensorLog log = simulateSensorLog(o);
  const HeadResult r = estimateHead(recordingOf(log), headOptions(o, HeadMode::imu9));
  const AxisRms e = score(r.head, log.head_truth);
  CHECK(e.yaw < 1.0);
  CHECK(e.pitch < 1.0);
  CHECK(e.roll < 1.0);
}

TEST_CASE("a magnetometer offset of 20 uT is found to within 1.5 uT and removed before heading") {
  synth::SensorLogOptions o;
  o.seed = 8;
  o.duration_s = 40;
  o.motion = synth::HeadMotion::fast;
  o.mag_offset_ut = glm::dvec3(12.0, -15.0, 4.0);
  const synth::SensorLog log = simulateSensorLog(o);
  const std::optional<glm::dvec3> offset = fitMagnetometerOffset(log.samples);
  REQUIRE(offset.has_value());
  CHECK(glm::length(*offset - o.mag_offset_ut) < 1.5);

  const HeadResult fitted = estimateHead(recordingOf(log), headOptions(o, HeadMode::imu9));
  CHECK(fitted.summary.fusion.mag_offset_applied);
  CAPTURE(score(fitted.head, log.head_truth).yaw);
  CHECK(score(fitted.head, log.head_truth).yaw < 1.0);
  HeadOptions raw = headOptions(o, HeadMode::imu9);
  raw.fusion.mag_hard_iron = false;
  const HeadResult left = estimateHead(recordingOf(log), raw);
  CHECK(score(left.head, log.head_truth).yaw > 2.0 * score(fitted.head, log.head_truth).yaw);
}

TEST_CASE("a calibrated magnetometer is left as it is: noise is not fitted as an offset") {
  synth::SensorLogOptions o;
  o.seed = 8;
  o.duration_s = 40;
  o.motion = synth::HeadMotion::fast;
  o.mag_noise_ut = 1.0;
  const synth::SensorLog log = simulateSensorLog(o);
  CHECK_FALSE(fitMagnetometerOffset(log.samples).has_value());
}

TEST_CASE("the gyroscope is read later by its delay, interpolated between its samples") {
  std::vector<ImuSample> s(4);
  for (int i = 0; i < 4; ++i) {
    s[i].time_us = i * 10000;  // 100 Hz
    s[i].has_gyro = true;
    s[i].gyro_rad_per_s = glm::dvec3(double(i), -2.0 * i, 0.5);
  }
  const std::vector<ImuSample> late = readLater(s, Reading::gyroscope, 0.004);  // 0.4 of a sample
  CHECK(late[0].gyro_rad_per_s.x == Approx(0.4));
  CHECK(late[1].gyro_rad_per_s.y == Approx(-2.8));
  CHECK(late[3].gyro_rad_per_s.x == Approx(3.0));  // held at the end
  CHECK(late[2].time_us == 20000);                 // times are kept
  const std::vector<ImuSample> early = readLater(s, Reading::gyroscope, -0.015);
  CHECK(early[0].gyro_rad_per_s.x == Approx(0.0));  // held at the start
  CHECK(early[2].gyro_rad_per_s.x == Approx(0.5));
}

TEST_CASE(
    "a gyroscope 5 ms late costs accuracy in fast turns, and its delay setting wins it back") {
  synth::SensorLogOptions o;
  o.seed = 6;
  o.duration_s = 30;
  o.rate_hz = 200;
  o.motion = synth::HeadMotion::fast;
  const synth::SensorLog on_time = simulateSensorLog(o);
  o.gyro_delay_ms = 5.0;
  const synth::SensorLog late = simulateSensorLog(o);
  auto rms = [&](const synth::SensorLog& log, double delay_s) {
    HeadOptions h = headOptions(o, HeadMode::imu9);
    h.fusion.gyro_delay_s = delay_s;
    const AxisRms e = score(estimateHead(recordingOf(log), h).head, log.head_truth);
    return std::sqrt(e.yaw * e.yaw + e.pitch * e.pitch + e.roll * e.roll);
  };
  const double reference = rms(on_time, 0.0);
  const double uncorrected = rms(late, 0.0);
  const double corrected = rms(late, 0.005);
  CHECK(uncorrected > reference + 0.2);
  CHECK(corrected < reference + 0.05);
}

TEST_CASE("imu9 follows a walking actor within 1 deg per axis: the steps' bob does not tilt it") {
  synth::SensorLogOptions o;
  o.seed = 2;
  o.duration_s = 40;
  o.motion = synth::HeadMotion::walk;
  o.tap_times_s = {0.5, 1.0, 1.5};
  const synth::SensorLog log = simulateSensorLog(o);
  const HeadResult r = estimateHead(recordingOf(log), headOptions(o, HeadMode::imu9));
  const AxisRms e = score(r.head, log.head_truth);
  CAPTURE(e.yaw, e.pitch, e.roll);
  CHECK(e.yaw < 1.0);
  CHECK(e.pitch < 1.0);
  CHECK(e.roll < 1.0);
  CHECK(r.summary.fusion.accel_rejected > 0);  // the taps are still ignored
}

TEST_CASE(
    "the magnetometer's lag behind the gyroscope is measured from the recording within 1 ms") {
  synth::SensorLogOptions o;
  o.seed = 4;
  o.duration_s = 40;
  o.rate_hz = 200;
  o.motion = synth::HeadMotion::fast;
  o.mag_offset_ut = glm::dvec3(3.0, -2.0, 1.0);  // the fit of the lag allows for hard iron
  const synth::SensorLog on_time = simulateSensorLog(o);
  CHECK(std::abs(estimateMagnetometerLag(on_time.samples).value_or(0.0)) < 0.001);
  o.mag_delay_ms = 12.0;
  const synth::SensorLog late = simulateSensorLog(o);
  const std::optional<double> lag_s = estimateMagnetometerLag(late.samples);
  REQUIRE(lag_s.has_value());
  CHECK(*lag_s == Approx(0.012).margin(0.001));

  const HeadResult r = estimateHead(recordingOf(late), headOptions(o, HeadMode::imu9));
  CHECK(r.summary.fusion.mag_lag_s == Approx(0.012).margin(0.001));
  CHECK(score(r.head, late.head_truth).yaw < 1.0);
}

TEST_CASE("a head at rest gives no magnetometer lag to cancel") {
  synth::SensorLogOptions o;
  o.duration_s = 20;
  o.motion = synth::HeadMotion::rest;
  o.mag_delay_ms = 12.0;
  CHECK_FALSE(estimateMagnetometerLag(simulateSensorLog(o).samples).has_value());
}
