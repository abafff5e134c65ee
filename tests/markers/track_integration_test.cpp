// End to end through the `ilme` binary: a short synthetic capture (teeth, a tucked lower lip,
// glints, helmet wobble) calibrated and tracked, scored against its truth.
#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <string>

#include "ilme/markers/calibration.hpp"
#include "ilme/model/clip_csv.hpp"
#include "test_support.hpp"

using namespace ilme;

namespace {

int run(const std::string& command, std::string* output = nullptr) {
  const test::CommandRun result = test::runCommand(std::string(ILME_BINARY) + " " + command);
  if (output) *output = result.output;
  return result.exit_code;
}

std::string calibrationTimes(const std::filesystem::path& capture_json) {
  QFile file(QString::fromStdString(capture_json.string()));
  REQUIRE(file.open(QIODevice::ReadOnly));
  const QJsonObject cal =
      QJsonDocument::fromJson(file.readAll()).object()["calibration"].toObject();
  std::string args;
  for (const char* name : {"neutral", "min", "max"}) {
    const double t = cal[name].toObject()["frame_time_ms"].toDouble() / 1000.0;
    args += std::string(" --") + name + " " + std::to_string(t);
  }
  return args;
}

}  // namespace

TEST_CASE("a synthetic capture is calibrated and tracked with every marker keeping its name") {
  test::TempDir dir;
  const std::string capture = (dir / "capture").string();
  std::string out;
  REQUIRE(
      run("synth -o " + capture + " --seed 5 --duration 8 --size 640x360 --no-audio --no-sensors",
          &out) == 0);
  const std::string video = capture + "/capture.mp4";
  const std::string times = calibrationTimes(dir / "capture/truth/capture.json");

  INFO(out);
  REQUIRE(run("calibrate " + video + times + " -o " + (dir / "calibration.json").string(), &out) ==
          0);
  const markers::Calibration calibration = markers::readCalibration(dir / "calibration.json");
  CHECK(calibration.video_width == 640);
  CHECK(std::abs(calibration.image_from_face.rotationDeg()) < 5.0);

  REQUIRE(run("track " + video + " --calibration " + (dir / "calibration.json").string() +
                  " --no-gap-fill -o " + (dir / "tracks.csv").string(),
              &out) == 0);
  CHECK_THAT(out, Catch::Contains("frames") && Catch::Contains("lip_lower"));
  const Clip tracks = readTracksCsv(dir / "tracks.csv");
  const Clip truth = readTracksCsv(dir / "capture/truth/markers.csv");
  REQUIRE(tracks.size() == truth.size());
  REQUIRE(trackMarkers(tracks.channels()) == trackMarkers(truth.channels()));
  std::int64_t found = 0, wrong = 0, visible = 0, lost_visible = 0;
  for (std::size_t f = 0; f < tracks.size(); ++f) {
    for (std::size_t c = 0; c < tracks.channelCount(); c += 3) {
      const bool is_visible = truth[f].states[c] == ValueState::observed;
      visible += is_visible ? 1 : 0;
      if (tracks[f].states[c] == ValueState::observed) {
        ++found;
        const double d = std::hypot(tracks[f].values[c] - truth[f].values[c],
                                    tracks[f].values[c + 1] - truth[f].values[c + 1]);
        if (!is_visible || d > 3.0) ++wrong;
      } else if (is_visible) {
        ++lost_visible;
      }
    }
  }
  INFO("found " << found << " wrong " << wrong << " lost of visible " << lost_visible << "/"
                << visible);
  CHECK(wrong <= found / 500);          // under 0.2 % wrong
  CHECK(lost_visible <= visible / 50);  // under 2 % of visible frames lost

  // With gap filling (the default) nothing is left lost.
  REQUIRE(run("track " + video + " --calibration " + (dir / "calibration.json").string() + " -o " +
                  (dir / "filled.csv").string(),
              &out) == 0);
  const Clip filled = readTracksCsv(dir / "filled.csv");
  for (const Frame& frame : filled.frames()) {
    for (ValueState s : frame.states) CHECK(s != ValueState::lost);
  }
}

TEST_CASE(
    "calibrate refuses an expression time beyond the end of the video, and track a "
    "calibration from another video size") {
  test::TempDir dir;
  const std::string capture = (dir / "c").string();
  REQUIRE(run("synth -o " + capture +
              " --seed 2 --duration 3 --size 640x360 --no-audio --no-sensors") == 0);
  const std::string video = capture + "/capture.mp4";
  std::string out;
  CHECK(run("calibrate " + video + " --neutral 1.25 --min 1.95 --max 30 -o " +
                (dir / "c.json").string(),
            &out) == 1);
  CHECK_THAT(out, Catch::Contains("--max 30.00 s is beyond the end"));
  CHECK_FALSE(std::filesystem::exists(dir / "c.json"));

  REQUIRE(run("calibrate " + video + calibrationTimes(dir / "c/truth/capture.json") + " -o " +
                  (dir / "c.json").string(),
              &out) == 0);
  const std::string other = (dir / "big").string();
  REQUIRE(run("synth -o " + other +
              " --seed 2 --duration 1 --size 800x448 --no-audio --no-sensors") == 0);
  CHECK(run("track " + other + "/capture.mp4 --calibration " + (dir / "c.json").string() + " -o " +
                (dir / "t.csv").string(),
            &out) == 1);
  CHECK_THAT(out, Catch::Contains("640x360") && Catch::Contains("800x448"));
  CHECK(run("calibrate " + video + " --min 1 --max 2 -o x.json", &out) == 2);
  CHECK_THAT(out, Catch::Contains("--neutral"));
}

TEST_CASE("ilme track --corrections honours each correction and changes nothing far from it") {
  test::TempDir dir;
  const std::string capture = (dir / "c").string();
  REQUIRE(run("synth -o " + capture +
              " --seed 3 --duration 4 --size 640x360 --no-audio --no-sensors") == 0);
  const std::string video = capture + "/capture.mp4";
  const std::string calibration = (dir / "c.json").string();
  std::string out;
  REQUIRE(run("calibrate " + video + calibrationTimes(dir / "c/truth/capture.json") + " -o " +
                  calibration,
              &out) == 0);
  REQUIRE(run("track " + video + " --calibration " + calibration + " --no-gap-fill -o " +
                  (dir / "plain.csv").string(),
              &out) == 0);
  const Clip truth = readTracksCsv(dir / "c/truth/markers.csv");
  const std::size_t lx = *truth.channels().find("lip_lower.x");
  const std::size_t cx = *truth.channels().find("chin.x");
  REQUIRE(truth[40].states[lx] == ValueState::observed);
  // The lower lip 2 px right of its true place on frame 40 (a deliberate, visible change), the
  // chin hidden on frame 60.
  const double x40 = truth[40].values[lx] + 2.0, y40 = truth[40].values[lx + 1];
  test::writeText(dir / "corrections.csv", "frame,marker,x,y,state\n40,lip_lower," +
                                               std::to_string(x40) + "," + std::to_string(y40) +
                                               ",found\n60,chin,,,hidden\n");
  REQUIRE(run("track " + video + " --calibration " + calibration + " --no-gap-fill --corrections " +
                  (dir / "corrections.csv").string() + " -o " + (dir / "fixed.csv").string(),
              &out) == 0);
  CHECK_THAT(out, Catch::Contains("corrections: 2 corrections applied"));
  const Clip plain = readTracksCsv(dir / "plain.csv");
  const Clip fixed = readTracksCsv(dir / "fixed.csv");
  REQUIRE(fixed.size() == plain.size());
  CHECK(fixed[40].values[lx] == Approx(x40).margin(1e-3));
  CHECK(fixed[40].values[lx + 1] == Approx(y40).margin(1e-3));
  CHECK(fixed[60].states[cx] == ValueState::lost);
  // The re-track rejoins within a few frames: a second away, every value is as before.
  for (std::size_t f = 0; f < plain.size(); ++f) {
    if (f > 10 && f < 100) continue;
    INFO("frame " << f);
    CHECK(fixed[f].values == plain[f].values);
  }

  // A corrections file naming a marker the layout does not have: exit 1, the file and its line
  // named, nothing written.
  test::writeText(dir / "bad.csv", "frame,marker,x,y,state\n40,nose_tip,1,2,found\n");
  CHECK(run("track " + video + " --calibration " + calibration + " --corrections " +
                (dir / "bad.csv").string() + " -o " + (dir / "bad-tracks.csv").string(),
            &out) == 1);
  CHECK_THAT(out, Catch::Contains("bad.csv:2") && Catch::Contains("nose_tip"));
  CHECK_FALSE(std::filesystem::exists(dir / "bad-tracks.csv"));
}
