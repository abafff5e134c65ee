#include "ilme/markers/detect_video.hpp"

#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>

#include "ilme/markers/detections_csv.hpp"
#include "ilme/model/status.hpp"
#include "markers/detect_synthetic.hpp"
#include "media/clips.hpp"
#include "test_support.hpp"

using namespace ilme;
using namespace ilme::markers;
using namespace ilme::test;
namespace fs = std::filesystem;

namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 360;

// Markers drifting 0.6 px right and 0.3 px down per frame; truth[f] are frame f's centres.
struct MarkerClip {
  fs::path path;
  std::vector<std::vector<Blob>> truth;
};

MarkerClip makeMarkerClip(const fs::path& dir, const std::string& name, int frames,
                          const std::string& extra = "") {
  MarkerClip clip;
  const fs::path raw = dir / (name + ".gray");
  {
    std::ofstream out(raw, std::ios::binary);
    const SyntheticFrame base = renderMarkers(kWidth, kHeight, 6, 77);
    for (int f = 0; f < frames; ++f) {
      SyntheticFrame frame = renderMarkers(kWidth, kHeight, 0, 100 + f);
      std::vector<double> image(frame.luma.begin(), frame.luma.end());
      std::vector<Blob> moved = base.markers;
      for (Blob& b : moved) {
        b.x += 0.6 * f;
        b.y += 0.3 * f;
        b.sigma_x = b.sigma_y = 2.5;
        addBlob(image, kWidth, kHeight, b);
      }
      for (std::size_t i = 0; i < image.size(); ++i) {
        frame.luma[i] = static_cast<std::uint8_t>(std::min(255.0, image[i]));
      }
      out.write(reinterpret_cast<const char*>(frame.luma.data()),
                static_cast<std::streamsize>(frame.luma.size()));
      clip.truth.push_back(moved);
    }
  }
  clip.path = dir / name;
  const std::string command =
      "ffmpeg -nostdin -v error -y -f rawvideo -pix_fmt gray -s 640x360 -framerate 30 -i " +
      quoted(raw) + " -c:v libx264 -preset ultrafast -qp 10 -bf 2 -g 15 -pix_fmt yuv420p " + extra +
      " " + quoted(clip.path);
  REQUIRE(runQuiet(command) == 0);
  fs::remove(raw);
  return clip;
}

std::vector<FrameCandidates> detectAll(const fs::path& video, int threads,
                                       DetectVideoSummary* summary = nullptr) {
  DetectVideoOptions options;
  options.threads = threads;
  std::vector<FrameCandidates> frames;
  const DetectVideoSummary s =
      detectVideo(video, options, [&](FrameCandidates&& f) { frames.push_back(std::move(f)); });
  if (summary) *summary = s;
  return frames;
}

bool same(const Candidate& a, const Candidate& b) {
  return a.x == b.x && a.y == b.y && a.area_px2 == b.area_px2 && a.box_width == b.box_width &&
         a.box_height == b.box_height && a.box_angle_deg == b.box_angle_deg &&
         a.mean_luma == b.mean_luma && a.peak_luma == b.peak_luma && a.elongation == b.elongation;
}

}  // namespace

TEST_CASE("detection over a video finds the moving markers of every frame in frame order") {
  TempDir dir;
  const MarkerClip clip = makeMarkerClip(dir.path(), "markers.mp4", 30);
  DetectVideoSummary summary;
  const auto frames = detectAll(clip.path, 2, &summary);
  REQUIRE(frames.size() == 30);
  const auto truth_times = ffprobeFrameTimes(clip.path);
  double error_sum = 0.0;
  int matched = 0;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    INFO("frame " << f);
    CHECK(frames[f].frame == static_cast<std::int64_t>(f));
    CHECK(std::abs(frames[f].time_ms - truth_times[f] * 1000.0) <= 0.5 + 1e-6);
    REQUIRE(frames[f].candidates.size() == clip.truth[f].size());
    for (const Blob& b : clip.truth[f]) {
      double best = 1e9;
      for (const Candidate& c : frames[f].candidates)
        best = std::min(best, std::hypot(c.x - b.x, c.y - b.y));
      CHECK(best < 1.0);
      error_sum += best;
      ++matched;
    }
  }
  CHECK(error_sum / matched <= 0.3);
  CHECK(summary.frames == 30);
  CHECK(summary.candidates == 180);
  CHECK(summary.candidatesPerFrame() == Approx(6.0));
  CHECK(summary.decode_errors == 0);
  CHECK(summary.threads == 2);
  CHECK_THAT(summary.brief(), Catch::Contains("30 frames") && Catch::Contains("6.0 candidates"));
}

TEST_CASE("single- and multi-threaded detection give identical results") {
  TempDir dir;
  const MarkerClip clip = makeMarkerClip(dir.path(), "same.mkv", 40);
  const auto one = detectAll(clip.path, 1);
  for (int threads : {2, 3, 8}) {
    const auto many = detectAll(clip.path, threads);
    REQUIRE(many.size() == one.size());
    for (std::size_t f = 0; f < one.size(); ++f) {
      REQUIRE(many[f].frame == one[f].frame);
      REQUIRE(many[f].time_ms == one[f].time_ms);
      REQUIRE(many[f].candidates.size() == one[f].candidates.size());
      for (std::size_t i = 0; i < one[f].candidates.size(); ++i) {
        CHECK(same(many[f].candidates[i], one[f].candidates[i]));
      }
    }
  }
}

TEST_CASE("the detections CSV of a video reads back to the same candidates") {
  TempDir dir;
  const MarkerClip clip = makeMarkerClip(dir.path(), "csv.mp4", 12);
  const fs::path csv = dir / "detections.csv";
  DetectVideoOptions options;
  const DetectVideoSummary summary = detectVideoToCsv(clip.path, csv, options);
  const auto direct = detectAll(clip.path, 1);
  const auto read = readDetectionsCsv(csv);
  REQUIRE(read.size() == direct.size());
  CHECK(summary.frames == 12);
  for (std::size_t f = 0; f < read.size(); ++f) {
    REQUIRE(read[f].candidates.size() == direct[f].candidates.size());
    CHECK(read[f].time_ms == direct[f].time_ms);
    for (std::size_t i = 0; i < read[f].candidates.size(); ++i) {
      CHECK(read[f].candidates[i].x == Approx(direct[f].candidates[i].x).margin(0.0005));
      CHECK(read[f].candidates[i].area_px2 == direct[f].candidates[i].area_px2);
    }
  }
  CHECK(readText(csv).rfind("frame,time_ms,x,y,area,", 0) == 0);
}

TEST_CASE("a video cut mid-stream fails and leaves an existing detections file untouched") {
  TempDir dir;
  const MarkerClip clip = makeMarkerClip(dir.path(), "whole.mp4", 30, "-movflags +faststart");
  const std::string bytes = readText(clip.path);
  const fs::path cut = dir / "cut.mp4";
  writeText(cut, bytes.substr(0, bytes.size() * 7 / 10));
  const fs::path csv = dir / "detections.csv";
  writeText(csv, "old contents\n");
  try {
    detectVideoToCsv(cut, csv, {});
    FAIL("no error for a truncated video");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Catch::Contains("cut.mp4") && Catch::Contains("ends early"));
  }
  CHECK(readText(csv) == "old contents\n");
  int files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir.path())) ++files;
  CHECK(files == 3);  // whole.mp4, cut.mp4 and the old CSV: no temporary file left behind

  DetectVideoOptions allow;
  allow.allow_truncated = true;
  const DetectVideoSummary summary = detectVideoToCsv(cut, csv, allow);
  CHECK(summary.truncated);
  CHECK(summary.frames > 5);
  CHECK(summary.frames < 30);
  CHECK(readDetectionsCsv(csv).size() == static_cast<std::size_t>(summary.frames));
}

TEST_CASE("corrupt frames in the middle are counted and detection goes on") {
  TempDir dir;
  const MarkerClip clip = makeMarkerClip(dir.path(), "good.mp4", 40, "-movflags +faststart");
  corruptPacket(clip.path, dir / "bad.mp4", 20);
  DetectVideoSummary summary;
  const auto frames = detectAll(dir / "bad.mp4", 2, &summary);
  CHECK(summary.decode_errors > 0);
  CHECK(frames.size() >= 30);
  CHECK(frames.back().frame == 39);
  CHECK(frames.back().candidates.size() == 6);
}

TEST_CASE("cancelling detection stops it and writes nothing") {
  TempDir dir;
  const MarkerClip clip = makeMarkerClip(dir.path(), "cancel.mp4", 30);
  std::atomic<bool> cancel{false};
  Progress progress;
  progress.cancel = &cancel;
  progress.on_progress = [&](std::int64_t done, std::int64_t, const std::string&) {
    if (done >= 5) cancel = true;
  };
  const fs::path csv = dir / "detections.csv";
  CHECK_THROWS_AS(detectVideoToCsv(clip.path, csv, {}, progress), CancelledError);
  CHECK_FALSE(fs::exists(csv));
}

TEST_CASE("an error in the frame callback stops detection and reaches the caller") {
  TempDir dir;
  const MarkerClip clip = makeMarkerClip(dir.path(), "callback.mp4", 30);
  int seen = 0;
  CHECK_THROWS_WITH(detectVideo(clip.path, {},
                                [&](FrameCandidates&&) {
                                  if (++seen == 3) throw std::runtime_error("disk full");
                                }),
                    "disk full");
  CHECK(seen == 3);
}

TEST_CASE("detection of a missing or non-video file fails naming the file") {
  TempDir dir;
  CHECK_THROWS_WITH(detectVideo(dir / "missing.mp4", {}, [](FrameCandidates&&) {}),
                    Catch::Contains("missing.mp4"));
  writeText(dir / "text.mov", "not a movie at all\n");
  CHECK_THROWS_WITH(detectVideo(dir / "text.mov", {}, [](FrameCandidates&&) {}),
                    Catch::Contains("text.mov") && Catch::Contains("not a video"));
}
