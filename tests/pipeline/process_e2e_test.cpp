// End to end on a synthetic capture: calibrate, track, head, process; the animation's bone curves
// must follow the curves the same rig gives on the capture's truth.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>

#include "ilme/animation/animation_file.hpp"
#include "ilme/markers/calibrate_video.hpp"
#include "ilme/media/audio_track.hpp"
#include "ilme/model/assets.hpp"
#include "ilme/model/clip_csv.hpp"
#include "ilme/pipeline/process.hpp"
#include "ilme/rig/mapping.hpp"
#include "ilme/rig/rig_profile.hpp"
#include "ilme/sensors/head_csv.hpp"
#include "ilme/synth/capture.hpp"
#include "test_support.hpp"

using namespace ilme;
namespace fs = std::filesystem;

namespace {

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= n;
  mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

double spread(const std::vector<double>& v) {
  double mean = 0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / static_cast<double>(v.size()));
}

std::vector<double> channel(const Clip& clip, const std::string& name) {
  const std::size_t c = clip.channels().index(name);
  std::vector<double> out;
  for (const Frame& f : clip.frames()) out.push_back(f.values[c]);
  return out;
}

// The truth's value of every channel of `actual` at its times.
Clip resampleAt(const Clip& expected, const Clip& actual) {
  Clip out(actual.channels());
  for (const Frame& f : actual.frames()) {
    const Frame at = *expected.valueAt(f.time_ms);
    Frame g(f.time_ms, actual.channelCount());
    for (std::size_t c = 0; c < actual.channelCount(); ++c) {
      g.set(c, at.values[expected.channels().index(actual.channels().name(c))]);
    }
    out.append(g);
  }
  return out;
}

struct Run {
  test::TempDir dir;
  markers::Calibration calibration;
  pipeline::ProcessSummary summary;
  Clip take_bones;     // the processed take, video time base
  Clip expected;       // the rig on the truth, at the take's times
};

const Run& run() {
  static const std::unique_ptr<Run> cached = [] {
    auto r = std::make_unique<Run>();
    synth::CaptureOptions capture;
    capture.seed = 11;
    capture.duration_s = 10.0;
    capture.width = 640;
    capture.height = 360;
    capture.fps = 30;
    const fs::path capture_dir = r->dir / "capture";
    const synth::CaptureSummary made = synth::generateCapture(capture, capture_dir);

    markers::CalibrateVideoOptions calibrate;
    calibrate.layout = synth::captureLayout(capture);
    for (const auto& pose : made.calibration) {
      const auto ms = static_cast<std::int64_t>(std::llround(pose.time_s * 1000.0));
      calibrate.times_ms[std::string(pose.name) == "neutral" ? 0
                         : std::string(pose.name) == "min"   ? 1
                                                             : 2] = ms;
    }
    r->calibration = markers::calibrateVideo(capture_dir / "capture.mp4", calibrate);
    markers::writeCalibration(r->calibration, r->dir / "calibration.json");

    pipeline::Project project;
    project.file = r->dir / "p.json";
    project.name = "e2e";
    project.sources.video = capture_dir / "capture.mp4";
    project.sources.sensors = {capture_dir / "sensors.csv"};
    project.calibration = r->dir / "calibration.json";
    project.inline_cuts.takes = {{"speech", 4000, 9900}};
    project.head.offset_ms = capture.sensor_lead_ms;
    project.output_dir = r->dir / "out";
    r->summary = pipeline::processProject(project);

    const runtime::Animation animation = animation::readAnimationFile(r->summary.animation_file);
    r->take_bones = animation::takeToClip(animation, animation.takes.at(0));

    // The same normalization and rig on the truth (hidden markers at their true place).
    Clip truth = readTracksCsv(capture_dir / "truth" / "markers.csv");
    for (std::size_t i = 0; i < truth.size(); ++i) {
      for (auto& s : truth.frameAt(i).states) s = ValueState::observed;
    }
    truth.addFilter(std::make_shared<filters::FaceNormalizeFilter>(
        pipeline::normalizeOptionsFor(r->calibration)));
    const Clip face = truth.filter();
    const Clip head = sensors::readHeadCsv(capture_dir / "truth" / "head_frames.csv");
    const rig::RigProfile rig = rig::readRigProfile(assetPath("rigs/default.json"));
    const rig::RigMapping expected = rig::mapToBones(rig, face, &head);
    r->expected = resampleAt(expected.bones, r->take_bones);
    return r;
  }();
  return *cached;
}

}  // namespace

TEST_CASE("process turns a synthetic capture into bone curves that follow the truth's") {
  const Run& r = run();
  REQUIRE(r.summary.takes.size() == 1);
  CHECK(r.summary.takes[0].samples > 150);
  int compared = 0;
  for (std::size_t c = 0; c < r.take_bones.channelCount(); ++c) {
    const std::string name = r.take_bones.channels().name(c);
    const auto expected = channel(r.expected, name);
    if (spread(expected) < 1e-4) continue;  // a channel the script hardly moves
    INFO("channel " << name);
    CHECK(correlation(channel(r.take_bones, name), expected) >= 0.95);
    ++compared;
  }
  CHECK(compared >= 10);
}

TEST_CASE("process never swaps the actor's left and right") {
  const Run& r = run();
  const std::pair<const char*, const char*> pairs[] = {
      {"mouth_left", "mouth_right"}, {"cheek_left", "cheek_right"},
      {"brow_left_inner", "brow_right_inner"}, {"brow_left_outer", "brow_right_outer"}};
  for (const auto& [left, right] : pairs) {
    for (const char* axis : {".tx", ".ty"}) {
      const std::string l = std::string(left) + axis, rr = std::string(right) + axis;
      if (!r.take_bones.channels().find(l) || !r.take_bones.channels().find(rr)) continue;
      const auto expected_left = channel(r.expected, l);
      const auto expected_right = channel(r.expected, rr);
      if (spread(expected_left) < 1e-4 || spread(expected_right) < 1e-4) continue;
      if (std::abs(correlation(expected_left, expected_right)) > 0.9) continue;  // symmetric motion
      INFO(l << " vs " << rr);
      const auto actual_left = channel(r.take_bones, l);
      CHECK(correlation(actual_left, expected_left) > correlation(actual_left, expected_right));
    }
  }
}

TEST_CASE("process writes each take's audio sample-exact with its animation") {
  const Run& r = run();
  const pipeline::TakeResult& take = r.summary.takes.at(0);
  REQUIRE_FALSE(take.audio.empty());
  const media::AudioTrack wav = media::AudioTrack::readWav(take.audio);
  const auto expected_frames = std::llround(take.end_ms * wav.sample_rate_hz / 1000.0) -
                               std::llround(take.start_ms * wav.sample_rate_hz / 1000.0);
  CHECK(wav.frameCount() == expected_frames);
}

TEST_CASE("process refuses a calibration from another video size and writes nothing") {
  const Run& r = run();
  markers::Calibration other = r.calibration;
  other.video_width = 1280;
  other.video_height = 720;
  markers::writeCalibration(other, r.dir / "other.json");
  pipeline::Project project;
  project.file = r.dir / "q.json";
  project.sources.video = r.dir / "capture" / "capture.mp4";
  project.calibration = r.dir / "other.json";
  project.output_dir = r.dir / "refused";
  CHECK_THROWS_WITH(pipeline::processProject(project), Catch::Contains("other.json"));
  CHECK_FALSE(fs::exists(r.dir / "refused"));
}

TEST_CASE("process refuses a rig that names a marker the layout does not have") {
  const Run& r = run();
  rig::RigProfile rig = rig::readRigProfile(assetPath("rigs/default.json"));
  rig.bones.front().source = "nose_tip";
  if (rig.bones.front().isHead()) rig.bones.front().mode = rig::BoneMode::translate;
  rig::writeRigProfile(rig, r.dir / "bad.rig.json");
  pipeline::Project project;
  project.file = r.dir / "q.json";
  project.sources.video = r.dir / "capture" / "capture.mp4";
  project.calibration = r.dir / "calibration.json";
  project.rig = r.dir / "bad.rig.json";
  project.output_dir = r.dir / "refused-rig";
  CHECK_THROWS_WITH(pipeline::processProject(project), Catch::Contains("nose_tip"));
  CHECK_FALSE(fs::exists(r.dir / "refused-rig"));
}

TEST_CASE("process refuses a take beyond the end of the video") {
  const Run& r = run();
  pipeline::Project project;
  project.file = r.dir / "q.json";
  project.sources.video = r.dir / "capture" / "capture.mp4";
  project.calibration = r.dir / "calibration.json";
  project.inline_cuts.takes = {{"late", 8000, 15000}};
  project.output_dir = r.dir / "refused-cut";
  CHECK_THROWS_WITH(pipeline::processProject(project), Catch::Contains("'late' ends at 15 s"));
  CHECK_FALSE(fs::exists(r.dir / "refused-cut"));
}
