// The synthetic capture's truth checked against the video as an independent decoder (the ffmpeg
// program) shows it: marker centres, hidden markers, frame times, rotation, taps, determinism.
#include "ilme/synth/capture.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "ilme/model/clip_csv.hpp"
#include "ilme/sensors/readers.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using ilme::test::TempDir;

namespace {

std::string run(const std::string& command) {
  std::string output;
  FILE* pipe = ::popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof(buffer), pipe)) output.append(buffer, n);
  REQUIRE(::pclose(pipe) == 0);
  return output;
}

std::string quoted(const fs::path& path) { return "'" + path.string() + "'"; }

// Every frame of the video as 8-bit luma in the displayed orientation (ffmpeg applies the
// rotation tag), in presentation order, one decoded picture per coded frame.
std::vector<std::vector<std::uint8_t>> decodeLuma(const fs::path& video, const fs::path& scratch,
                                                  int width, int height) {
  const fs::path raw = scratch / "frames.gray";
  run("ffmpeg -v error -y -i " + quoted(video) +
      " -map 0:v:0 -fps_mode passthrough -f rawvideo -pix_fmt gray " + quoted(raw));
  const std::string bytes = ilme::test::readText(raw);
  fs::remove(raw);
  const std::size_t size = static_cast<std::size_t>(width) * height;
  REQUIRE(bytes.size() % size == 0);
  std::vector<std::vector<std::uint8_t>> frames(bytes.size() / size);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    frames[f].assign(bytes.begin() + static_cast<std::ptrdiff_t>(f * size),
                     bytes.begin() + static_cast<std::ptrdiff_t>((f + 1) * size));
  }
  return frames;
}

struct Blob {
  bool found = false;
  double x = 0.0, y = 0.0;  // pixel centres at integer + 0.5
  double peak_over_background = 0.0;
};

// The intensity-weighted centre of the bright blob at (x, y): the 8-connected region above the
// local background that holds the brightest pixel near (x, y), weighted by brightness over the
// background. `reach` bounds the search window.
Blob blobAt(const std::vector<std::uint8_t>& luma, int width, int height, double x, double y,
            int reach) {
  Blob blob;
  const int ci = static_cast<int>(std::floor(x));
  const int cj = static_cast<int>(std::floor(y));
  const int i0 = std::max(0, ci - reach), i1 = std::min(width - 1, ci + reach);
  const int j0 = std::max(0, cj - reach), j1 = std::min(height - 1, cj + reach);
  std::vector<int> border;
  for (int i = i0; i <= i1; ++i) {
    border.push_back(luma[j0 * width + i]);
    border.push_back(luma[j1 * width + i]);
  }
  for (int j = j0; j <= j1; ++j) {
    border.push_back(luma[j * width + i0]);
    border.push_back(luma[j * width + i1]);
  }
  std::nth_element(border.begin(), border.begin() + border.size() / 2, border.end());
  const double background = border[border.size() / 2];
  // Brightest pixel within 3 px of the given point.
  int best_i = ci, best_j = cj, best = -1;
  for (int j = std::max(j0, cj - 3); j <= std::min(j1, cj + 3); ++j) {
    for (int i = std::max(i0, ci - 3); i <= std::min(i1, ci + 3); ++i) {
      if (luma[j * width + i] > best) {
        best = luma[j * width + i];
        best_i = i;
        best_j = j;
      }
    }
  }
  blob.peak_over_background = best - background;
  const double threshold = background + std::max(12.0, 0.15 * (best - background));
  if (best <= threshold) return blob;
  // Flood fill of the region above the threshold.
  const int bw = i1 - i0 + 1, bh = j1 - j0 + 1;
  std::vector<char> seen(static_cast<std::size_t>(bw) * bh, 0);
  std::vector<std::pair<int, int>> stack{{best_i, best_j}};
  seen[(best_j - j0) * bw + (best_i - i0)] = 1;
  double sum = 0.0, sx = 0.0, sy = 0.0;
  while (!stack.empty()) {
    auto [i, j] = stack.back();
    stack.pop_back();
    const double w = luma[j * width + i] - background;
    sum += w;
    sx += w * (i + 0.5);
    sy += w * (j + 0.5);
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        const int ni = i + di, nj = j + dj;
        if (ni < i0 || ni > i1 || nj < j0 || nj > j1) continue;
        char& s = seen[(nj - j0) * bw + (ni - i0)];
        if (s || luma[nj * width + ni] <= threshold) continue;
        s = 1;
        stack.emplace_back(ni, nj);
      }
    }
  }
  blob.found = true;
  blob.x = sx / sum;
  blob.y = sy / sum;
  return blob;
}

// A capture rendered once per test run and shared by the tests that only read it.
struct SharedCapture {
  TempDir dir;
  ilme::synth::CaptureOptions options;
  ilme::synth::CaptureSummary summary;
  ilme::Clip truth;
  std::vector<std::vector<std::uint8_t>> frames;
};

const SharedCapture& capture640() {
  static std::unique_ptr<SharedCapture> shared;
  if (!shared) {
    shared = std::make_unique<SharedCapture>();
    shared->options.seed = 5;
    shared->options.duration_s = 4.0;
    shared->options.width = 640;
    shared->options.height = 360;
    shared->summary = ilme::synth::generateCapture(shared->options, shared->dir / "capture");
    shared->truth = ilme::readTracksCsv(shared->dir / "capture" / "truth" / "markers.csv");
    shared->frames =
        decodeLuma(shared->dir / "capture" / "capture.mp4", shared->dir.path(), 640, 360);
  }
  return *shared;
}

struct CentreCheck {
  std::int64_t found = 0;
  std::int64_t hidden = 0;
  double worst_px = 0.0;
  double mean_px = 0.0;
};

CentreCheck checkCentres(const ilme::Clip& truth,
                         const std::vector<std::vector<std::uint8_t>>& frames, int width,
                         int height) {
  REQUIRE(frames.size() == truth.size());
  const auto markers = ilme::trackMarkers(truth.channels());
  CentreCheck check;
  double total = 0.0;
  for (std::size_t f = 0; f < truth.size(); ++f) {
    const ilme::Frame& frame = truth[f];
    for (std::size_t m = 0; m < markers.size(); ++m) {
      const double x = frame.values[3 * m];
      const double y = frame.values[3 * m + 1];
      const double area = frame.values[3 * m + 2];
      if (frame.states[3 * m] == ilme::ValueState::hidden) {
        ++check.hidden;
        continue;
      }
      REQUIRE(frame.states[3 * m] == ilme::ValueState::observed);
      const int reach = static_cast<int>(std::ceil(std::sqrt(area / 3.14159) * 1.5)) + 6;
      const Blob blob = blobAt(frames[f], width, height, x, y, reach);
      INFO("frame " << f << " marker " << markers[m] << " truth " << x << "," << y);
      REQUIRE(blob.found);
      REQUIRE(blob.peak_over_background > 100.0);
      const double error = std::hypot(blob.x - x, blob.y - y);
      CHECK(error < 0.5);
      check.worst_px = std::max(check.worst_px, error);
      total += error;
      ++check.found;
    }
  }
  check.mean_px = total / static_cast<double>(std::max<std::int64_t>(1, check.found));
  return check;
}

std::vector<double> probeFrameTimes(const fs::path& video) {
  std::istringstream lines(
      run("ffprobe -v error -select_streams v:0 -show_entries "
          "frame=pts_time -of csv=p=0 " +
          quoted(video)));
  std::vector<double> times;
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty()) times.push_back(std::stod(line));
  }
  return times;
}

}  // namespace

TEST_CASE("every truth marker lies within half a pixel of its blob's centre in the decoded video") {
  const SharedCapture& c = capture640();
  const CentreCheck check = checkCentres(c.truth, c.frames, 640, 360);
  INFO("worst " << check.worst_px << " px, mean " << check.mean_px << " px over " << check.found);
  CHECK(check.found > 12 * 100);
  CHECK(check.worst_px < 0.5);
}

TEST_CASE("hidden markers leave no blob where the truth says they are") {
  const SharedCapture& c = capture640();
  const auto markers = ilme::trackMarkers(c.truth.channels());
  std::int64_t hidden = 0;
  for (std::size_t f = 0; f < c.truth.size(); ++f) {
    const ilme::Frame& frame = c.truth[f];
    for (std::size_t m = 0; m < markers.size(); ++m) {
      if (frame.states[3 * m] != ilme::ValueState::hidden) continue;
      ++hidden;
      CHECK(markers[m] == "lip_lower");
      CHECK(frame.values[3 * m + 2] == 0.0);
      const Blob blob =
          blobAt(c.frames[f], 640, 360, frame.values[3 * m], frame.values[3 * m + 1], 10);
      INFO("frame " << f);
      CHECK(blob.peak_over_background < 40.0);
    }
  }
  // The script tucks the lower lip from 3.3 to 3.5 s: six frames at 30 fps.
  CHECK(hidden >= 5);
  CHECK(c.summary.hidden_observations == hidden);
}

TEST_CASE("the capture folder holds the video, the sensor log and the truth files") {
  const SharedCapture& c = capture640();
  const fs::path folder = c.dir / "capture";
  for (const char* name : {"capture.mp4", "sensors.csv", "truth/markers.csv", "truth/head.csv",
                           "truth/head_frames.csv", "truth/capture.json"}) {
    INFO(name);
    CHECK(fs::is_regular_file(folder / name));
  }
  const std::string json = ilme::test::readText(folder / "truth" / "capture.json");
  CHECK(json.find("\"neutral\": {\"time_s\": 1.25") != std::string::npos);
  CHECK(json.find("\"min\": {\"time_s\": 1.95") != std::string::npos);
  CHECK(json.find("\"max\": {\"time_s\": 2.6") != std::string::npos);
  CHECK(json.find("\"taps_s\": [0.3, 0.6, 0.9]") != std::string::npos);
  CHECK(json.find("\"lead_ms\": 500") != std::string::npos);
  // No temporary files left beside the results.
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    CHECK(entry.path().filename().string().find(".tmp") == std::string::npos);
  }
  CHECK(c.truth.size() == 120);
  const std::string head_frames = ilme::test::readText(folder / "truth" / "head_frames.csv");
  CHECK(head_frames.rfind("time_ms,yaw_deg,pitch_deg,roll_deg,qw,qx,qy,qz\n", 0) == 0);
  CHECK(std::count(head_frames.begin(), head_frames.end(), '\n') == 121);
}

TEST_CASE("frame times in the truth are the video's presentation times") {
  const SharedCapture& c = capture640();
  const auto probed = probeFrameTimes(c.dir / "capture" / "capture.mp4");
  REQUIRE(probed.size() == c.truth.size());
  for (std::size_t f = 0; f < probed.size(); ++f) {
    CHECK(std::llround(probed[f] * 1000.0) == c.truth[f].time_ms);
  }
  // Constant rate: every interval is 33 or 34 ms.
  for (std::size_t f = 1; f < probed.size(); ++f) {
    const double interval = (probed[f] - probed[f - 1]) * 1000.0;
    CHECK(std::abs(interval - 1000.0 / 30.0) < 1.0);
  }
}

TEST_CASE(
    "the sync taps are clicks in the audio and spikes in the accelerometer at the stated times") {
  const SharedCapture& c = capture640();
  const fs::path folder = c.dir / "capture";
  const fs::path raw = c.dir / "audio.f32";
  run("ffmpeg -v error -y -i " + quoted(folder / "capture.mp4") +
      " -map 0:a:0 -f f32le -ac 1 -ar 48000 " + quoted(raw));
  const std::string bytes = ilme::test::readText(raw);
  std::vector<float> pcm(bytes.size() / sizeof(float));
  std::memcpy(pcm.data(), bytes.data(), pcm.size() * sizeof(float));
  REQUIRE(pcm.size() > 48000 * 3);
  const auto sensors = ilme::sensors::readGenericCsv(folder / "sensors.csv", {});
  for (double tap : c.summary.tap_times_s) {
    INFO("tap at " << tap << " s");
    // Audio: the loudest sample within 20 ms of the tap is within 2 ms of it.
    const auto t = static_cast<std::ptrdiff_t>(std::lround(tap * 48000.0));
    std::ptrdiff_t loudest = t - 960;
    for (std::ptrdiff_t i = t - 960; i < t + 960; ++i) {
      if (std::abs(pcm[i]) > std::abs(pcm[loudest])) loudest = i;
    }
    CHECK(std::abs(pcm[loudest]) > 0.4);
    CHECK(std::abs(loudest - t) < 96);
    // Sensors: the log's clock runs 500 ms ahead of the video.
    double peak = 0.0, peak_time_s = 0.0;
    for (const auto& s : sensors.samples) {
      const double video_s = s.time_us / 1e6 - 0.5;
      if (std::abs(video_s - tap) > 0.1 || !s.has_accel) continue;
      const double deviation = std::abs(glm::length(s.accel_m_per_s2) - 9.80665);
      if (deviation > peak) {
        peak = deviation;
        peak_time_s = video_s;
      }
    }
    CHECK(peak > 5.0);
    CHECK(std::abs(peak_time_s - tap) < 0.03);
  }
}

TEST_CASE("the same seed gives byte-identical files and another seed a different capture") {
  TempDir dir;
  ilme::synth::CaptureOptions options;
  options.seed = 11;
  options.duration_s = 1.5;
  options.width = 320;
  options.height = 180;
  options.b_frames = 2;
  ilme::synth::generateCapture(options, dir / "a");
  ilme::synth::generateCapture(options, dir / "b");
  options.seed = 12;
  ilme::synth::generateCapture(options, dir / "c");
  for (const char* name : {"capture.mp4", "sensors.csv", "truth/markers.csv", "truth/head.csv",
                           "truth/head_frames.csv", "truth/capture.json"}) {
    INFO(name);
    const std::string a = ilme::test::readText(dir / "a" / name);
    CHECK(!a.empty());
    CHECK(a == ilme::test::readText(dir / "b" / name));
  }
  CHECK(ilme::test::readText(dir / "a" / "truth/markers.csv") !=
        ilme::test::readText(dir / "c" / "truth/markers.csv"));
  CHECK(ilme::test::readText(dir / "a" / "capture.mp4") !=
        ilme::test::readText(dir / "c" / "capture.mp4"));
}

TEST_CASE("a variable frame rate capture has jittered intervals that the truth times follow") {
  TempDir dir;
  ilme::synth::CaptureOptions options;
  options.seed = 3;
  options.duration_s = 3.0;
  options.width = 320;
  options.height = 180;
  options.vfr = true;
  options.audio = false;
  options.sensors = false;
  ilme::synth::generateCapture(options, dir / "vfr");
  const auto truth = ilme::readTracksCsv(dir / "vfr" / "truth" / "markers.csv");
  const auto probed = probeFrameTimes(dir / "vfr" / "capture.mp4");
  REQUIRE(probed.size() == truth.size());
  std::map<std::int64_t, int> intervals;
  for (std::size_t f = 0; f < probed.size(); ++f) {
    CHECK(std::llround(probed[f] * 1000.0) == truth[f].time_ms);
    if (f > 0) ++intervals[truth[f].time_ms - truth[f - 1].time_ms];
  }
  CHECK(intervals.size() > 10);           // many different intervals
  CHECK(intervals.begin()->first < 30);   // some shorter than 1/30 s
  CHECK(intervals.rbegin()->first > 37);  // some longer
  CHECK(!fs::exists(dir / "vfr" / "sensors.csv"));
  const std::string streams = run("ffprobe -v error -show_entries stream=codec_type -of csv=p=0 " +
                                  quoted(dir / "vfr" / "capture.mp4"));
  CHECK(streams == "video\n");
}

TEST_CASE(
    "a portrait capture is tagged with its rotation and its truth is in the displayed image") {
  TempDir dir;
  ilme::synth::CaptureOptions options;
  options.seed = 9;
  options.duration_s = 1.2;
  options.width = 1280;
  options.height = 720;
  options.rotation_deg = 90;
  options.sensors = false;
  const auto summary = ilme::synth::generateCapture(options, dir / "portrait");
  CHECK(summary.displayed_width == 720);
  CHECK(summary.displayed_height == 1280);
  const fs::path video = dir / "portrait" / "capture.mp4";
  const std::string probe =
      run("ffprobe -v error -select_streams v:0 -show_entries "
          "stream=codec_name,pix_fmt,width,height:stream_side_data=rotation -of default=nw=1 " +
          quoted(video));
  CHECK(probe.find("codec_name=h264") != std::string::npos);
  CHECK(probe.find("pix_fmt=yuv420p") != std::string::npos);
  CHECK(probe.find("width=1280") != std::string::npos);
  CHECK(probe.find("height=720") != std::string::npos);
  // FFmpeg reports the display matrix's counter-clockwise angle: -90 for a clockwise quarter turn.
  CHECK(probe.find("rotation=-90") != std::string::npos);
  const auto truth = ilme::readTracksCsv(dir / "portrait" / "truth" / "markers.csv");
  const auto frames = decodeLuma(video, dir.path(), 720, 1280);
  const CentreCheck check = checkCentres(truth, frames, 720, 1280);
  INFO("worst " << check.worst_px << " px, mean " << check.mean_px << " px");
  CHECK(check.found == 12 * static_cast<std::int64_t>(truth.size()));
  // The face is upright in the displayed image: brows above the chin.
  const auto& first = truth[0];
  const auto layout = ilme::trackMarkers(truth.channels());
  const auto index = [&](const char* id) {
    return static_cast<std::size_t>(std::find(layout.begin(), layout.end(), id) - layout.begin());
  };
  CHECK(first.values[3 * index("brow_left_a") + 1] < first.values[3 * index("chin") + 1]);
  CHECK(first.values[3 * index("brow_right_a")] < first.values[3 * index("brow_left_a")]);
}

TEST_CASE("invalid capture options are refused with the rule they break") {
  ilme::synth::CaptureOptions options;
  options.width = 641;
  CHECK_FALSE(options.validate().isOk());
  options.width = 640;
  options.rotation_deg = 45;
  CHECK(options.validate().message().find("rotation") != std::string::npos);
  options.rotation_deg = 0;
  options.fps = 0.0;
  CHECK_FALSE(options.validate().isOk());
  options.fps = 30.0;
  CHECK(options.validate().isOk());
  TempDir dir;
  options.duration_s = 0.1;
  CHECK_THROWS_AS(ilme::synth::generateCapture(options, dir / "x"), ilme::InputError);
  CHECK(!fs::exists(dir / "x" / "capture.mp4"));
}

TEST_CASE("a cancelled capture leaves no video behind") {
  TempDir dir;
  ilme::synth::CaptureOptions options;
  options.duration_s = 2.0;
  options.width = 320;
  options.height = 180;
  std::atomic<bool> cancel{false};
  ilme::Progress progress;
  progress.cancel = &cancel;
  progress.on_progress = [&](std::int64_t done, std::int64_t, const std::string&) {
    if (done == 10) cancel = true;
  };
  CHECK_THROWS_AS(ilme::synth::generateCapture(options, dir / "c", progress), ilme::CancelledError);
  std::int64_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir / "c")) {
    if (entry.is_regular_file()) ++files;
  }
  CHECK(files == 0);
}

TEST_CASE("ilme synth writes a capture and refuses bad options with exit code 2") {
  TempDir dir;
  const std::string ilme = std::string("'") + ILME_BINARY + "'";
  CHECK(std::system((ilme + " synth --duration 1 >/dev/null 2>&1").c_str()) != 0);
  const int usage = std::system(
      (ilme + " synth -o " + quoted(dir / "x") + " --rotation 45 >/dev/null 2>&1").c_str());
  CHECK(WEXITSTATUS(usage) == 2);
  const int ok = std::system((ilme + " synth -o " + quoted(dir / "ok") +
                              " --duration 0.6 --size 320x180 --seed 4 --vfr --no-audio "
                              ">/dev/null 2>&1")
                                 .c_str());
  CHECK(WEXITSTATUS(ok) == 0);
  CHECK(fs::is_regular_file(dir / "ok" / "capture.mp4"));
  CHECK(fs::is_regular_file(dir / "ok" / "truth" / "markers.csv"));
  const std::string json = ilme::test::readText(dir / "ok" / "truth" / "capture.json");
  CHECK(json.find("\"seed\": 4") != std::string::npos);
  CHECK(json.find("\"vfr\": true") != std::string::npos);
}
