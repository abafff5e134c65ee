// A project file may come with someone else's footage: its paths are resolved against its folder,
// what Ilme writes stays inside the output folder the user chose, whatever the take and clip names
// say, and nothing in it makes Ilme open a network address or run anything.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <set>

#include "ilme/markers/calibrate_video.hpp"
#include "ilme/media/video_source.hpp"
#include "ilme/pipeline/process.hpp"
#include "ilme/pipeline/project.hpp"
#include "ilme/synth/capture.hpp"
#include "test_support.hpp"

using namespace ilme;
using namespace ilme::pipeline;
namespace fs = std::filesystem;

namespace {

std::string loadError(const fs::path& path) {
  try {
    loadProject(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string projectWith(const std::string& extra) {
  return R"({"format": "ilme-project", "version": 1, "sources": {"video": "capture.mp4"},
             "calibration": "calibration.json")" +
         extra + "}";
}

std::set<fs::path> filesUnder(const fs::path& dir) {
  std::set<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_directory()) files.insert(e.path());
  }
  return files;
}

}  // namespace

TEST_CASE("a project's output folder outside its own folder is refused, inside it is kept") {
  test::TempDir dir;
  fs::create_directories(dir / "shoot");
  for (const std::string& outside : {std::string("../../elsewhere"), std::string("../sibling"),
                                     (dir.path() / "elsewhere").string(), std::string("/tmp")}) {
    test::writeText(dir / "shoot" / "p.json", projectWith(R"(, "output": ")" + outside + "\""));
    const std::string error = loadError(dir / "shoot" / "p.json");
    INFO(outside);
    CHECK_THAT(error, Catch::Contains("\"output\"") &&
                          Catch::Contains("outside the project's folder") &&
                          Catch::Contains("pass -o to ilme process"));
  }
  test::writeText(dir / "shoot" / "p.json", projectWith(R"(, "output": "results/day one")"));
  CHECK(loadProject(dir / "shoot" / "p.json").output_dir == dir / "shoot" / "results" / "day one");
}

TEST_CASE("a project's output folder that is a link out of its folder is refused") {
  test::TempDir dir;
  fs::create_directories(dir / "shoot");
  fs::create_directories(dir / "victim");
  fs::create_directory_symlink(dir / "victim", dir / "shoot" / "out");
  test::writeText(dir / "shoot" / "p.json", projectWith(R"(, "output": "out/takes")"));
  CHECK_THAT(loadError(dir / "shoot" / "p.json"), Catch::Contains("outside the project's folder"));
}

TEST_CASE("a path with a NUL or another control character in a project is refused naming it") {
  test::TempDir dir;
  test::writeText(dir / "p.json", R"({"format": "ilme-project", "version": 1,
    "sources": {"video": "capture.mp4\u0000../../etc/passwd"}, "calibration": "c.json"})");
  CHECK_THAT(loadError(dir / "p.json"),
             Catch::Contains("\"sources.video\"") && Catch::Contains("NUL"));
  test::writeText(dir / "p.json", projectWith(R"(, "rig": "rig\n.json")"));
  CHECK_THAT(loadError(dir / "p.json"), Catch::Contains("\"rig\"") && Catch::Contains("control"));
}

TEST_CASE("files written for a project must be inside its folder") {
  test::TempDir dir;
  Project project;
  project.file = dir / "shoot" / "p.json";
  CHECK_NOTHROW(
      requireInsideProjectFolder(project, dir / "shoot" / "calibration.json", "calibration"));
  CHECK_NOTHROW(requireInsideProjectFolder(project, dir / "shoot" / "a" / "b.csv", "tracks"));
  try {
    requireInsideProjectFolder(project, dir / "shoot" / ".." / "calibration.json", "calibration");
    FAIL("a calibration outside the folder was accepted");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Catch::Contains("the calibration") && Catch::Contains("outside"));
  }
  CHECK_THROWS_AS(requireInsideProjectFolder(project, "/etc/passwd", "rig"), InputError);
  // A project not saved yet has no folder of its own: the user picks where it goes.
  CHECK_NOTHROW(requireInsideProjectFolder(Project{}, "/anywhere/calibration.json", "calibration"));
}

TEST_CASE("take and clip names cannot put a file outside the output folder") {
  test::TempDir dir;
  synth::CaptureOptions capture;
  capture.seed = 5;
  capture.duration_s = 5.0;
  capture.width = 640;
  capture.height = 360;
  const synth::CaptureSummary made = synth::generateCapture(capture, dir / "media");
  markers::CalibrateVideoOptions calibrate;
  calibrate.layout = synth::captureLayout(capture);
  for (const auto& pose : made.calibration) {
    const std::string name = pose.name;
    calibrate.times_ms[name == "neutral" ? 0
                       : name == "min"   ? 1
                                         : 2] =
        static_cast<std::int64_t>(std::llround(pose.time_s * 1000.0));
  }
  fs::create_directories(dir / "shoot");
  markers::writeCalibration(markers::calibrateVideo(dir / "media" / "capture.mp4", calibrate),
                            dir / "shoot" / "calibration.json");

  Project project;
  project.file = dir / "shoot" / "p.json";
  project.name = "../../name_escape";
  project.sources.video = dir / "media" / "capture.mp4";
  project.calibration = dir / "shoot" / "calibration.json";
  project.inline_cuts.takes = {{"../../take_escape", 0, 1500},
                               {dir.path().string() + "/abs_escape", 1500, 3000},
                               {std::string("nul\0/../x", 9), 3000, 4900}};
  ProjectClip clip;
  clip.name = "../../../clip_escape";
  clip.sources.video = project.sources.video;
  clip.inline_cuts.takes = {{"/", 0, 2000}};
  project.clips.push_back(clip);

  const std::set<fs::path> before = filesUnder(dir.path());
  ProcessOptions options;
  options.output_dir = dir / "shoot" / "out";
  const ProcessSummary summary = processProject(project, options);
  REQUIRE(summary.clips.size() == 1);
  CHECK(summary.clips[0].error.empty());
  const std::set<fs::path> after = filesUnder(dir.path());
  int written = 0;
  for (const fs::path& f : after) {
    if (before.count(f)) continue;
    ++written;
    INFO(f);
    const fs::path rel = f.lexically_relative(dir / "shoot" / "out");
    CHECK((!rel.empty() && *rel.begin() != ".."));
  }
  CHECK(written >= 6);  // tracks, head, animation, three take WAVs, and the clip's own
  CHECK_FALSE(fs::exists(dir / "abs_escape.wav"));
  CHECK_FALSE(fs::exists(dir / "take_escape.wav"));
}

TEST_CASE("a video name that reads as an FFmpeg protocol is opened as the file of that name") {
  // "concat:a.mp4" is a file of that name, not FFmpeg's concat protocol over a.mp4.
  test::TempDir dir;
  REQUIRE(std::system(("ffmpeg -v error -f lavfi -i testsrc=size=64x48:rate=10 -t 0.5 -c:v libx264 "
                       "-pix_fmt yuv420p '" +
                       (dir / "a.mp4").string() + "'")
                          .c_str()) == 0);
  test::writeText(dir / "concat:a.mp4", "not a video");
  const fs::path before = fs::current_path();
  fs::current_path(dir.path());
  CHECK(media::VideoSource("a.mp4").info().width == 64);
  CHECK_THROWS_WITH(media::VideoSource("concat:a.mp4"), Catch::Contains("not a video file"));
  fs::current_path(before);
}

TEST_CASE("a video that is a playlist of network addresses makes no connection") {
  // A listener on the loopback: the playlist points at it, so any connection would be seen.
  const int listener = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK, 0);
  REQUIRE(listener >= 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::bind(listener, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0);
  socklen_t length = sizeof(address);
  REQUIRE(::getsockname(listener, reinterpret_cast<sockaddr*>(&address), &length) == 0);
  REQUIRE(::listen(listener, 4) == 0);
  const std::string url = "http://127.0.0.1:" + std::to_string(ntohs(address.sin_port));

  test::TempDir dir;
  test::writeText(dir / "capture.mp4", "#EXTM3U\n#EXT-X-TARGETDURATION:10\n#EXTINF:10,\n" + url +
                                           "/segment.ts\n#EXT-X-ENDLIST\n");
  CHECK_THROWS_AS(media::VideoSource(dir / "capture.mp4"), InputError);
  const int accepted = ::accept(listener, nullptr, nullptr);
  CHECK(accepted < 0);  // nobody connected
  if (accepted >= 0) ::close(accepted);
  ::close(listener);
}
