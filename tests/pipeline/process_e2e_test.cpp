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
#include "ilme/rig/bindings.hpp"
#include "ilme/rig/mapping.hpp"
#include "ilme/rig/rig_profile.hpp"
#include "ilme/runtime/animation.hpp"
#include "ilme/sensors/head_csv.hpp"
#include "ilme/synth/capture.hpp"
#include "ilme/synth/script.hpp"
#include "test_support.hpp"
#include "truth_bones.hpp"

using namespace ilme;
namespace fs = std::filesystem;

namespace {

struct Run {
  test::TempDir dir;
  markers::Calibration calibration;
  pipeline::ProcessSummary summary;
  Clip take_bones;  // the processed take, video time base
  Clip expected;    // the rig on the truth, at the take's times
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

    r->expected = test::truthBonesAt(capture_dir, r->calibration, r->take_bones);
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
    const auto expected = test::channel(r.expected, name);
    if (test::spread(expected) < 1e-4) continue;  // a channel the script hardly moves
    INFO("channel " << name);
    CHECK(test::correlation(test::channel(r.take_bones, name), expected) >= 0.95);
    ++compared;
  }
  CHECK(compared >= 10);
}

TEST_CASE("process writes the 52 ARKit curves as morph weights whose JawOpen follows the truth") {
  const Run& r = run();
  // Read back by the runtime library, as a game would.
  runtime::Animation animation;
  REQUIRE(runtime::loadAnimation(r.summary.animation_file.string(), animation).ok());
  REQUIRE(animation.morphs == rig::arkitNames());
  const runtime::Take& take = animation.takes.at(0);
  REQUIRE(take.morph_weights.size() == 52);
  const int jaw_open = animation.findMorph("JawOpen");
  REQUIRE(jaw_open >= 0);
  // The capture's script (seed 11, 10 s) says how far the jaw was open at each sample.
  const synth::CaptureScript script(11, 10.0);
  std::vector<double> weights, truth;
  runtime::SampleCursor cursor;
  for (std::int32_t t : take.times_ms) {
    weights.push_back(runtime::sampleMorph(take, static_cast<std::size_t>(jaw_open), t, &cursor));
    truth.push_back(script.at((take.start_ms + t) / 1000.0).jaw_open);
  }
  CHECK(test::spread(truth) > 0.05);
  CHECK(test::correlation(weights, truth) >= 0.95);
  for (const std::vector<float>& curve : take.morph_weights) {
    for (float w : curve) {
      REQUIRE(w >= 0.0f);
      REQUIRE(w <= 1.0f);
    }
  }
}

TEST_CASE("process never swaps the actor's left and right") {
  const Run& r = run();
  const std::pair<const char*, const char*> pairs[] = {{"mouth_left", "mouth_right"},
                                                       {"cheek_left", "cheek_right"},
                                                       {"brow_left_inner", "brow_right_inner"},
                                                       {"brow_left_outer", "brow_right_outer"}};
  for (const auto& [left, right] : pairs) {
    for (const char* axis : {".tx", ".ty"}) {
      const std::string l = std::string(left) + axis, rr = std::string(right) + axis;
      if (!r.take_bones.channels().find(l) || !r.take_bones.channels().find(rr)) continue;
      const auto expected_left = test::channel(r.expected, l);
      const auto expected_right = test::channel(r.expected, rr);
      if (test::spread(expected_left) < 1e-4 || test::spread(expected_right) < 1e-4) continue;
      if (std::abs(test::correlation(expected_left, expected_right)) > 0.9)
        continue;  // symmetric motion
      INFO(l << " vs " << rr);
      const auto actual_left = test::channel(r.take_bones, l);
      CHECK(test::correlation(actual_left, expected_left) >
            test::correlation(actual_left, expected_right));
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
