// A zipped Sensor Logger export is read through libzip with its entries in memory; bad archives
// are refused with a message naming the zip, and the entry where there is one.
#include <catch2/catch.hpp>
#include <string>

#include "ilme/model/status.hpp"
#include "ilme/sensors/readers.hpp"
#include "test_support.hpp"
#include "zip_fixture.hpp"

using namespace ilme;
using namespace ilme::sensors;
using ilme::test::TempDir;

namespace {

// Sensor Logger's layout: time (ns), seconds_elapsed, then z, y, x; `rows` rows at 100 Hz.
std::string loggerCsv(double x, double y, double z, int rows) {
  std::string s = "time,seconds_elapsed,z,y,x\n";
  for (int i = 0; i < rows; ++i) {
    const double t = i / 100.0;
    s += std::to_string(1700000000000000000LL + static_cast<long long>(t * 1e9)) + "," +
         std::to_string(t) + "," + std::to_string(z) + "," + std::to_string(y) + "," +
         std::to_string(x) + "\n";
  }
  return s;
}

std::string errorOf(const std::filesystem::path& path) {
  try {
    readSensors({path});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::vector<test::ZipItem> recording() {
  return {{"rec/Accelerometer.csv", loggerCsv(0, 0, 0.2, 60)},
          {"rec/Gravity.csv", loggerCsv(0, 0, 9.8, 60)},
          {"rec/Gyroscope.csv", loggerCsv(0, 0.1, 0, 60)},
          {"rec/Metadata.json", "{\"device\": \"phone\"}"}};
}

}  // namespace

TEST_CASE("a deflated Sensor Logger zip reads like its folder, other entries ignored") {
  TempDir dir;
  test::writeZip(dir / "export.zip", recording());
  const ImuRecording r = readSensors({dir / "export.zip"});
  CHECK(r.format == "sensor-logger");
  REQUIRE(r.samples.size() == 60);
  CHECK(r.samples[30].accel_m_per_s2.z == Approx(10.0));
  CHECK(r.samples[30].gyro_rad_per_s.y == Approx(0.1));
}

TEST_CASE("a bad row in a zipped CSV is reported as zip/entry:line") {
  TempDir dir;
  auto items = recording();
  items[2].data += "1700000000600000000,0.6,0,abc,0\n";
  test::writeZip(dir / "export.zip", items);
  const std::string error = errorOf(dir / "export.zip");
  CHECK_THAT(error, Catch::StartsWith((dir / "export.zip").string() + "/rec/Gyroscope.csv:62:"));
  CHECK_THAT(error, Catch::Contains("abc"));
}

TEST_CASE("a zip entry whose data fails its CRC is refused naming the zip and the entry") {
  TempDir dir;
  auto items = recording();
  items[2].stored = true;  // its bytes appear as they are, so one can be changed in place
  test::writeZip(dir / "export.zip", items);
  std::string bytes = test::readText(dir / "export.zip");
  const std::size_t at = bytes.find("0.100000");
  REQUIRE(at != std::string::npos);
  bytes[at + 2] = '7';
  test::writeText(dir / "export.zip", bytes);
  const std::string error = errorOf(dir / "export.zip");
  CHECK_THAT(error, Catch::StartsWith((dir / "export.zip").string() + "/rec/Gyroscope.csv:"));
  CHECK_THAT(error, Catch::Contains("corrupt") && Catch::Contains("export the recording again"));
}

TEST_CASE("a file named .zip that is no zip, or a cut-short zip, is refused naming it") {
  TempDir dir;
  test::writeText(dir / "export.zip", "time,seconds_elapsed,z,y,x\n");
  std::string error = errorOf(dir / "export.zip");
  CHECK_THAT(error, Catch::StartsWith((dir / "export.zip").string() + ": cannot be read as a zip"));
  CHECK_THAT(error, Catch::Contains("unzip it and pass the folder"));

  test::writeZip(dir / "whole.zip", recording());
  const std::string bytes = test::readText(dir / "whole.zip");
  test::writeText(dir / "cut.zip", bytes.substr(0, bytes.size() / 2));
  error = errorOf(dir / "cut.zip");
  CHECK_THAT(error, Catch::StartsWith((dir / "cut.zip").string() + ": "));
}

TEST_CASE("a zip with no CSV in it is refused naming the zip") {
  TempDir dir;
  test::writeZip(dir / "export.zip", {{"rec/Metadata.json", "{}"}});
  CHECK_THAT(errorOf(dir / "export.zip"), Catch::Contains("export.zip: no CSV files in it"));
}

TEST_CASE("an encrypted zip entry is refused naming it and saying what to do") {
  TempDir dir;
  auto items = recording();
  test::writeZip(dir / "export.zip", items);
  int code = 0;
  zip_t* archive = zip_open((dir / "export.zip").c_str(), 0, &code);
  REQUIRE(archive != nullptr);
  const zip_int64_t index = zip_name_locate(archive, "rec/Gyroscope.csv", 0);
  REQUIRE(index >= 0);
  REQUIRE(zip_file_set_encryption(archive, static_cast<zip_uint64_t>(index), ZIP_EM_AES_256,
                                  "secret") == 0);
  REQUIRE(zip_close(archive) == 0);
  const std::string error = errorOf(dir / "export.zip");
  CHECK_THAT(error, Catch::StartsWith((dir / "export.zip").string() + "/rec/Gyroscope.csv:"));
  CHECK_THAT(error, Catch::Contains("without a password"));
}
