// Phones as they really record and the devices' own orientation as a reference: Sensor Logger
// exports written here in each platform's real layout (iOS: gravity toward the Earth in m/s^2,
// the raw accelerometer in g; Android: +9.81 up) lying screen-up, screen-down and on each edge;
// the phone's attitude (Orientation.csv, both column orders) and its cross-check; GPMF payloads
// made from a known motion (CORI, GRAV, MAGN, STMP timing, the IMU's lag); the real GoPro MAX
// excerpt against its own CORI and GRAV; bad input.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <functional>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <map>
#include <string>
#include <vector>

#include "ilme/model/status.hpp"
#include "ilme/sensors/head.hpp"
#include "ilme/sensors/readers.hpp"
#include "ilme/sensors/reference.hpp"
#include "test_support.hpp"

using namespace ilme;
using namespace ilme::sensors;
using ilme::test::TempDir;
using ilme::test::writeText;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kG = 9.80665;

// world_from_sensor turning `up` (sensor axes) onto the world's +z.
glm::dquat attitudeWithUp(const glm::dvec3& up) {
  const glm::dvec3 z(0, 0, 1);
  const double c = glm::dot(up, z);
  if (c < -0.999999) return glm::dquat(0, 1, 0, 0);  // 180 deg about x
  const glm::dvec3 axis = glm::cross(up, z);
  const double s = std::sqrt((1 + c) * 2);
  return glm::normalize(glm::dquat(s * 0.5, axis.x / s, axis.y / s, axis.z / s));
}

// A Sensor Logger CSV: time (ns since the epoch), seconds_elapsed, then `columns` filled by
// `row(i)` (a value per column name), `rows` rows at `rate_hz`.
void writeLogger(const std::filesystem::path& path, const std::vector<std::string>& columns,
                 int rows, double rate_hz,
                 const std::function<std::map<std::string, double>(int)>& row) {
  std::string s = "time,seconds_elapsed";
  for (const auto& c : columns) s += "," + c;
  s += "\n";
  char buf[64];
  for (int i = 0; i < rows; ++i) {
    const double t = i / rate_hz;
    s += std::to_string(1663326946000000000LL + static_cast<long long>(t * 1e9));
    std::snprintf(buf, sizeof buf, ",%.6f", t);
    s += buf;
    const auto values = row(i);
    for (const auto& c : columns) {
      std::snprintf(buf, sizeof buf, ",%.9g", values.at(c));
      s += buf;
    }
    s += "\n";
  }
  writeText(path, s);
}

std::map<std::string, double> xyz(const glm::dvec3& v) {
  return {{"x", v.x}, {"y", v.y}, {"z", v.z}};
}

std::map<std::string, double> quatRow(const glm::dquat& q) {
  return {{"qw", q.w},   {"qx", q.x},    {"qy", q.y}, {"qz", q.z},
          {"roll", 0.1}, {"pitch", 0.2}, {"yaw", 0.3}};
}

// Both platforms' column orders for Orientation.csv, as the apps write them.
const std::vector<std::string> kIosOrientation = {"yaw", "qx", "qz", "roll", "qw", "qy", "pitch"};
const std::vector<std::string> kAndroidOrientation = {"qz",   "qy",    "qx", "qw",
                                                      "roll", "pitch", "yaw"};
const std::vector<std::string> kZyx = {"z", "y", "x"};

enum class Phone { ios, android };

struct ExportOptions {
  bool metadata = true;
  bool orientation = true;
  bool uncalibrated = true;   // iOS: AccelerometerUncalibrated.csv, GyroscopeUncalibrated.csv
  std::string platform_text;  // Metadata.csv's platform; "" = the phone's own
  double rate_hz = 50.0;
  double seconds = 3.0;
  bool orientation_inverted = false;  // write conj(q): a sensor_from_world quaternion
};

// A Sensor Logger export of a phone whose true orientation is `world_from_phone(t)` turning at
// `gyro_rad_s(t)` (phone axes), in the platform's real layout and units.
void writeExport(const std::filesystem::path& dir, Phone phone,
                 const std::function<glm::dquat(double)>& world_from_phone,
                 const std::function<glm::dvec3(double)>& gyro_rad_s, const ExportOptions& o) {
  const int rows = static_cast<int>(o.seconds * o.rate_hz);
  const bool ios = phone == Phone::ios;
  auto up = [&](int i) {
    return glm::conjugate(world_from_phone(i / o.rate_hz)) * glm::dvec3(0, 0, 1);
  };
  auto wobble = [](int i) { return 0.01 * glm::dvec3(std::sin(i * 1.3), std::cos(i * 0.7), 0); };
  if (o.metadata) {
    const std::string platform =
        o.platform_text.empty() ? (ios ? "ios" : "android") : o.platform_text;
    writeText(dir / "Metadata.csv",
              "version,device name,recording time,platform,appVersion,device id,sensors,"
              "sampleRateMs\n3," +
                  std::string(ios ? "iPhone 12 mini" : "Pixel 6") + ",2022-09-16_11-15-46," +
                  platform +
                  ",1.10.4,7F3A,Accelerometer|Gravity|Gyroscope|Orientation,10|10|10|10\n");
  }
  // Gravity: iOS toward the Earth, Android up; m/s^2 on both.
  writeLogger(dir / "Gravity.csv", kZyx, rows, o.rate_hz,
              [&](int i) { return xyz(up(i) * (ios ? -kG : kG)); });
  // User acceleration (gravity removed): a small wobble, in the platform's own sign.
  writeLogger(dir / "Accelerometer.csv", kZyx, rows, o.rate_hz,
              [&](int i) { return xyz(wobble(i) * (ios ? -1.0 : 1.0)); });
  writeLogger(dir / "Gyroscope.csv", kZyx, rows, o.rate_hz,
              [&](int i) { return xyz(gyro_rad_s(i / o.rate_hz)); });
  if (ios && o.uncalibrated) {
    // The raw accelerometer: g, gravity included, toward the Earth (z = -1.02 lying screen-up).
    writeLogger(dir / "AccelerometerUncalibrated.csv", kZyx, rows, o.rate_hz,
                [&](int i) { return xyz(-(up(i) * kG + wobble(i)) / kG); });
    writeLogger(dir / "GyroscopeUncalibrated.csv", kZyx, rows, o.rate_hz, [&](int i) {
      return xyz(gyro_rad_s(i / o.rate_hz) + glm::dvec3(0.002, -0.001, 0.003));
    });
  }
  if (o.orientation) {
    writeLogger(dir / "Orientation.csv", ios ? kIosOrientation : kAndroidOrientation, rows,
                o.rate_hz, [&](int i) {
                  const glm::dquat q = world_from_phone(i / o.rate_hz);
                  return quatRow(o.orientation_inverted ? glm::conjugate(q) : q);
                });
  }
}

void writeStillExport(const std::filesystem::path& dir, Phone phone, const glm::dvec3& up,
                      const ExportOptions& o = {}) {
  const glm::dquat q = attitudeWithUp(up);
  writeExport(
      dir, phone, [q](double) { return q; }, [](double) { return glm::dvec3(0.0); }, o);
}

// The accelerometer's mean over the recording, m/s^2 (Android convention: +9.81 up).
glm::dvec3 meanAccel(const ImuRecording& r) {
  glm::dvec3 sum(0.0);
  int n = 0;
  for (const auto& s : r.samples) {
    if (s.has_accel) sum += s.accel_m_per_s2, ++n;
  }
  return n ? sum / double(n) : sum;
}

HeadResult estimateWorld(const ImuRecording& r, std::optional<HeadMode> mode = std::nullopt) {
  HeadOptions o;
  o.frame = HeadFrame::world;
  o.output_rate_hz = 0;
  o.mode = mode;
  return estimateHead(r, o);
}

bool anyNote(const ImuRecording& r, const std::string& a, const std::string& b = "") {
  for (const auto& n : r.notes) {
    if (n.find(a) != std::string::npos && n.find(b) != std::string::npos) return true;
  }
  return false;
}

struct Pose {
  const char* name;
  glm::dvec3 up;  // the phone's axis pointing up
};
const Pose kPoses[] = {{"screen up", {0, 0, 1}},     {"screen down", {0, 0, -1}},
                       {"top edge up", {0, 1, 0}},   {"bottom edge up", {0, -1, 0}},
                       {"right edge up", {1, 0, 0}}, {"left edge up", {-1, 0, 0}}};

}  // namespace

TEST_CASE(
    "iOS and Android exports lying screen-up, screen-down and on each edge give gravity's "
    "true direction") {
  for (Phone phone : {Phone::ios, Phone::android}) {
    for (bool uncalibrated : {true, false}) {
      if (phone == Phone::android && !uncalibrated) continue;
      for (const Pose& pose : kPoses) {
        INFO((phone == Phone::ios ? "iOS, " : "Android, ")
             << pose.name << (uncalibrated ? "" : ", no uncalibrated files"));
        TempDir dir;
        ExportOptions o;
        o.uncalibrated = uncalibrated;
        writeStillExport(dir.path(), phone, pose.up, o);
        const ImuRecording r = readSensors({dir.path()});
        const glm::dvec3 a = meanAccel(r);
        CHECK(glm::length(a - pose.up * kG) < 0.05);
        CHECK(anyNote(r, phone == Phone::ios ? "iOS sign convention" : "Android sign convention",
                      "Metadata.csv"));
        REQUIRE(r.references.size() == 1);
        CHECK(r.references[0].kind == DeviceReference::Kind::attitude);
        const HeadResult h = estimateWorld(r);
        REQUIRE(h.summary.references.size() == 1);
        CHECK(*h.summary.references[0].inclination_rms_deg < 0.5);
        CHECK_FALSE(h.summary.references[0].disagrees());
      }
    }
  }
}

TEST_CASE("the iOS export prefers the raw accelerometer and reads its g toward the Earth") {
  TempDir dir;
  writeStillExport(dir.path(), Phone::ios, {0, 0, 1});
  // Make the user acceleration + gravity disagree with the raw file: only the raw one is read.
  writeLogger(dir / "Accelerometer.csv", kZyx, 150, 50,
              [](int) { return xyz(glm::dvec3(3.0, 0, 0)); });
  const ImuRecording r = readSensors({dir.path()});
  const glm::dvec3 a = meanAccel(r);
  CHECK(a.z == Approx(kG).margin(0.05));
  CHECK(std::abs(a.x) < 0.05);
  CHECK(anyNote(r, "AccelerometerUncalibrated.csv"));
}

TEST_CASE("without Metadata.csv the platform is told by the units, then by the phone's attitude") {
  SECTION("the raw accelerometer in g is iOS") {
    TempDir dir;
    ExportOptions o;
    o.metadata = false, o.orientation = false;
    writeStillExport(dir.path(), Phone::ios, {0, 0, 1}, o);
    const ImuRecording r = readSensors({dir.path()});
    CHECK(meanAccel(r).z == Approx(kG).margin(0.05));
    CHECK(anyNote(r, "iOS sign convention", "units of g"));
  }
  SECTION("gravity in m/s^2 toward the Earth with the attitude is iOS (the issue's export)") {
    for (const Pose& pose : kPoses) {
      INFO(pose.name);
      TempDir dir;
      ExportOptions o;
      o.metadata = false, o.uncalibrated = false;
      writeStillExport(dir.path(), Phone::ios, pose.up, o);
      const ImuRecording r = readSensors({dir.path()});
      CHECK(glm::length(meanAccel(r) - pose.up * kG) < 0.05);
      CHECK(anyNote(r, "iOS sign convention", "points toward the Earth"));
    }
  }
  SECTION("the same for Android") {
    TempDir dir;
    ExportOptions o;
    o.metadata = false;
    writeStillExport(dir.path(), Phone::android, {0, -1, 0}, o);
    const ImuRecording r = readSensors({dir.path()});
    CHECK(meanAccel(r).y == Approx(-kG).margin(0.05));
    CHECK(anyNote(r, "Android sign convention", "points up"));
  }
  SECTION("nothing to tell it: Android is assumed and the note says what to pass") {
    TempDir dir;
    ExportOptions o;
    o.metadata = false, o.uncalibrated = false, o.orientation = false;
    writeStillExport(dir.path(), Phone::android, {0, 0, 1}, o);
    const ImuRecording r = readSensors({dir.path()});
    CHECK(meanAccel(r).z == Approx(kG).margin(0.05));
    CHECK(anyNote(r, "assumed", "--platform ios"));
  }
}

TEST_CASE("a recording read with the wrong platform is reported as disagreeing with the phone") {
  TempDir dir;
  writeStillExport(dir.path(), Phone::ios, {0, 0, 1});
  ReadOptions read;
  read.platform = PhonePlatform::android;  // the user says so, against Metadata.csv
  const ImuRecording r = readSensors({dir.path()}, read);
  CHECK(anyNote(r, "Android sign convention", "Metadata.csv says ios"));
  CHECK(meanAccel(r).z == Approx(-kG).margin(0.05));  // upside down, as told
  const HeadResult h = estimateWorld(r);
  REQUIRE(h.summary.references.size() == 1);
  CHECK(*h.summary.references[0].inclination_rms_deg > 170.0);
  CHECK(h.summary.references[0].disagrees());
  CHECK_THAT(h.summary.brief(), Catch::Contains("read wrongly"));
}

TEST_CASE(
    "the phone's attitude agrees with the estimate of a turning phone, whichever way its "
    "quaternion is written") {
  // Turning at 40 deg/s about a tilted axis from a tilted start, 4 s.
  const glm::dvec3 axis = glm::normalize(glm::dvec3(0.3, 0.4, 0.866));
  const double rate = 40 * kDeg;
  const glm::dquat q0 = glm::angleAxis(20 * kDeg, glm::dvec3(1, 0, 0));
  auto truth = [&](double t) { return q0 * glm::angleAxis(rate * t, axis); };
  for (Phone phone : {Phone::ios, Phone::android}) {
    for (bool inverted : {false, true}) {
      INFO((phone == Phone::ios ? "iOS" : "Android") << (inverted ? ", conj(q) written" : ""));
      TempDir dir;
      ExportOptions o;
      o.seconds = 4, o.rate_hz = 100, o.orientation_inverted = inverted;
      writeExport(
          dir.path(), phone, truth, [&](double) { return axis * rate; }, o);
      const ImuRecording r = readSensors({dir.path()});
      CHECK(anyNote(r, "Orientation.csv", "read inverted") == inverted);
      REQUIRE(r.references.size() == 1);
      for (std::size_t k = 0; k < r.references[0].time_us.size(); k += 50) {
        const glm::dquat e = glm::conjugate(truth(r.references[0].time_us[k] * 1e-6)) *
                             r.references[0].world_from_sensor[k];
        CHECK(std::abs(e.w) > std::cos(0.5 * kDeg / 2));
      }
      const HeadResult h = estimateWorld(r);
      CHECK(*h.summary.references[0].inclination_rms_deg < 1.0);
    }
  }
}

TEST_CASE("the phone's attitude makes the head (--mode phone) when the raw sensors are missing") {
  TempDir dir;
  const glm::dquat q = glm::angleAxis(30 * kDeg, glm::dvec3(1, 0, 0));
  writeText(dir / "Metadata.csv", "version,platform\n3,android\n");
  writeLogger(dir / "Orientation.csv", kAndroidOrientation, 100, 50,
              [&](int) { return quatRow(q); });
  const ImuRecording r = readSensors({dir.path()});
  CHECK(r.samples.empty());
  const HeadResult h = estimateWorld(r);  // auto: phone, the only source
  CHECK(h.summary.mode == HeadMode::phone);
  REQUIRE(h.head.size() > 90);
  const Frame& f = h.head[50];
  const glm::dquat out(f.values[3], f.values[4], f.values[5], f.values[6]);
  CHECK(std::abs(glm::dot(out, q)) == Approx(1.0).margin(1e-9));
  // Asked for imu6 without a gyroscope, the message points at --mode phone.
  try {
    estimateWorld(r, HeadMode::imu6);
    FAIL("expected an InputError");
  } catch (const InputError& e) {
    CHECK_THAT(std::string(e.what()), Catch::Contains("--mode phone"));
  }
}

TEST_CASE(
    "a Metadata.csv with an unknown platform is noted by file and line, and the export "
    "still reads") {
  TempDir dir;
  ExportOptions o;
  o.platform_text = "windows";
  writeStillExport(dir.path(), Phone::ios, {0, 0, 1}, o);
  const ImuRecording r = readSensors({dir.path()});
  CHECK(anyNote(r, "Metadata.csv:2:", "'windows' is neither ios nor android"));
  CHECK(meanAccel(r).z == Approx(kG).margin(0.05));  // told by the raw accelerometer's g
}

TEST_CASE(
    "an Orientation.csv with missing columns or NaN is noted by file and line, and the "
    "estimate is still made") {
  SECTION("missing qw") {
    TempDir dir;
    writeStillExport(dir.path(), Phone::android, {0, 0, 1});
    writeLogger(dir / "Orientation.csv", {"qx", "qy", "qz"}, 150, 50, [](int) {
      return std::map<std::string, double>{{"qx", 0}, {"qy", 0}, {"qz", 0}};
    });
    const ImuRecording r = readSensors({dir.path()});
    CHECK(anyNote(r, "Orientation.csv:1:", "missing qw"));
    CHECK(r.references.empty());
    CHECK(estimateWorld(r).head.size() > 100);
  }
  SECTION("NaN rows") {
    TempDir dir;
    writeStillExport(dir.path(), Phone::android, {0, 0, 1});
    std::string text = ilme::test::readText(dir / "Orientation.csv");
    // Line 4 (the third row) and line 6 get NaN quaternions.
    std::vector<std::string> lines;
    std::size_t at = 0;
    while (at < text.size()) {
      const std::size_t end = text.find('\n', at);
      lines.push_back(text.substr(at, end - at));
      at = end + 1;
    }
    for (int line : {4, 6}) {
      std::string& l = lines[line - 1];
      l = l.substr(0, l.find(',', l.find(',') + 1)) + ",nan,nan,nan,nan,0,0,0";
    }
    text.clear();
    for (const auto& l : lines) text += l + "\n";
    writeText(dir / "Orientation.csv", text);
    const ImuRecording r = readSensors({dir.path()});
    CHECK(anyNote(r, "Orientation.csv:4:", "2 rows are not a unit quaternion"));
    REQUIRE(r.references.size() == 1);
    CHECK(r.references[0].time_us.size() == 148);
    CHECK(*estimateWorld(r).summary.references[0].inclination_rms_deg < 0.5);
  }
  SECTION("a broken row") {
    TempDir dir;
    writeStillExport(dir.path(), Phone::android, {0, 0, 1});
    writeText(dir / "Orientation.csv",
              "time,seconds_elapsed,qz,qy,qx,qw\n1,0.0,0,0,0,1\n2,0.1,0\n");
    const ImuRecording r = readSensors({dir.path()});
    CHECK(anyNote(r, "Orientation.csv:3:", "the phone's attitude is left out"));
    CHECK(r.references.empty());
    CHECK(r.hasAccel());
  }
}

// ---------------------------------------------------------------------------------------------
// GPMF

namespace {

std::string be16(int v) {
  return {static_cast<char>((v >> 8) & 0xff), static_cast<char>(v & 0xff)};
}
std::string be32(std::uint32_t v) { return be16(int(v >> 16)) + be16(int(v & 0xffff)); }
std::string be64(std::uint64_t v) {
  return be32(std::uint32_t(v >> 32)) + be32(std::uint32_t(v & 0xffffffffu));
}

std::string klv(const std::string& key, char type, int struct_size, int repeat,
                const std::string& data) {
  std::string out =
      key + std::string(1, type) + std::string(1, char(struct_size)) + be16(repeat) + data;
  while (out.size() % 4) out += '\0';
  return out;
}
std::string nest(const std::string& key, const std::string& inner) {
  return klv(key, '\0', 4, int(inner.size() / 4), inner);
}

// int16 samples, `fields` per sample.
std::string shorts(const std::vector<std::vector<double>>& rows) {
  std::string out;
  for (const auto& r : rows) {
    for (double v : r) out += be16(static_cast<int>(std::lround(v)) & 0xffff);
  }
  return out;
}
std::string stream(const std::string& key, int fields, double scal,
                   const std::vector<std::vector<double>>& rows, std::optional<std::int64_t> stmp,
                   const std::string& orin = "") {
  std::string inner;
  if (stmp) inner += klv("STMP", 'J', 8, 1, be64(static_cast<std::uint64_t>(*stmp)));
  if (!orin.empty()) inner += klv("ORIN", 'c', 3, 1, orin);
  inner += klv("SCAL", 's', 2, 1, be16(static_cast<int>(scal)));
  std::vector<std::vector<double>> scaled;
  for (const auto& r : rows) {
    std::vector<double> s;
    for (double v : r) s.push_back(v * scal);
    scaled.push_back(s);
  }
  inner += klv(key, 's', 2 * fields, int(rows.size()), shorts(scaled));
  return nest("STRM", inner);
}

struct CameraTake {
  std::vector<GpmfPayload> payloads;
  std::function<glm::dquat(double)> truth;  // world_from_camera at video time t
};

struct TakeOptions {
  double imu_lag_s = 0.013;  // the IMU's timestamps run this late
  bool stmp = true;
  bool cori_three_fields = false;
  bool magn = false;
  bool magn_turning = true;
};

// A 4 s take: the camera turns about all three axes (rates up to about 60 deg/s); ACCL and GYRO
// at 200 Hz (ORIN "XzY": stored X, -Z, Y), CORI and GRAV per frame (30 fps), MAGN at 25 Hz (4
// values, no ORIN, stored y, -x, z of the field plus a constant offset).
CameraTake makeTake(const TakeOptions& o) {
  CameraTake take;
  auto rate = [](double t) {
    return glm::dvec3(0.6 * std::sin(2.1 * t), 0.5 * std::sin(1.3 * t + 1),
                      1.0 * std::sin(0.9 * t));
  };
  // Integrate the truth finely once.
  const double dt = 0.0005;
  std::vector<glm::dquat> q{glm::dquat(1, 0, 0, 0)};
  for (double t = -0.2; t < 4.3; t += dt) {
    const glm::dvec3 w = rate(t + dt / 2) * dt;
    q.push_back(glm::normalize(q.back() * glm::angleAxis(glm::length(w), glm::normalize(w))));
  }
  take.truth = [q, dt](double t) {
    const double k = (t + 0.2) / dt;
    const std::size_t i = std::min(q.size() - 1, static_cast<std::size_t>(std::max(0.0, k)));
    return q[i];
  };
  const glm::dvec3 field_world(0, 20, -40);  // uT: north and down
  const std::int64_t origin = 250000;
  for (int p = 0; p < 4; ++p) {
    std::vector<std::vector<double>> accl, gyro, cori, grav, magn;
    for (int j = 0; j < 200; ++j) {
      const double t = p + j / 200.0;
      const glm::dquat r = take.truth(t - o.imu_lag_s);
      const glm::dvec3 a = glm::conjugate(r) * glm::dvec3(0, 0, kG);
      const glm::dvec3 w = rate(t - o.imu_lag_s);
      accl.push_back({a.x, -a.z, a.y});
      gyro.push_back({w.x, -w.z, w.y});
    }
    for (int j = 0; j < 30; ++j) {
      const double t = p + j / 30.0;
      const glm::dquat r = take.truth(t);
      cori.push_back(o.cori_three_fields ? std::vector<double>{r.w, r.x, r.z}
                                         : std::vector<double>{r.w, r.x, r.z, r.y});
      const glm::dvec3 up = glm::conjugate(r) * glm::dvec3(0, 0, 1);
      grav.push_back({up.x, up.z, up.y});
    }
    for (int j = 0; j < 25; ++j) {
      const double t = p - 0.007 + j / 25.0;  // its STMP is 7 ms before the IMU's
      const glm::dquat r = o.magn_turning ? take.truth(t) : glm::dquat(1, 0, 0, 0);
      const glm::dvec3 m = glm::conjugate(r) * field_world + glm::dvec3(120, -80, 40);
      magn.push_back({m.y, -m.x, m.z, 684.1});
    }
    const std::int64_t base = origin + p * 1000000;
    auto at = [&](std::int64_t us) {
      return o.stmp ? std::optional<std::int64_t>(us) : std::nullopt;
    };
    std::string devc = klv("DVNM", 'c', 9, 1, "GoPro Max");
    devc += stream("ACCL", 3, 400, accl, at(base), "XzY");
    devc += stream("GYRO", 3, 900, gyro, at(base), "XzY");
    if (o.magn) devc += stream("MAGN", 4, 10, magn, at(base - 7000));
    devc += stream("CORI", o.cori_three_fields ? 3 : 4, 32767, cori, at(base));
    devc += stream("GRAV", 3, 32767, grav, at(base));
    take.payloads.push_back({double(p), 1.0, nest("DEVC", devc)});
  }
  return take;
}

const ReferenceAgreement* agreementWith(const HeadSummary& s, const std::string& name) {
  for (const auto& r : s.references) {
    if (r.name.find(name) != std::string::npos) return &r;
  }
  return nullptr;
}

}  // namespace

TEST_CASE(
    "GPMF CORI and GRAV made from a known motion agree with the estimate, and the IMU's "
    "13 ms lag behind the frames is measured and cancelled") {
  for (bool stmp : {true, false}) {
    INFO((stmp ? "STMP timing" : "payload timing"));
    TakeOptions o;
    o.stmp = stmp;
    const CameraTake take = makeTake(o);
    const ImuRecording r = readGpmfPayloads(take.payloads, "take.mp4");
    CHECK(r.clock_is_video);
    CHECK(r.gyro_rate_hz == Approx(200).epsilon(0.01));
    REQUIRE(r.references.size() == 2);
    CHECK(anyNote(r, "take.mp4", "ms behind the frames (measured against CORI)"));
    // The gyroscope, moved onto the frames, reads the truth's rate at its own time.
    const ImuSample& s = r.samples[300];
    const double t = s.time_us * 1e-6;
    const glm::dquat d = glm::conjugate(take.truth(t - 0.001)) * take.truth(t + 0.001);
    const glm::dvec3 w_true = glm::dvec3(d.x, d.y, d.z) * (2.0 / 0.002);
    CHECK(glm::length(s.gyro_rad_per_s - w_true) < 0.003);  // within about 2 ms
    const HeadResult h = estimateWorld(r);
    const ReferenceAgreement* cori = agreementWith(h.summary, "CORI");
    const ReferenceAgreement* grav = agreementWith(h.summary, "GRAV");
    REQUIRE(cori);
    REQUIRE(grav);
    CHECK(*cori->rotation_rms_deg < 0.5);
    CHECK(*grav->inclination_rms_deg < 0.5);
    CHECK(grav->compared > 100);
  }
}

TEST_CASE("a GPMF magnetometer without ORIN is used only when the gyroscope tells its axes") {
  SECTION("turning: its axes are found and the field reads in the camera's axes") {
    TakeOptions o;
    o.magn = true;
    const CameraTake take = makeTake(o);
    const ImuRecording r = readGpmfPayloads(take.payloads, "take.mp4");
    CHECK(anyNote(r, "MAGN has no ORIN", "told by the gyroscope"));
    CHECK(anyNote(r, "4th value", "not used"));
    REQUIRE(r.hasMag());
    const ImuSample& s = r.samples[400];
    const glm::dvec3 truth = glm::conjugate(take.truth(s.time_us * 1e-6)) * glm::dvec3(0, 20, -40) +
                             glm::dvec3(120, -80, 40);
    CHECK(glm::length(s.mag_ut - truth) < 1.5);
  }
  SECTION("a field that does not turn with the camera is left out with a note") {
    TakeOptions o;
    o.magn = true, o.magn_turning = false;
    const ImuRecording r = readGpmfPayloads(makeTake(o).payloads, "take.mp4");
    CHECK(anyNote(r, "take.mp4: MAGN left out", "the heading comes from the gyroscope alone"));
    CHECK_FALSE(r.hasMag());
  }
}

TEST_CASE("a GPMF stream of an unexpected layout is left out with a note naming the file") {
  TakeOptions o;
  o.cori_three_fields = true;
  const ImuRecording r = readGpmfPayloads(makeTake(o).payloads, "take.mp4");
  CHECK(anyNote(r, "take.mp4: CORI", "has 3 values per sample, expected 4; left out"));
  REQUIRE(r.references.size() == 1);  // GRAV still
  CHECK(r.references[0].kind == DeviceReference::Kind::gravity);
  CHECK(r.hasGyro());

  // No usable ACCL or GYRO at all: an error naming the file and why.
  std::string devc = stream("ACCL", 2, 100, {{1, 2}, {3, 4}}, std::nullopt);
  try {
    readGpmfPayloads({{0.0, 1.0, nest("DEVC", devc)}}, "bad.mp4");
    FAIL("expected an InputError");
  } catch (const InputError& e) {
    CHECK_THAT(std::string(e.what()), Catch::Contains("bad.mp4") && Catch::Contains("ACCL") &&
                                          Catch::Contains("2 values per sample, expected 3"));
  }
}

TEST_CASE("the real GoPro MAX clip agrees with its own CORI and GRAV and leaves its MAGN out") {
  const ImuRecording r =
      readSensors({ilme::test::testData() / "gpmf" / "max-heromode-gpmf-small.mp4"});
  CHECK(r.references.size() == 2);
  CHECK(anyNote(r, "MAGN left out", "4th value"));
  CHECK_FALSE(r.hasMag());
  CHECK(anyNote(r, "ms behind the frames"));
  const HeadResult h = estimateWorld(r);
  const ReferenceAgreement* cori = agreementWith(h.summary, "CORI");
  const ReferenceAgreement* grav = agreementWith(h.summary, "GRAV");
  REQUIRE(cori);
  REQUIRE(grav);
  CHECK(grav->compared > 300);
  // bench/head_bench prints the figures; the goal there is 1 deg of GRAV.
  CHECK(*grav->inclination_rms_deg < 1.5);
  CHECK(*cori->rotation_rms_deg < 3.0);
}
