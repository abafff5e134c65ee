#include <catch2/catch.hpp>
#include <cstdlib>

#include "ilme/markers/detections_csv.hpp"
#include "ilme/model/status.hpp"
#include "media/clips.hpp"
#include "test_support.hpp"

using namespace ilme;
using namespace ilme::markers;
using namespace ilme::test;
namespace fs = std::filesystem;

namespace {

const std::string kHeader =
    "frame,time_ms,x,y,area,box_width,box_height,box_angle_deg,mean_luma,peak_luma,elongation\n";

std::string errorOf(const fs::path& path) {
  try {
    readDetectionsCsv(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("the detections CSV round-trips frames, candidates and frames without candidates") {
  TempDir dir;
  std::vector<FrameCandidates> frames(3);
  frames[0] = {0, 0, {{640.125, 360.5, 48, 7, 8, 12.5, 180.25, 231, 8.0 / 7.0}}};
  frames[1] = {1, 33, {}};
  frames[2] = {
      3, 100, {{10.5, 20.25, 30, 5, 6, 0, 99.5, 120, 1.2}, {11, 21, 31, 5, 7, 45, 100, 200, 1.4}}};
  const fs::path csv = dir / "d.csv";
  writeDetectionsCsv(csv, frames);
  CHECK(readText(csv) == kHeader +
                             "0,0,640.125,360.5,48,7,8,12.5,180.25,231,1.143\n"
                             "1,33,,,,,,,,,\n"
                             "3,100,10.5,20.25,30,5,6,0,99.5,120,1.2\n"
                             "3,100,11,21,31,5,7,45,100,200,1.4\n");
  const auto back = readDetectionsCsv(csv);
  REQUIRE(back.size() == 3);
  CHECK(back[0].candidates.size() == 1);
  CHECK(back[0].candidates[0].x == 640.125);
  CHECK(back[0].candidates[0].elongation == Approx(1.143));
  CHECK(back[1].frame == 1);
  CHECK(back[1].time_ms == 33);
  CHECK(back[1].candidates.empty());
  CHECK(back[2].frame == 3);
  REQUIRE(back[2].candidates.size() == 2);
  CHECK(back[2].candidates[1].box_angle_deg == 45.0);
}

TEST_CASE("the detections reader streams frame by frame") {
  TempDir dir;
  writeText(dir / "d.csv", kHeader +
                               "0,0,1,2,30,5,6,0,100,200,1.2\n0,0,3,4,30,5,6,0,100,200,1.2\n"
                               "2,67,5,6,30,5,6,0,100,200,1.2\n");
  DetectionsCsvReader reader(dir / "d.csv");
  auto first = reader.next();
  REQUIRE(first);
  CHECK(first->candidates.size() == 2);
  auto second = reader.next();
  REQUIRE(second);
  CHECK(second->frame == 2);
  CHECK_FALSE(reader.next());
}

TEST_CASE("a broken detections CSV is reported with its file and line") {
  TempDir dir;
  const fs::path csv = dir / "broken.csv";
  SECTION("rows out of frame order") {
    writeText(csv, kHeader +
                       "0,0,1,2,30,5,6,0,100,200,1.2\n2,67,1,2,30,5,6,0,100,200,1.2\n"
                       "1,33,1,2,30,5,6,0,100,200,1.2\n");
    CHECK_THAT(errorOf(csv), Catch::Contains("broken.csv:4") && Catch::Contains("frame order"));
  }
  SECTION("a frame whose rows disagree on its time") {
    writeText(csv, kHeader + "0,0,1,2,30,5,6,0,100,200,1.2\n0,5,1,2,30,5,6,0,100,200,1.2\n");
    CHECK_THAT(errorOf(csv), Catch::Contains("broken.csv:3") && Catch::Contains("time_ms"));
  }
  SECTION("a half-empty candidate row") {
    writeText(csv, kHeader + "0,0,1,2,,5,6,0,100,200,1.2\n");
    CHECK_THAT(errorOf(csv), Catch::Contains("broken.csv:2"));
  }
  SECTION("a number that is not one") {
    writeText(csv, kHeader + "0,0,1,abc,30,5,6,0,100,200,1.2\n");
    CHECK_THAT(errorOf(csv), Catch::Contains("broken.csv:2") && Catch::Contains("abc"));
  }
  SECTION("a missing column") {
    writeText(csv, "frame,time_ms,x,y\n0,0,1,2\n");
    CHECK_THAT(errorOf(csv), Catch::Contains("broken.csv") && Catch::Contains("area"));
  }
}

TEST_CASE("an unfinished detections writer leaves no file behind") {
  TempDir dir;
  {
    DetectionsCsvWriter writer(dir / "d.csv");
    writer.write({0, 0, {}});
  }
  CHECK_FALSE(fs::exists(dir / "d.csv"));
  int files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir.path())) ++files;
  CHECK(files == 0);
}

TEST_CASE("ilme detect writes the detections CSV and prints a summary") {
  TempDir dir;
  const fs::path clip = dir / "clip.mp4";
  REQUIRE(runQuiet("ffmpeg -nostdin -v error -y -f lavfi -i \"color=black:size=320x240:rate=30,"
                   "drawbox=x=100:y=100:w=8:h=8:color=white:t=fill,"
                   "drawbox=x=200:y=60:w=9:h=9:color=white:t=fill\" -t 1 -c:v libx264 -qp 4 "
                   "-pix_fmt yuv420p " +
                   quoted(clip)) == 0);
  const fs::path csv = dir / "out.csv";
  const fs::path log = dir / "log.txt";
  const int status = std::system((std::string(ILME_BINARY) + " detect " + quoted(clip) + " -o " +
                                  quoted(csv) + " --threads 2 > " + quoted(log) + " 2>&1")
                                     .c_str());
  CHECK(WEXITSTATUS(status) == 0);
  CHECK_THAT(readText(log), Catch::Contains("30 frames") &&
                                Catch::Contains("2.0 candidates per frame") &&
                                Catch::Contains("0 decode errors") && Catch::Contains("fps"));
  const auto frames = readDetectionsCsv(csv);
  REQUIRE(frames.size() == 30);
  REQUIRE(frames[10].candidates.size() == 2);
  // An 8x8 square over pixels 100..107 spans 100 to 108: its centre is 104.
  CHECK(frames[10].candidates[1].x == Approx(104.0).margin(0.3));
  CHECK(frames[10].candidates[1].y == Approx(104.0).margin(0.3));

  // With a region of interest around the first square only.
  const int roi = std::system((std::string(ILME_BINARY) + " detect " + quoted(clip) + " -o " +
                               quoted(csv) + " --roi 80,80,60,60 >/dev/null 2>&1")
                                  .c_str());
  CHECK(WEXITSTATUS(roi) == 0);
  CHECK(readDetectionsCsv(csv)[5].candidates.size() == 1);
}

TEST_CASE("ilme detect exits 1 on a bad video and 2 on bad options") {
  TempDir dir;
  writeText(dir / "old.csv", "keep me\n");
  const std::string base = std::string(ILME_BINARY) + " detect ";
  const fs::path log = dir / "log.txt";
  auto run = [&](const std::string& args) {
    const int status = std::system((base + args + " > " + quoted(log) + " 2>&1").c_str());
    return WEXITSTATUS(status);
  };
  CHECK(run(quoted(dir / "missing.mp4") + " -o " + quoted(dir / "old.csv")) == 1);
  CHECK_THAT(readText(log), Catch::Contains("missing.mp4") && Catch::Contains("no such file"));
  writeText(dir / "empty.mp4", "");
  CHECK(run(quoted(dir / "empty.mp4") + " -o " + quoted(dir / "old.csv")) == 1);
  CHECK_THAT(readText(log), Catch::Contains("empty.mp4") && Catch::Contains("empty"));
  CHECK(readText(dir / "old.csv") == "keep me\n");
  CHECK(run(quoted(dir / "empty.mp4") + " -o x.csv --block-size 40") == 2);
  CHECK_THAT(readText(log), Catch::Contains("block_size_px"));
  CHECK(run(quoted(dir / "empty.mp4") + " -o x.csv --roi 1,2,3") == 2);
  CHECK(run(quoted(dir / "empty.mp4") + " -o x.csv --threshold global:abc") == 2);
  CHECK(run(quoted(dir / "empty.mp4")) == 2);
}
