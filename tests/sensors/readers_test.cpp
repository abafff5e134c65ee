// Readers on small files in their real layouts, on excerpts of real recordings in tests/data, and
// on bad input; the thesis tilt formulas on hand-computed values.
#include "ilme/sensors/readers.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <glm/geometric.hpp>
#include <string>

#include "ilme/model/status.hpp"
#include "ilme/sensors/head.hpp"
#include "test_support.hpp"
#include "zip_fixture.hpp"

using namespace ilme;
using namespace ilme::sensors;
using ilme::test::TempDir;
using ilme::test::writeText;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::string errorOf(const std::vector<std::filesystem::path>& paths, const ReadOptions& o = {}) {
  try {
    readSensors(paths, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Sensor Logger's layout: time (ns), seconds_elapsed, then z, y, x.
std::string loggerCsv(double x, double y, double z, int rows, double rate_hz) {
  std::string s = "time,seconds_elapsed,z,y,x\n";
  for (int i = 0; i < rows; ++i) {
    const double t = i / rate_hz;
    s += std::to_string(1700000000000000000LL + static_cast<long long>(t * 1e9)) + "," +
         std::to_string(t) + "," + std::to_string(z) + "," + std::to_string(y) + "," +
         std::to_string(x) + "\n";
  }
  return s;
}
}  // namespace

TEST_CASE("thesis tilt gives zero pitch and roll with gravity on +Z") {
  const TiltRad t = thesisTilt(glm::dvec3(0, 0, 9.81));
  CHECK(t.pitch_rad == Approx(0.0).margin(1e-12));
  CHECK(t.roll_rad == Approx(0.0).margin(1e-12));
}

TEST_CASE("thesis tilt matches hand-computed pitch (2.7) and roll (2.4)") {
  // Pitch 30 deg: G = g (0, sin 30, cos 30).
  CHECK(thesisTilt(glm::dvec3(0, 9.81 * 0.5, 9.81 * std::sqrt(3.0) / 2)).pitch_rad / kDeg ==
        Approx(30.0).margin(1e-9));
  // Roll: atan(-Gx / sqrt(Gy^2 + Gz^2)) with G = (-3, 4, 0) -> atan(3 / 4) = 36.8699 deg.
  CHECK(thesisTilt(glm::dvec3(-3, 4, 0)).roll_rad / kDeg == Approx(36.869897645844).margin(1e-9));
  // Near +90: G = (0.5, 9.8, 0): atan(9.8 / sqrt(0.001 * 0.25)) = 89.907577 deg, not a blow-up.
  CHECK(thesisTilt(glm::dvec3(0.5, 9.8, 0)).pitch_rad / kDeg == Approx(89.9075770).margin(1e-5));
  CHECK(thesisTilt(glm::dvec3(0.5, -9.8, 0)).pitch_rad / kDeg == Approx(-89.9075770).margin(1e-5));
}

TEST_CASE("thesis tilt carries pitch past 90 degrees up to 180 by the signs of Gy and Gz") {
  CHECK(thesisTilt(glm::dvec3(0, 1, -1)).pitch_rad / kDeg == Approx(135.0).margin(1e-9));
  CHECK(thesisTilt(glm::dvec3(0, -1, -1)).pitch_rad / kDeg == Approx(-135.0).margin(1e-9));
  CHECK(thesisTilt(glm::dvec3(0, 0, -9.81)).pitch_rad / kDeg == Approx(180.0).margin(1e-9));
  CHECK(thesisTilt(glm::dvec3(0, 1, 1)).pitch_rad / kDeg == Approx(45.0).margin(1e-9));
}

TEST_CASE("generic CSV reader maps header names and converts g and deg/s to SI") {
  TempDir dir;
  writeText(dir / "log.csv",
            "t_ms,ax,ay,az,gx,gy,gz\n0,0,1,0,90,0,0\n10,0,1,0,90,0,0\n20,0,1,0,,,\n");
  GenericCsvOptions o;
  o.applyMapping("time=t_ms");
  o.applyMapping("accel=ax,ay,az");
  o.applyMapping("gyro=gx,gy,gz");
  o.time_unit_s = 1e-3;
  o.accel_unit_m_per_s2 = kStandardGravity;
  o.gyro_unit_rad_per_s = kDeg;
  const ImuRecording r = readGenericCsv(dir / "log.csv", o);
  REQUIRE(r.samples.size() == 2);  // the gyroscope's times are the time base
  CHECK(r.samples[1].time_us == 10000);
  CHECK(r.samples[0].accel_m_per_s2.y == Approx(kStandardGravity));
  CHECK(r.samples[0].gyro_rad_per_s.x == Approx(kDeg * 90));
  CHECK_FALSE(r.samples[0].has_mag);
}

TEST_CASE("generic CSV written by Ilme reads back with the same samples") {
  TempDir dir;
  ImuRecording rec;
  rec.format = "generic-csv";
  for (int i = 0; i < 5; ++i) {
    ImuSample s;
    s.time_us = i * 10000;
    s.accel_m_per_s2 = glm::dvec3(0.1 * i, 9.8, 0.3);
    s.gyro_rad_per_s = glm::dvec3(0.01, -0.02 * i, 0.03);
    s.mag_ut = glm::dvec3(20, -30, 5);
    s.has_accel = s.has_gyro = s.has_mag = true;
    rec.samples.push_back(s);
  }
  writeGenericCsv(rec, dir / "s.csv");
  const ImuRecording back = readSensors({dir / "s.csv"});
  CHECK(back.format == "generic-csv");
  REQUIRE(back.samples.size() == 5);
  CHECK(back.samples[3].gyro_rad_per_s.y == rec.samples[3].gyro_rad_per_s.y);
  CHECK(back.samples[4].accel_m_per_s2.x == rec.samples[4].accel_m_per_s2.x);
  CHECK(back.samples[2].mag_ut.y == -30.0);
}

TEST_CASE("Sensor Logger folder adds gravity back and merges sensors of different rates") {
  TempDir dir;
  writeText(dir / "Accelerometer.csv", loggerCsv(0.5, 0, 0, 100, 100));
  writeText(dir / "Gravity.csv", loggerCsv(0, 9.81, 0, 100, 100));
  writeText(dir / "Gyroscope.csv", loggerCsv(0.1, 0.2, 0.3, 200, 200));
  writeText(dir / "Magnetometer.csv", loggerCsv(20, -40, 5, 50, 50));
  writeText(dir / "Metadata.csv", "version,device\n1,test\n");
  const ImuRecording r = readSensors({dir.path()});
  CHECK(r.format == "sensor-logger");
  CHECK(r.gyro_rate_hz == Approx(200).epsilon(0.01));
  CHECK(r.mag_rate_hz == Approx(50).epsilon(0.01));
  REQUIRE(r.samples.size() > 150);
  const ImuSample& s = r.samples[50];
  REQUIRE(s.has_accel);
  CHECK(s.accel_m_per_s2.x == Approx(0.5));  // the axes come from the header, not the order
  CHECK(s.accel_m_per_s2.y == Approx(9.81));
  CHECK(s.gyro_rad_per_s.z == Approx(0.3));
  CHECK(s.mag_ut.y == Approx(-40));
}

TEST_CASE("Sensor Logger zip reads the same as its folder") {
  TempDir dir;
  test::writeZip(dir / "export.zip", {{"rec/Accelerometer.csv", loggerCsv(0, 0, 0.2, 60, 100)},
                                      {"rec/Gravity.csv", loggerCsv(0, 0, 9.8, 60, 100)},
                                      {"rec/Gyroscope.csv", loggerCsv(0, 0.1, 0, 60, 100)}});
  const ImuRecording r = readSensors({dir / "export.zip"});
  CHECK(r.format == "sensor-logger");
  REQUIRE(r.samples.size() == 60);
  CHECK(r.samples[10].accel_m_per_s2.z == Approx(10.0));
  CHECK(r.samples[10].gyro_rad_per_s.y == Approx(0.1));
}

TEST_CASE("phyphox files are told apart by the units in their headers") {
  TempDir dir;
  writeText(dir / "a.csv",
            "\"Time (s)\",\"X (m/s^2)\",\"Y (m/s^2)\",\"Z (m/s^2)\"\n"
            "1.0E-2,0,0,9.8\n2.0E-2,0,0,9.8\n3.0E-2,0,0,9.8\n");
  writeText(dir / "g.csv",
            "\"Time (s)\",\"X (rad/s)\",\"Y (rad/s)\",\"Z (rad/s)\"\n"
            "1.0E-2,0.5,0,0\n2.0E-2,0.5,0,0\n3.0E-2,0.5,0,0\n");
  const ImuRecording r = readSensors({dir / "a.csv", dir / "g.csv"});
  CHECK(r.format == "phyphox");
  REQUIRE(r.samples.size() == 3);
  CHECK(r.samples[1].accel_m_per_s2.z == Approx(9.8));
  CHECK(r.samples[1].gyro_rad_per_s.x == Approx(0.5));
}

TEST_CASE("the real phyphox export reads as a 20 s walk with all three sensors") {
  const ImuRecording r = readSensors({ilme::test::testData() / "phyphox"});
  CHECK(r.format == "phyphox");
  CHECK(r.samples.size() > 1900);
  CHECK(r.accel_rate_hz == Approx(100).epsilon(0.05));
  CHECK(r.hasMag());
  const double t = (r.samples.back().time_us - r.samples.front().time_us) * 1e-6;
  CHECK(t == Approx(20).margin(0.1));
}

TEST_CASE("the real GoPro HERO7 clip yields accelerometer and gyroscope on the video clock") {
  const ImuRecording r = readSensors({ilme::test::testData() / "gpmf" / "hero7-gpmf-small.mp4"});
  CHECK(r.format == "gpmf");
  CHECK(r.clock_is_video);
  // One steady rate for the whole take (its payloads hold 171, 216, then about 198 samples, the
  // last 201 in a payload that lasts 1.735 s): 2175 samples at 198.3 Hz cover 10.96 s.
  CHECK(r.gyro_rate_hz == Approx(198.3).margin(0.3));
  const double t = (r.samples.back().time_us - r.samples.front().time_us) * 1e-6;
  CHECK(t == Approx(10.96).margin(0.05));
  CHECK(r.samples.front().time_us == Approx(52000).margin(5000));
  std::vector<double> norms;
  for (const auto& s : r.samples) norms.push_back(glm::length(s.accel_m_per_s2));
  std::sort(norms.begin(), norms.end());
  CHECK(norms[norms.size() / 2] == Approx(9.81).margin(1.0));  // SCAL applied: m/s^2
}

TEST_CASE("the real BROAD recording reads through the generic CSV reader") {
  const ImuRecording r =
      readSensors({ilme::test::testData() / "imu" / "broad_02_slow_rotation_30-50s.csv"});
  CHECK(r.format == "generic-csv");
  CHECK(r.samples.size() == 5714);
  CHECK(r.accel_rate_hz == Approx(285.714).epsilon(0.001));
  CHECK(r.samples[0].mag_ut.z == Approx(-41.20704));  // the excerpt's first row, 30.002 s
}

TEST_CASE("a generic CSV without accelerometer columns names the file, line 1 and the columns") {
  TempDir dir;
  writeText(dir / "bad.csv", "time_s,foo,bar\n0,1,2\n");
  const std::string m = errorOf({dir / "bad.csv"});
  CHECK_THAT(m, Catch::Contains("bad.csv:1:") && Catch::Contains("accel_x_m_s2") &&
                    Catch::Contains("--map"));
}

TEST_CASE("a NaN row is refused with its file and line") {
  TempDir dir;
  writeText(dir / "nan.csv",
            "time_s,accel_x_m_s2,accel_y_m_s2,accel_z_m_s2\n0,0,0,9.8\n"
            "0.01,nan,0,9.8\n");
  CHECK_THAT(errorOf({dir / "nan.csv"}),
             Catch::Contains("nan.csv:3:") && Catch::Contains("not a finite number"));
}

TEST_CASE("time going backwards is refused with its file and line") {
  TempDir dir;
  writeText(dir / "back.csv",
            "time_s,accel_x_m_s2,accel_y_m_s2,accel_z_m_s2\n0,0,0,9.8\n"
            "0.02,0,0,9.8\n0.01,0,0,9.8\n");
  CHECK_THAT(errorOf({dir / "back.csv"}),
             Catch::Contains("back.csv:4:") && Catch::Contains("time goes backwards"));
}

TEST_CASE("an empty file and a header-only file are refused by name") {
  TempDir dir;
  writeText(dir / "empty.csv", "");
  CHECK_THAT(errorOf({dir / "empty.csv"}), Catch::Contains("empty.csv"));
  writeText(dir / "header.csv", "time_s,accel_x_m_s2,accel_y_m_s2,accel_z_m_s2\n");
  CHECK_THAT(errorOf({dir / "header.csv"}),
             Catch::Contains("header.csv") && Catch::Contains("no sensor samples"));
}

TEST_CASE("a gyroscope file given where the accelerometer was expected is refused") {
  TempDir dir;
  // phyphox: named Accelerometer but the header holds rad/s.
  writeText(dir / "Accelerometer.csv",
            "\"Time (s)\",\"X (rad/s)\",\"Y (rad/s)\",\"Z (rad/s)\"\n"
            "1.0E-2,0.5,0,0\n");
  CHECK_THAT(errorOf({dir / "Accelerometer.csv"}),
             Catch::Contains("Accelerometer.csv:1:") && Catch::Contains("gyroscope"));
  // generic: gyroscope values mapped as the accelerometer.
  writeText(dir / "g.csv", "time_s,accel_x,accel_y,accel_z\n0,0.01,0.02,0\n0.01,0.01,0.03,0\n");
  CHECK_THAT(errorOf({dir / "g.csv"}),
             Catch::Contains("g.csv: lines 2-3") && Catch::Contains("looks like a gyroscope"));
}
