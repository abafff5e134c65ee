// A shoot's further clips (the project's `clips`): processed with the project's calibration and
// rig, each into its own folder, with no user action; bad clips refused up front or reported.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>

#include "ilme/animation/animation_file.hpp"
#include "ilme/markers/calibrate_video.hpp"
#include "ilme/model/clip_csv.hpp"
#include "ilme/pipeline/process.hpp"
#include "ilme/synth/capture.hpp"
#include "test_support.hpp"
#include "truth_bones.hpp"

using namespace ilme;
namespace fs = std::filesystem;

namespace {

synth::CaptureOptions smallCapture(std::uint64_t seed, double duration_s) {
  synth::CaptureOptions capture;
  capture.seed = seed;
  capture.duration_s = duration_s;
  capture.width = 640;
  capture.height = 360;
  return capture;
}

// Two recordings of one actor: the first calibrated, the second a further clip.
struct Shoot {
  test::TempDir dir;
  markers::Calibration calibration;
  pipeline::Project project;
};

const Shoot& shoot() {
  static const std::unique_ptr<Shoot> cached = [] {
    auto s = std::make_unique<Shoot>();
    const synth::CaptureOptions first = smallCapture(11, 5.0);
    const synth::CaptureSummary made = synth::generateCapture(first, s->dir / "line_one");
    synth::generateCapture(smallCapture(12, 5.0), s->dir / "line_two");

    markers::CalibrateVideoOptions calibrate;
    calibrate.layout = synth::captureLayout(first);
    for (const auto& pose : made.calibration) {
      const std::string name = pose.name;
      calibrate.times_ms[name == "neutral" ? 0
                         : name == "min"   ? 1
                                           : 2] =
          static_cast<std::int64_t>(std::llround(pose.time_s * 1000.0));
    }
    s->calibration = markers::calibrateVideo(s->dir / "line_one" / "capture.mp4", calibrate);
    markers::writeCalibration(s->calibration, s->dir / "calibration.json");

    pipeline::Project& p = s->project;
    p.file = s->dir / "shoot.json";
    p.name = "line_one";
    p.sources.video = s->dir / "line_one" / "capture.mp4";
    p.sources.sensors = {s->dir / "line_one" / "sensors.csv"};
    p.calibration = s->dir / "calibration.json";
    p.head.offset_ms = first.sensor_lead_ms;
    pipeline::ProjectClip two;
    two.name = "line_two";
    two.sources.video = s->dir / "line_two" / "capture.mp4";
    two.sources.sensors = {s->dir / "line_two" / "sensors.csv"};
    two.inline_cuts.takes = {{"words", 3300, 4900}};
    p.clips.push_back(two);
    return s;
  }();
  return *cached;
}

}  // namespace

TEST_CASE(
    "a project's further clip is processed with its calibration and rig into its own folder") {
  const Shoot& s = shoot();
  pipeline::Project project = s.project;
  project.output_dir = s.dir / "out";
  const pipeline::ProcessSummary summary = pipeline::processProject(project);
  REQUIRE(summary.clips.size() == 1);
  const pipeline::ProcessSummary& two = summary.clips[0];
  REQUIRE(two.error.empty());
  CHECK(two.clip == "line_two");
  CHECK(two.animation_file == s.dir / "out" / "clips" / "line_two" / "line_two.ilmeanim");
  CHECK(fs::exists(s.dir / "out" / "clips" / "line_two" / "tracks.csv"));
  CHECK(fs::exists(s.dir / "out" / "clips" / "line_two" / "takes" / "words.wav"));
  CHECK(fs::exists(s.dir / "out" / "line_one.ilmeanim"));  // the project's own video as before

  const runtime::Animation animation = animation::readAnimationFile(two.animation_file);
  REQUIRE(animation.takes.size() == 1);
  CHECK(animation.takes[0].name == "words");
  const Clip bones = animation::takeToClip(animation, animation.takes[0]);
  const Clip expected = test::truthBonesAt(s.dir / "line_two", s.calibration, bones);
  const test::Following f = test::channelsFollowing(bones, expected, 0.95);
  CAPTURE(f.followed, f.moving);
  CHECK(f.moving >= 8);
  CHECK(f.followed == f.moving);
}

TEST_CASE("a further clip that fails is reported, and the other clips are still written") {
  const Shoot& s = shoot();
  pipeline::Project project = s.project;
  project.output_dir = s.dir / "out-bad";
  pipeline::ProjectClip broken = project.clips[0];
  broken.name = "broken_log";
  broken.sources.sensors = {s.dir / "broken.csv"};
  test::writeText(s.dir / "broken.csv", "when,what\n1,2\n");
  project.clips.insert(project.clips.begin(), broken);

  const pipeline::ProcessSummary summary = pipeline::processProject(project);
  REQUIRE(summary.clips.size() == 2);
  CHECK(summary.failedClips() == 1);
  CHECK_THAT(summary.clips[0].error, Catch::Contains("broken.csv"));
  CHECK_FALSE(fs::exists(s.dir / "out-bad" / "clips" / "broken_log"));
  CHECK(summary.clips[1].error.empty());
  CHECK(fs::exists(s.dir / "out-bad" / "clips" / "line_two" / "line_two.ilmeanim"));

  // The command prints every clip's lines and exits 1, naming how many failed.
  pipeline::saveProject(project, s.dir / "bad.json");
  const test::CommandRun run =
      test::runCommand(std::string(ILME_BINARY) + " process " + (s.dir / "bad.json").string() +
                       " -o " + (s.dir / "out-cli").string());
  CHECK(run.exit_code == 1);
  CHECK_THAT(run.output, Catch::Contains("clip broken_log:") &&
                             Catch::Contains("1 of 2 further clips failed") &&
                             Catch::Contains("clip line_two:"));
  CHECK(fs::exists(s.dir / "out-cli" / "clips" / "line_two" / "line_two.ilmeanim"));
}

TEST_CASE("a further clip of another video size is refused before any work, nothing written") {
  const Shoot& s = shoot();
  synth::CaptureOptions small = smallCapture(13, 1.0);
  small.width = 320;
  small.height = 180;
  small.sensors = false;
  synth::generateCapture(small, s.dir / "small");
  pipeline::Project project = s.project;
  project.output_dir = s.dir / "out-refused";
  pipeline::ProjectClip other;
  other.name = "small";
  other.sources.video = s.dir / "small" / "capture.mp4";
  project.clips.push_back(other);
  CHECK_THROWS_WITH(pipeline::processProject(project),
                    Catch::Contains("small") && Catch::Contains("calibration.json"));
  CHECK_FALSE(fs::exists(s.dir / "out-refused"));
}

TEST_CASE("a project's tracker settings reach the tracker of every clip") {
  const Shoot& s = shoot();
  pipeline::Project project = s.project;
  project.output_dir = s.dir / "out-default";
  const pipeline::ProcessSummary defaults = pipeline::processProject(project);
  REQUIRE(defaults.clips.size() == 1);
  CHECK(defaults.tracking.rejected_brightness > 0);
  CHECK(defaults.clips[0].tracking.rejected_brightness > 0);

  project.tracking = {{"min_luma_ratio", 0.0}, {"min_peak_ratio", 0.0}};  // brightness tests off
  project.output_dir = s.dir / "out-tuned";
  const pipeline::ProcessSummary tuned = pipeline::processProject(project);
  REQUIRE(tuned.clips.size() == 1);
  CHECK(tuned.tracking.rejected_brightness == 0);
  CHECK(tuned.clips[0].tracking.rejected_brightness == 0);
}

TEST_CASE("a clip's corrections file is honoured by process, and a bad one refused before work") {
  const Shoot& s = shoot();
  pipeline::Project project = s.project;
  project.clips.clear();
  project.output_dir = s.dir / "out-corrected";
  test::writeText(s.dir / "corrections.csv",
                  "frame,marker,x,y,state\n30,lip_lower,321.5,250.25,found\n31,chin,,,hidden\n");
  project.sources.corrections = s.dir / "corrections.csv";
  const pipeline::ProcessSummary summary = pipeline::processProject(project);
  REQUIRE(summary.corrections);
  CHECK(summary.corrections->applied == 2);
  CHECK_THAT(summary.lines()[0], Catch::StartsWith("corrections: 2 corrections applied"));
  const Clip tracks = readTracksCsv(s.dir / "out-corrected" / "tracks.csv");
  const std::size_t x = tracks.channels().index("lip_lower.x");
  CHECK(tracks[30].values[x] == 321.5);
  CHECK(tracks[30].values[x + 1] == 250.25);
  CHECK(tracks[31].states[tracks.channels().index("chin.x")] == ValueState::interpolated);

  // The project file keeps it (relative to the project), and a bad file stops the run up front.
  pipeline::saveProject(project, s.dir / "corrected.json");
  CHECK(pipeline::loadProject(s.dir / "corrected.json").sources.corrections ==
        fs::absolute(s.dir / "corrections.csv"));
  test::writeText(s.dir / "corrections.csv", "frame,marker,x,y,state\n99999,chin,1,2,found\n");
  project.output_dir = s.dir / "out-bad-corrections";
  CHECK_THROWS_WITH(pipeline::processProject(project),
                    Catch::Contains("corrections.csv:2") && Catch::Contains("beyond the video"));
  CHECK_FALSE(fs::exists(s.dir / "out-bad-corrections"));
}
