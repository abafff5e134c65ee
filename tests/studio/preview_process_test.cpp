#include <QDoubleSpinBox>
#include <QEventLoop>
#include <QTimer>
#include <catch2/catch.hpp>
#include <filesystem>

#include "ilme/animation/animation_file.hpp"
#include "ilme/studio/control_stick_widget.hpp"
#include "ilme/studio/head_loader.hpp"
#include "ilme/studio/map_pane.hpp"
#include "ilme/studio/preview_pane.hpp"
#include "studio_fixture.hpp"

using namespace ilme;

namespace {

void runEventsFor(int ms) {
  QEventLoop loop;
  QTimer::singleShot(ms, &loop, &QEventLoop::quit);
  loop.exec();
}

}  // namespace

TEST_CASE("the preview shows the rest pose until there are tracks") {
  test::StudioCapture capture;
  studio::MainWindow window;
  REQUIRE(window.openProject(capture.project));
  const QImage rest = window.previewPane()->image();
  CHECK_FALSE(rest.isNull());  // at the view's size once shown
  window.document()->setTimeMs(capture.times_ms[2]);
  CHECK(window.previewPane()->image() == rest);
}

TEST_CASE("the preview image changes when the jaw opens") {
  test::TrackedStudio studio;
  studio::StudioDocument& doc = *studio.window.document();
  doc.setTimeMs(studio.capture.times_ms[0]);
  const QImage neutral = studio.window.previewPane()->image();
  doc.setTimeMs(studio.capture.times_ms[2]);  // the maximum expression: the mouth opens wide
  const QImage open = studio.window.previewPane()->image();
  CHECK(open != neutral);
  // With the jaw's scale at 0 the jaw stays shut: the picture changes again.
  studio::ControlStickWidget* jaw = studio.window.mapPane()->stick("jaw");
  jaw->scaleX()->setValue(0.0);
  jaw->scaleY()->setValue(0.0);
  CHECK(studio.window.previewPane()->image() != open);
}

TEST_CASE("playing the preview plays the audio, moves the cursor forward, and pausing stops it") {
  test::TrackedStudio studio;
  studio::StudioDocument& doc = *studio.window.document();
  doc.setTimeMs(1000);
  studio::PreviewPane& preview = *studio.window.previewPane();
  preview.audioJob()->wait();
  preview.play();
  CHECK(preview.isPlaying());
  runEventsFor(600);
  preview.pause();
  CHECK_FALSE(preview.isPlaying());
  const std::int64_t stopped = doc.timeMs();
  // The audio, decoded to a WAV, plays through GStreamer's wavparse (gstreamer1.0-plugins-good,
  // scripts/install-deps.sh) even with no sound server, so the cursor followed the player.
  CHECK_FALSE(preview.isSilent());
  CHECK(stopped > 1100);
  CHECK(stopped < 2500);
  runEventsFor(100);
  CHECK(doc.timeMs() == stopped);
}

TEST_CASE("a recording without audio plays silently and says so") {
  test::StudioCapture capture;
  studio::MainWindow window;
  const std::filesystem::path silent_video = capture.dir / "silent.mp4";
  REQUIRE(test::runCommand("ffmpeg -v error -i " + capture.video.string() + " -an -c:v copy " +
                           silent_video.string())
              .exit_code == 0);
  REQUIRE(window.newProjectFromVideo(silent_video));
  studio::PreviewPane& preview = *window.previewPane();
  QString said;
  QObject::connect(&preview, &studio::PreviewPane::message, [&](const QString& t) { said = t; });
  preview.play();
  CHECK(preview.isSilent());
  CHECK(said.contains("no audio"));
  runEventsFor(200);
  preview.pause();
  CHECK(window.document()->timeMs() > 0);
}

TEST_CASE("Process all takes writes the project's animation file") {
  test::TrackedStudio studio;
  REQUIRE(studio.window.saveProjectAs(studio.capture.project));
  studio.window.processAllTakes();
  REQUIRE(studio.window.processJob()->isRunning());
  studio.window.processJob()->wait();
  const std::filesystem::path out = studio.capture.dir / "project-out";
  REQUIRE(std::filesystem::exists(out / "studio_test.ilmeanim"));
  const runtime::Animation animation = animation::readAnimationFile(out / "studio_test.ilmeanim");
  REQUIRE(animation.takes.size() == 1);
  CHECK(animation.takes[0].name == "full");
  CHECK(studio.window.lastError().isEmpty());
}

TEST_CASE("cancelling Process all takes leaves the output folder as it was") {
  test::TrackedStudio studio;
  REQUIRE(studio.window.saveProjectAs(studio.capture.project));
  studio.window.processAllTakes();
  studio.window.processJob()->cancel();
  studio.window.processJob()->wait();
  CHECK_FALSE(std::filesystem::exists(studio.capture.dir / "project-out"));
  CHECK(studio.window.lastError().isEmpty());
}

TEST_CASE("once calibrated the head sensors turn the neck in the bones the preview plays") {
  test::TrackedStudio studio;
  studio.window.headLoader()->job()->wait();
  studio::StudioDocument& doc = *studio.window.document();
  REQUIRE_FALSE(doc.head().empty());
  const Clip& bones = doc.bones();
  const std::size_t qw = bones.channels().index("neck.qw");
  double smallest_qw = 1.0;
  for (const Frame& frame : bones.frames()) smallest_qw = std::min(smallest_qw, frame.values[qw]);
  CHECK(smallest_qw < 0.9999);  // turned by at least ~1.6 degrees somewhere
}

TEST_CASE("after Process all takes the takes export as glTF and BVH") {
  test::TrackedStudio studio;
  REQUIRE(studio.window.saveProjectAs(studio.capture.project));
  studio.window.processAllTakes();
  studio.window.processJob()->wait();
  REQUIRE_FALSE(studio.window.animationFile().empty());
  const std::filesystem::path glb = studio.capture.dir / "takes.glb";
  REQUIRE(studio.window.exportTakes(glb, exporter::ExportFormat::glb));
  CHECK(std::filesystem::file_size(glb) > 1000);
  CHECK(test::readText(glb).substr(0, 4) == "glTF");
  const std::filesystem::path bvh = studio.capture.dir / "full.bvh";
  REQUIRE(studio.window.exportTakes(bvh, exporter::ExportFormat::bvh, "full"));
  CHECK(test::readText(bvh).rfind("HIERARCHY", 0) == 0);
  CHECK_FALSE(studio.window.exportTakes(bvh, exporter::ExportFormat::bvh, "no such take"));
  CHECK(studio.window.lastError().contains("no such take"));
}

TEST_CASE("a project processed before opens ready to export, and another project forgets it") {
  test::TrackedStudio studio;
  REQUIRE(studio.window.saveProjectAs(studio.capture.project));
  studio.window.processAllTakes();
  studio.window.processJob()->wait();
  const std::filesystem::path written = studio.window.animationFile();
  REQUIRE_FALSE(written.empty());

  studio::MainWindow reopened;
  REQUIRE(reopened.openProject(studio.capture.project));
  CHECK(reopened.animationFile() == written);
  const std::filesystem::path glb = studio.capture.dir / "again.glb";
  CHECK(reopened.exportTakes(glb, exporter::ExportFormat::glb));

  // A new project on the same video has no animation of its own yet.
  REQUIRE(reopened.newProjectFromVideo(studio.capture.video));
  CHECK(reopened.animationFile().empty());
  CHECK_FALSE(reopened.exportTakes(studio.capture.dir / "none.glb", exporter::ExportFormat::glb));
}

TEST_CASE("the studio previews the very animation Process all takes writes") {
  test::TrackedStudio studio;
  studio.window.headLoader()->job()->wait();
  REQUIRE(studio.window.saveProjectAs(studio.capture.project));
  studio.window.processAllTakes();
  studio.window.processJob()->wait();
  const runtime::Animation written = animation::readAnimationFile(studio.window.animationFile());
  const runtime::Animation* previewed = studio.window.document()->animation();
  REQUIRE(previewed != nullptr);
  REQUIRE(written.bones.size() == previewed->bones.size());
  const runtime::Take& take = written.takes.at(0);
  const runtime::Take& shown = previewed->takes.at(0);
  runtime::Pose a = runtime::makePose(written);
  runtime::Pose b = runtime::makePose(*previewed);
  double largest = 0.0;
  for (std::int64_t t = take.start_ms; t < take.start_ms + 3500; t += 40) {
    runtime::sample(take, static_cast<double>(t - take.start_ms), a);
    runtime::sample(shown, static_cast<double>(t - shown.start_ms), b);
    for (std::size_t i = 0; i < a.bones.size(); ++i) {
      largest =
          std::max<double>(largest, glm::length(a.bones[i].translation - b.bones[i].translation));
      largest = std::max<double>(
          largest, 1.0 - std::abs(glm::dot(a.bones[i].rotation, b.bones[i].rotation)));
    }
  }
  CHECK(largest < 1e-5);
}
