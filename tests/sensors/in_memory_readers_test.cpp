// The sensor readers from memory (parseHeadCsv, parseGenericCsv, parseGpmf through FFmpeg's
// custom I/O): the same recording as from the file, and messages that name the file as given.
#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>

#include "ilme/model/status.hpp"
#include "ilme/sensors/head_csv.hpp"
#include "ilme/sensors/readers.hpp"
#include "test_support.hpp"

using namespace ilme;
namespace fs = std::filesystem;

namespace {

std::string bytesOf(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

}  // namespace

TEST_CASE("a head CSV read from memory is the head of the file") {
  const std::string text =
      "time_ms,yaw_deg,pitch_deg,roll_deg,qw,qx,qy,qz\n"
      "0,0,0,0,1,0,0,0\n"
      "10,1.5,0,0,0.9999143,0,0,0.0130896\n";
  const Clip head = sensors::parseHeadCsv(text, "head.csv");
  REQUIRE(head.size() == 2);
  CHECK(head[1].time_ms == 10);
  CHECK(head[1].values[0] == 1.5);
  CHECK_THROWS_WITH(sensors::parseHeadCsv("time_ms,yaw_deg,pitch_deg,roll_deg,qw,qx,qy,qz\n"
                                          "0,0,0,0,2,0,0,0\n",
                                          "out/head.csv"),
                    Catch::Contains("out/head.csv:2") && Catch::Contains("unit quaternion"));
}

TEST_CASE("a generic sensor CSV read from memory is the recording of the file") {
  const std::string text =
      "time_s,accel_x_m_s2,accel_y_m_s2,accel_z_m_s2,gyro_x_rad_s,gyro_y_rad_s,gyro_z_rad_s\n"
      "0,0,9.81,0,0.01,0,0\n0.01,0,9.8,0.1,0.02,0,0\n0.02,0,9.79,0.2,0.03,0,0\n";
  test::TempDir dir;
  std::ofstream(dir / "s.csv") << text;
  const sensors::ImuRecording from_file = sensors::readGenericCsv(dir / "s.csv", {});
  const sensors::ImuRecording from_text = sensors::parseGenericCsv(text, "s.csv", {});
  REQUIRE(from_text.samples.size() == 3);
  REQUIRE(from_file.samples.size() == 3);
  CHECK(from_text.samples[2].time_us == 20000);
  CHECK(from_text.samples[2].accel_m_per_s2 == from_file.samples[2].accel_m_per_s2);
  CHECK(from_text.samples[1].gyro_rad_per_s.x == 0.02);
  CHECK_THROWS_WITH(sensors::parseGenericCsv("time_s,accel_x_m_s2\nabc,1\n", "phone/s.csv", {}),
                    Catch::Contains("phone/s.csv"));
}

TEST_CASE("a GoPro MP4 read from memory gives the telemetry of the file") {
  for (const char* name : {"hero7-gpmf-small.mp4", "max-heromode-gpmf-small.mp4"}) {
    INFO(name);
    const fs::path path = test::testData() / "gpmf" / name;
    const sensors::ImuRecording from_file = sensors::readGpmf(path);
    const sensors::ImuRecording from_memory = sensors::parseGpmf(bytesOf(path), path.string());
    REQUIRE(from_memory.samples.size() == from_file.samples.size());
    REQUIRE(from_memory.samples.size() > 100);
    CHECK(from_memory.clock_is_video);
    CHECK(from_memory.accel_rate_hz == from_file.accel_rate_hz);
    for (std::size_t i = 0; i < from_file.samples.size(); i += 97) {
      CHECK(from_memory.samples[i].time_us == from_file.samples[i].time_us);
      CHECK(from_memory.samples[i].accel_m_per_s2 == from_file.samples[i].accel_m_per_s2);
      CHECK(from_memory.samples[i].gyro_rad_per_s == from_file.samples[i].gyro_rad_per_s);
    }
  }
}

TEST_CASE("bytes that are no MP4 are refused from memory by name") {
  CHECK_THROWS_WITH(sensors::parseGpmf("not a video at all", "card/GOPR0001.MP4"),
                    Catch::Contains("card/GOPR0001.MP4"));
  CHECK_THROWS_WITH(sensors::parseGpmf("", "card/empty.MP4"), Catch::Contains("card/empty.MP4"));
}

TEST_CASE("a GoPro timestamp no 64-bit integer holds is ignored, not undefined behaviour") {
  // Found by fuzz/fuzz_gpmf.cpp: an STMP of 1.4e19 us was cast to int64 (undefined; the sanitized
  // suite aborts on it). Now it is left out and the payload's own time stands.
  const fs::path path = fs::path(ILME_SOURCE_DIR) / "fuzz/regressions/gpmf/stmp-beyond-int64.mp4";
  try {
    const sensors::ImuRecording rec = sensors::parseGpmf(bytesOf(path), "found.mp4");
    CHECK(rec.source == "found.mp4");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Catch::Contains("found.mp4"));
  }
}

TEST_CASE("a sensor time beyond any recording is refused naming the file and line") {
  // Found by fuzz/fuzz_sensor_folder.cpp: a time of 1e117 s became INT64_MIN microseconds and the
  // rate's subtraction overflowed (undefined behaviour). Such a row is now refused.
  const std::string text =
      "time_s,accel_x_m_s2,accel_y_m_s2,accel_z_m_s2\n0,0,9.8,0\n1e117,0,9.8,0\n0.02,0,9.8,0\n";
  CHECK_THROWS_WITH(sensors::parseGenericCsv(text, "phone/s.csv", {}),
                    Catch::Contains("phone/s.csv:3") && Catch::Contains("beyond any recording"));
}
