#include "ilme/model/csv.hpp"

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "ilme/model/atomic_file.hpp"
#include "ilme/model/clip_csv.hpp"
#include "ilme/model/status.hpp"
#include "test_support.hpp"

using namespace ilme;
namespace fs = std::filesystem;

namespace {

Clip sampleTracks() {
  Clip clip(tracksLayout({"control", "lower_lip"}));
  for (int f = 0; f < 4; ++f) {
    Frame frame(f * 33 + 7, 6);
    frame.set(0, 640.125 + f, ValueState::observed);
    frame.set(1, 360.1 - f * 0.3, ValueState::observed);
    frame.set(2, 48.7, ValueState::observed);
    const ValueState lip = f == 2   ? ValueState::lost
                           : f == 3 ? ValueState::interpolated
                                    : ValueState::observed;
    frame.set(3, 0.1 + f / 3.0, lip);
    frame.set(4, 1e-7 * f, lip);
    frame.set(5, 30, lip);
    clip.append(frame);
  }
  return clip;
}

}  // namespace

TEST_CASE("a tracks CSV round-trips values and states exactly") {
  test::TempDir dir;
  const Clip clip = sampleTracks();
  writeTracksCsv(clip, dir / "tracks.csv");
  const Clip back = readTracksCsv(dir / "tracks.csv");
  REQUIRE(back.channels() == clip.channels());
  REQUIRE(back.size() == clip.size());
  for (std::size_t i = 0; i < clip.size(); ++i) {
    CHECK(back[i].time_ms == clip[i].time_ms);
    CHECK(back[i].values == clip[i].values);  // bit-exact
    CHECK(back[i].states == clip[i].states);
  }
}

TEST_CASE("a tracks CSV has the architecture's columns and one row per marker per frame") {
  test::TempDir dir;
  writeTracksCsv(sampleTracks(), dir / "tracks.csv");
  const std::string text = test::readText(dir / "tracks.csv");
  CHECK(text.rfind("frame,time_ms,marker,x,y,area,state\n0,7,control,640.125,360.1,48.7,found\n",
                   0) == 0);
  CHECK(text.find("2,73,lower_lip,0.7666666666666666,2e-07,30,lost\n") != std::string::npos);
}

TEST_CASE("a wide CSV round-trips values exactly and empty cells read back as missing") {
  test::TempDir dir;
  Clip clip(ChannelLayout({"accel.x", "head.qw", "head.qx", "head.qy", "head.qz"}));
  Frame a(0, 5);
  for (std::size_t c = 0; c < 5; ++c) a.set(c, 0.1 * (c + 1) / 3.0);
  Frame b(10, 5);
  b.set(0, -9.80665);
  clip.append(a);
  clip.append(b);
  writeWideCsv(clip, dir / "wide.csv");
  const Clip back = readWideCsv(dir / "wide.csv");
  REQUIRE(back.size() == 2);
  CHECK(back[0].values == a.values);
  CHECK(back[1].values[0] == -9.80665);
  CHECK(back[1].states[1] == ValueState::missing);
  CHECK(back.channels().rotationStarts() == std::vector<std::size_t>{1});
}

TEST_CASE("a tracks CSV with wrong columns is refused with the file name and the header") {
  test::TempDir dir;
  test::writeText(dir / "bad.csv", "frame,time,marker,x,y\n0,0,a,1,2\n");
  try {
    readTracksCsv(dir / "bad.csv");
    FAIL("expected an InputError");
  } catch (const InputError& e) {
    const std::string message = e.what();
    CHECK(message.find("bad.csv") != std::string::npos);
    CHECK(message.find("frame,time_ms,marker,x,y,area,state") != std::string::npos);
  }
}

TEST_CASE("a NaN in a tracks CSV is refused with the file, line and column") {
  test::TempDir dir;
  test::writeText(dir / "nan.csv",
                  "frame,time_ms,marker,x,y,area,state\n0,0,a,1,2,3,found\n1,33,a,nan,2,3,found\n");
  try {
    readTracksCsv(dir / "nan.csv");
    FAIL("expected an InputError");
  } catch (const InputError& e) {
    const std::string message = e.what();
    CHECK(message.find("nan.csv:3:") != std::string::npos);
    CHECK(message.find("'x'") != std::string::npos);
  }
}

TEST_CASE("a tracks CSV whose frame misses a marker is refused") {
  test::TempDir dir;
  test::writeText(dir / "gap.csv",
                  "frame,time_ms,marker,x,y,area,state\n0,0,a,1,2,3,found\n0,0,b,1,2,3,found\n"
                  "1,33,a,1,2,3,found\n");
  CHECK_THROWS_AS(readTracksCsv(dir / "gap.csv"), InputError);
}

TEST_CASE("a tracks CSV lists its markers in any order per frame and reads them into place") {
  test::TempDir dir;
  test::writeText(dir / "order.csv",
                  "frame,time_ms,marker,x,y,area,state\n"
                  "0,0,a,1,2,3,found\n0,0,b,4,5,6,lost\n"
                  "1,17,b,7,8,9,found\n1,17,a,10,11,12,interpolated\n");
  const Clip clip = readTracksCsv(dir / "order.csv");
  REQUIRE(clip.size() == 2);
  CHECK(trackMarkers(clip.channels()) == std::vector<std::string>{"a", "b"});
  CHECK(clip[0].values == std::vector<double>{1, 2, 3, 4, 5, 6});
  CHECK(clip[1].values == std::vector<double>{10, 11, 12, 7, 8, 9});
  CHECK(clip[1].time_ms == 17);
  CHECK(clip[0].states[3] == ValueState::lost);
  CHECK(clip[1].states[0] == ValueState::interpolated);
}

TEST_CASE("a tracks CSV whose later frame names a marker the first lacks is refused naming it") {
  test::TempDir dir;
  test::writeText(dir / "new.csv",
                  "frame,time_ms,marker,x,y,area,state\n0,0,a,1,2,3,found\n0,0,b,1,2,3,found\n"
                  "1,33,a,1,2,3,found\n1,33,c,1,2,3,found\n");
  try {
    (void)readTracksCsv(dir / "new.csv");
    FAIL("expected an InputError");
  } catch (const InputError& e) {
    const std::string message = e.what();
    CHECK(message.find("new.csv: frame 1 lists marker 'c'") != std::string::npos);
  }
}

TEST_CASE("a tracks CSV whose frame has a marker twice or too many rows is refused") {
  test::TempDir dir;
  test::writeText(dir / "twice.csv",
                  "frame,time_ms,marker,x,y,area,state\n0,0,a,1,2,3,found\n0,0,b,1,2,3,found\n"
                  "1,33,a,1,2,3,found\n1,33,a,1,2,3,found\n");
  CHECK_THROWS_WITH(readTracksCsv(dir / "twice.csv"),
                    Catch::Contains("frame 1 lists marker 'a' twice"));
  test::writeText(dir / "more.csv",
                  "frame,time_ms,marker,x,y,area,state\n0,0,a,1,2,3,found\n"
                  "1,33,a,1,2,3,found\n1,33,b,1,2,3,found\n");
  CHECK_THROWS_WITH(readTracksCsv(dir / "more.csv"),
                    Catch::Contains("frame 1 has 2 rows for 1 markers"));
  test::writeText(dir / "skip.csv",
                  "frame,time_ms,marker,x,y,area,state\n0,0,a,1,2,3,found\n"
                  "2,33,a,1,2,3,found\n");
  CHECK_THROWS_WITH(readTracksCsv(dir / "skip.csv"),
                    Catch::Contains("frame 2 found where frame 1 was expected"));
}

TEST_CASE("a missing CSV file is reported by name") {
  test::TempDir dir;
  try {
    CsvReader reader(dir / "nowhere.csv");
    FAIL("expected an InputError");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("nowhere.csv: no such file") != std::string::npos);
  }
}

TEST_CASE("the CSV reader accepts quoted headers, CRLF and a byte-order mark") {
  test::TempDir dir;
  test::writeText(dir / "q.csv", "\xEF\xBB\xBF\"Time (s)\",\"X (m/s^2)\"\r\n0.5,\"9.81\"\r\n");
  CsvReader reader(dir / "q.csv");
  CHECK(reader.header() == std::vector<std::string>{"Time (s)", "X (m/s^2)"});
  REQUIRE(reader.next());
  CHECK(reader.number(0) == 0.5);
  CHECK(reader.number(1) == 9.81);
  CHECK_FALSE(reader.next());
}

TEST_CASE("numbers are written in their shortest exact form") {
  CHECK(formatNumber(0.1) == "0.1");
  CHECK(formatNumber(12.0) == "12");
  CHECK(formatNumber(1.0 / 3.0) == "0.3333333333333333");
  CHECK(formatFixed(1.23456, 3) == "1.235");
  CHECK(formatFixed(2.0, 3) == "2");
}

TEST_CASE("an atomic write that fails leaves the previous file untouched") {
  test::TempDir dir;
  const fs::path target = dir / "calibration.json";
  test::writeText(target, "old contents");
  CHECK_THROWS(writeFileAtomically(target, [](std::ostream& out) {
    out << "half of the new";
    throw InputError("disk trouble");
  }));
  CHECK(test::readText(target) == "old contents");
  // No temporary file is left beside it.
  int entries = 0;
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    (void)entry;
    ++entries;
  }
  CHECK(entries == 1);
  writeFileAtomically(target, [](std::ostream& out) { out << "new"; });
  CHECK(test::readText(target) == "new");
}

TEST_CASE("an atomic write into a folder that does not exist names the folder") {
  test::TempDir dir;
  CHECK_THROWS_WITH(writeFileAtomically(dir / "no" / "such.csv", [](std::ostream&) {}),
                    Catch::Contains("does not exist"));
}
