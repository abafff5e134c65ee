// The orientation filter against an actor who moves (issue 12): the head carried at 2 g, a magnet
// in the room, an attached magnet's offset, and excerpts of BROAD's real recordings of fast
// translation and a stationary magnet (tests/data/README.md) scored as the dataset scores them.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <glm/geometric.hpp>
#include <string>

#include "../../bench/head_disturbances.hpp"
#include "ilme/model/csv.hpp"
#include "ilme/sensors/fusion.hpp"
#include "ilme/sensors/head.hpp"
#include "ilme/sensors/readers.hpp"
#include "ilme/synth/sensor_log.hpp"  // compiled into test_sensors by estimation_test.cpp
#include "test_support.hpp"

using namespace ilme;
using namespace ilme::sensors;

namespace {
constexpr double kPi = 3.14159265358979323846;

ImuRecording recordingOf(const synth::SensorLog& log) {
  ImuRecording r;
  r.samples = log.samples;
  r.format = r.source = "synthetic";
  return r;
}

HeadOptions headOptions(const synth::SensorLogOptions& o, HeadMode mode) {
  HeadOptions h;
  h.mode = mode;
  h.offset_ms = static_cast<double>(o.sensor_lead_ms);
  h.limits.enabled = false;
  return h;
}

// The largest angle between the estimate's and the truth's "up", deg, over the head frames.
double worstTiltDeg(const Clip& head, const Clip& truth) {
  double worst = 0;
  for (const Frame& f : head.frames()) {
    const auto t = truth.valueAt(f.time_ms);
    const glm::dquat q(f.values[3], f.values[4], f.values[5], f.values[6]);
    const glm::dquat q_true(t->values[3], t->values[4], t->values[5], t->values[6]);
    const glm::dvec3 up = glm::conjugate(q) * glm::dvec3(0, 1, 0);
    const glm::dvec3 up_true = glm::conjugate(q_true) * glm::dvec3(0, 1, 0);
    worst = std::max(worst, std::acos(std::clamp(glm::dot(up, up_true), -1.0, 1.0)) * 180 / kPi);
  }
  return worst;
}

// A BROAD excerpt's total RMSE, deg, as ../shared/data/imu/README.md scores it: the error angle
// of q_est * conj(q_ref) over the samples with movement == 1 and a reference.
double broadRmseDeg(const std::string& file) {
  const std::filesystem::path path = ilme::test::testData() / "imu" / file;
  const std::vector<ImuSample> samples = readSensors({path}).samples;
  const std::vector<glm::dquat> q = estimateOrientation(samples, HeadOptions().fusion);
  CsvReader csv(path);
  const std::size_t c[5] = {csv.requireColumn("ref_qw"), csv.requireColumn("ref_qx"),
                            csv.requireColumn("ref_qy"), csv.requireColumn("ref_qz"),
                            csv.requireColumn("movement")};
  double se = 0;
  long n = 0;
  for (std::size_t i = 0; csv.next() && i < q.size(); ++i) {
    double v[5];
    for (int k = 0; k < 5; ++k) v[k] = std::strtod(std::string(csv.field(c[k])).c_str(), nullptr);
    if (v[4] != 1.0 || std::isnan(v[0])) continue;
    const glm::dquat e = q[i] * glm::conjugate(glm::dquat(v[0], v[1], v[2], v[3]));
    const double a = 2.0 * std::acos(std::min(1.0, std::abs(e.w)));
    se += a * a, ++n;
  }
  REQUIRE(n > 1000);
  return std::sqrt(se / n) * 180 / kPi;
}
}  // namespace

TEST_CASE("the tilt stays within 2 deg while the head is carried back and forth at 2 g for 60 s") {
  synth::SensorLogOptions o;
  o.seed = 3;
  o.duration_s = 70;
  synth::SensorLog log = simulateSensorLog(o);
  // Up and sideways at once: the old magnitude test accepted exactly the samples deep in a
  // downward acceleration, whose direction is far from gravity's.
  head_disturbances::addBackAndForth(log, glm::dvec3(1.0, 0.3, 1.0), 2.0 * 9.80665, 1.0, 5.0, 60.0);
  for (HeadMode mode : {HeadMode::imu9, HeadMode::imu6}) {
    const HeadResult r = estimateHead(recordingOf(log), headOptions(o, mode));
    CAPTURE(toString(mode));
    CHECK(worstTiltDeg(r.head, log.head_truth) < 2.0);
    // ...and the animator is told the tilt followed the gyroscope alone there.
    REQUIRE_FALSE(r.summary.fusion.accel_ignored_spans.empty());
    CHECK(r.summary.fusion.accel_ignored_spans.front().length() > 50.0);
    REQUIRE_FALSE(r.summary.cautions().empty());
    CHECK(r.summary.cautions().front().find("accelerometer was ignored") != std::string::npos);
  }
}

TEST_CASE("a head carried without turning is not taken for a head at rest") {
  synth::SensorLogOptions o;
  o.seed = 4;
  o.duration_s = 40;
  o.motion = synth::HeadMotion::rest;
  synth::SensorLog log = simulateSensorLog(o);
  head_disturbances::addBackAndForth(log, glm::dvec3(0.0, 1.0, 1.0), 2.0 * 9.80665, 1.5, 5.0, 45.0);
  const HeadResult r = estimateHead(recordingOf(log), headOptions(o, HeadMode::imu6));
  CHECK(worstTiltDeg(r.head, log.head_truth) < 2.0);
  // At rest before (5 s) and after (5.5 s) the carrying, at 100 Hz: not during its 30 s.
  CHECK(r.summary.fusion.rest_samples < 1100);
}

TEST_CASE("a magnet passed at 10 cm for 5 s changes the heading by at most 2 deg") {
  synth::SensorLogOptions o;
  o.seed = 5;
  o.duration_s = 40;
  const synth::SensorLog clean = simulateSensorLog(o);
  synth::SensorLog passed = clean;
  // 0.5 A m^2 (a small neodymium magnet): 100 uT at 10 cm, 1 uT at 0.5 m; 0.2 m/s.
  head_disturbances::addMagnetPass(passed, 20.0, 0.10, 0.2, 0.5, glm::dvec3(0.3, -0.5, 0.8));
  const HeadResult a = estimateHead(recordingOf(clean), headOptions(o, HeadMode::imu9));
  const HeadResult b = estimateHead(recordingOf(passed), headOptions(o, HeadMode::imu9));
  REQUIRE(a.head.size() == b.head.size());
  double worst = 0;
  for (std::size_t i = 0; i < a.head.size(); ++i) {
    const double d = std::abs(a.head[i].values[0] - b.head[i].values[0]);
    worst = std::max(worst, std::min(d, 360.0 - d));
  }
  CHECK(worst <= 2.0);
  CHECK(b.summary.fusion.mag_rejected > 100);  // the strong part of the pass was seen
}

TEST_CASE("an attached phone's 3 uT magnetometer offset is found from the field's turning") {
  synth::SensorLogOptions o;
  o.seed = 9;
  o.duration_s = 40;  // slow looking around: too little of the sphere for a sphere fit
  o.mag_offset_ut = glm::dvec3(2.5, -1.5, 1.0);
  const synth::SensorLog log = simulateSensorLog(o);
  const std::optional<glm::dvec3> c = fitMagnetometerOffsetFromTurns(log.samples, 2.5);
  REQUIRE(c.has_value());
  CHECK(glm::length(*c - o.mag_offset_ut) < 0.5);

  o.mag_offset_ut = glm::dvec3(0.8, -0.5, 0.3);  // a calibration's residual: left alone
  CHECK_FALSE(fitMagnetometerOffsetFromTurns(simulateSensorLog(o).samples, 2.5).has_value());
}

TEST_CASE("a field that changes with the head's position is not taken for an offset") {
  synth::SensorLogOptions o;
  o.seed = 9;
  o.duration_s = 40;
  o.mag_offset_ut = glm::dvec3(2.5, -1.5, 1.0);
  synth::SensorLog log = simulateSensorLog(o);
  head_disturbances::addMagnetPass(log, 20.0, 0.05, 0.05, 0.5, glm::dvec3(0.0, 0.0, 1.0));
  CHECK_FALSE(fitMagnetometerOffsetFromTurns(log.samples, 2.5).has_value());
}

// Regression figures on real recordings (measured 1.19, 1.37 and 0.40 deg; before issue 12 the
// first two were 27.0 and 5.3).
TEST_CASE("BROAD fast translation: the tilt no longer walks off (excerpt within 2 deg)") {
  CHECK(broadRmseDeg("broad_16_fast_translation_30-50s.csv") < 2.0);
}

TEST_CASE("BROAD stationary magnet: motion past a magnet in the room stays within 2 deg") {
  CHECK(broadRmseDeg("broad_31_stationary_magnet_26-46s.csv") < 2.0);
}

TEST_CASE("BROAD slow rotation stays within 0.6 deg") {
  CHECK(broadRmseDeg("broad_02_slow_rotation_30-50s.csv") < 0.6);
}

TEST_CASE("ilme head says in plain words where it ignored the accelerometer, and only there") {
  ilme::test::TempDir dir;
  const std::string head = std::string(ILME_BINARY) + " head --frame world -o '" +
                           (dir / "head.csv").string() + "' '" +
                           (ilme::test::testData() / "imu").string() + "/";
  const ilme::test::CommandRun shaken =
      ilme::test::runCommand(head + "broad_16_fast_translation_30-50s.csv'");
  CHECK(shaken.exit_code == 0);
  CHECK_THAT(shaken.output, Catch::Contains("the accelerometer was ignored (strong linear "
                                            "acceleration)") &&
                                Catch::Contains("the tilt there follows the gyroscope alone"));
  const ilme::test::CommandRun gentle =
      ilme::test::runCommand(head + "broad_02_slow_rotation_30-50s.csv'");
  CHECK(gentle.exit_code == 0);
  CHECK_THAT(gentle.output, !Catch::Contains("was ignored"));
}
