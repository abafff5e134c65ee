#include "ilme/studio/track_pane.hpp"

#include <QFont>
#include <QPushButton>
#include <QTabWidget>
#include <QTableView>
#include <catch2/catch.hpp>

#include "ilme/markers/calibrate_video.hpp"
#include "ilme/pipeline/process.hpp"
#include "ilme/studio/background_job.hpp"
#include "ilme/studio/calibrate_pane.hpp"
#include "ilme/studio/frame_view.hpp"
#include "ilme/studio/main_window.hpp"
#include "ilme/studio/map_pane.hpp"
#include "ilme/studio/studio_document.hpp"
#include "ilme/studio/table_models.hpp"
#include "ilme/studio/timeline_widget.hpp"
#include "studio_fixture.hpp"

using namespace ilme;
using ilme::markers::Expression;

namespace {

void calibrateInPane(studio::MainWindow& window, const test::StudioCapture& capture) {
  for (Expression e : markers::kExpressions) {
    window.document()->setExpressionTimeMs(e, capture.times_ms[static_cast<std::size_t>(e)]);
  }
  window.calibratePane()->calibrate();
  window.calibratePane()->job()->wait();
  REQUIRE(window.document()->calibration().has_value());
}

std::string seconds(std::int64_t ms) { return std::to_string(static_cast<double>(ms) / 1000.0); }

}  // namespace

TEST_CASE("calibrate then track from the panes gives the tracks CSV of ilme calibrate and track") {
  test::StudioCapture capture;
  studio::MainWindow window;
  REQUIRE(window.openProject(capture.project));
  calibrateInPane(window, capture);
  REQUIRE(window.trackPane()->track());
  window.trackPane()->job()->wait();
  REQUIRE(window.document()->hasTracks());
  const std::filesystem::path studio_tracks = window.document()->tracksPath();
  REQUIRE(std::filesystem::exists(studio_tracks));

  const std::string binary = ILME_BINARY;
  const std::string video = capture.video.string();
  const test::CommandRun calibrated = test::runCommand(
      binary + " calibrate " + video + " --neutral " + seconds(capture.times_ms[0]) + " --min " +
      seconds(capture.times_ms[1]) + " --max " + seconds(capture.times_ms[2]) + " -o " +
      (capture.dir / "cli-calibration.json").string());
  REQUIRE(calibrated.exit_code == 0);
  const test::CommandRun tracked =
      test::runCommand(binary + " track " + video + " --calibration " +
                       (capture.dir / "cli-calibration.json").string() + " -o " +
                       (capture.dir / "cli-tracks.csv").string());
  REQUIRE(tracked.exit_code == 0);
  CHECK(test::readText(studio_tracks) == test::readText(capture.dir / "cli-tracks.csv"));

  const MarkerStateCounts counts = window.trackPane()->counts();
  CHECK(counts.found + counts.lost + counts.interpolated == 90 * 12);
  CHECK(window.trackPane()->summaryText().contains("found"));
}

TEST_CASE("the track pane draws every tracked marker at the cursor and follows it") {
  test::StudioCapture capture;
  studio::MainWindow window;
  REQUIRE(window.openProject(capture.project));
  calibrateInPane(window, capture);
  REQUIRE(window.trackPane()->track());
  window.trackPane()->job()->wait();
  studio::StudioDocument& doc = *window.document();
  doc.setTimeMs(capture.times_ms[0]);
  const auto marks = window.trackPane()->frameView()->marks();
  REQUIRE(marks.size() == 12);
  const Frame expected = *doc.tracks().valueAt(doc.timeMs());
  CHECK(marks[0].x == expected.values[0]);
  CHECK(marks[0].y == expected.values[1]);
  doc.setTimeMs(capture.times_ms[2]);
  CHECK(window.trackPane()->frameView()->marks()[0].y != marks[0].y);
}

TEST_CASE("reopening a tracked project shows its tracks and their lost spans") {
  test::StudioCapture capture;
  {
    studio::MainWindow window;
    REQUIRE(window.openProject(capture.project));
    calibrateInPane(window, capture);
    REQUIRE(window.trackPane()->track());
    window.trackPane()->job()->wait();
    REQUIRE(window.saveProjectAs(capture.project));
  }
  studio::MainWindow window;
  REQUIRE(window.openProject(capture.project));
  REQUIRE(window.document()->hasTracks());
  CHECK(window.document()->tracks().size() == 90);
  // The capture tucks the lower lip in once within its first 3.2 s: a lost or filled span.
  CHECK_FALSE(window.timeline()->spans().empty());
}

TEST_CASE("cancelling tracking stops the worker and leaves the project unchanged") {
  test::StudioCapture capture;
  studio::MainWindow window;
  REQUIRE(window.openProject(capture.project));
  calibrateInPane(window, capture);
  REQUIRE(window.saveProjectAs(capture.project));
  const std::string saved = test::readText(capture.project);
  bool cancelled = false;
  QObject::connect(window.trackPane()->job(), &studio::BackgroundJob::finished,
                   [&](studio::BackgroundJob::Outcome outcome, const QString&) {
                     cancelled = outcome == studio::BackgroundJob::Outcome::cancelled;
                   });
  REQUIRE(window.trackPane()->track());
  window.trackPane()->cancel();
  window.trackPane()->job()->wait();
  CHECK(cancelled);
  CHECK_FALSE(window.trackPane()->job()->isRunning());
  CHECK_FALSE(window.document()->hasTracks());
  CHECK_FALSE(window.document()->isModified());
  CHECK_FALSE(std::filesystem::exists(window.document()->tracksPath()));
  CHECK(test::readText(capture.project) == saved);
  CHECK(window.trackPane()->summaryText().contains("cancelled"));
}

TEST_CASE("tracking without a calibration says what to do first") {
  test::StudioCapture capture;
  studio::MainWindow window;
  REQUIRE(window.openProject(capture.project));
  CHECK_FALSE(window.trackPane()->track());
  CHECK(window.trackPane()->summaryText().contains("Calibrate"));
}

TEST_CASE("a pane on a hidden tab skips frames while the window shows and catches up when shown") {
  test::TrackedStudio studio;
  studio.window.show();
  studio::StudioDocument& doc = *studio.window.document();
  doc.setTimeMs(studio.capture.times_ms[0]);
  studio.window.panes()->setCurrentWidget(studio.window.mapPane());
  const std::vector<studio::FrameMark> before = studio.window.trackPane()->frameView()->marks();
  doc.setTimeMs(studio.capture.times_ms[2]);
  CHECK(studio.window.trackPane()->frameView()->marks()[0].y == before[0].y);  // skipped
  studio.window.panes()->setCurrentWidget(studio.window.trackPane());
  const auto& marks = studio.window.trackPane()->frameView()->marks();
  REQUIRE(marks.size() == 12);
  const Frame expected = *doc.tracks().valueAt(doc.timeMs());
  CHECK(marks[0].y == expected.values[1]);
}

TEST_CASE("next lost or filled frame steps the cursor through the spans the timeline shows") {
  test::TrackedStudio studio;
  studio::StudioDocument& doc = *studio.window.document();
  doc.setTimeMs(0);
  REQUIRE(studio.window.trackPane()->goToNextSpan());
  const std::vector<studio::TimelineSpan>& spans = studio.window.timeline()->spans();
  REQUIRE_FALSE(spans.empty());
  CHECK(doc.timeMs() == spans.front().start_ms);
  doc.setTimeMs(doc.durationMs());
  CHECK_FALSE(studio.window.trackPane()->goToNextSpan());
}

TEST_CASE("calibrating again forgets the tracks made with the old calibration, on disk too") {
  test::TrackedStudio studio;
  REQUIRE(std::filesystem::exists(studio.window.document()->tracksPath()));
  calibrateInPane(studio.window, studio.capture);
  CHECK_FALSE(studio.window.document()->hasTracks());
  CHECK_FALSE(std::filesystem::exists(studio.window.document()->tracksPath()));
}

TEST_CASE("calibrating while tracking cancels the tracking made with the old calibration") {
  test::TrackedStudio studio;
  REQUIRE(studio.window.trackPane()->track());
  calibrateInPane(studio.window, studio.capture);  // a new calibration lands first
  studio.window.trackPane()->job()->wait();
  CHECK_FALSE(studio.window.document()->hasTracks());
}

TEST_CASE("a project processed by ilme process opens with the tracks the batch made") {
  test::StudioCapture capture;
  {
    studio::MainWindow window;
    REQUIRE(window.openProject(capture.project));
    calibrateInPane(window, capture);
    REQUIRE(window.saveProjectAs(capture.project));
  }
  const pipeline::Project project = pipeline::loadProject(capture.project);
  const pipeline::ProcessSummary processed = pipeline::processProject(project);
  REQUIRE(std::filesystem::exists(processed.output_dir / "tracks.csv"));
  CHECK_FALSE(std::filesystem::exists(capture.dir / "tracks.csv"));

  studio::MainWindow window;
  REQUIRE(window.openProject(capture.project));
  REQUIRE(window.document()->hasTracks());
  CHECK(static_cast<std::int64_t>(window.document()->tracks().size()) == processed.tracking.frames);
}

TEST_CASE("a tracker setting edited in the Track pane is saved and used by Track") {
  test::StudioCapture capture;
  studio::MainWindow window;
  REQUIRE(window.openProject(capture.project));
  calibrateInPane(window, capture);
  studio::TrackerSettingsModel* settings = window.trackPane()->settingsModel();
  REQUIRE(window.trackPane()->settingsTable()->model() == settings);
  REQUIRE(settings->rowCount() == static_cast<int>(markers::TrackerOptions::tunableNames().size()));
  auto value = [&](const std::string& name) { return settings->index(settings->rowOf(name), 1); };
  const int luma = settings->rowOf("min_luma_ratio"), peak = settings->rowOf("min_peak_ratio");
  REQUIRE(luma >= 0);
  REQUIRE(peak >= 0);
  // The studio's words with the unit, the field name in the tooltip and as UserRole.
  CHECK(settings->index(luma, 0).data().toString() == "Least brightness (share of the marker's)");
  CHECK(settings->index(luma, 0).data(Qt::UserRole).toString() == "min_luma_ratio");
  CHECK(settings->index(luma, 0).data(Qt::ToolTipRole).toString().contains("min_luma_ratio"));
  const int move = settings->rowOf("max_move_px_at_720p");
  CHECK(settings->index(move, 0).data().toString() == "Largest move per frame (px at 720p)");
  for (int row = 0; row < settings->rowCount(); ++row) {
    const QString shown = settings->index(row, 0).data().toString();
    CHECK_FALSE(shown.contains('_'));  // every setting in words, none as its field name
  }
  CHECK(value("min_luma_ratio").data().toString() == "0.75");  // the default shown

  REQUIRE(window.trackPane()->track());
  window.trackPane()->job()->wait();
  REQUIRE(window.document()->trackSummary().has_value());
  const std::int64_t rejected_by_default = window.document()->trackSummary()->rejected_brightness;

  // The brightness tests at their strictest, as a user would type it into the table: the tape's
  // own frame-to-frame noise now fails them, so Track rejects more regions than by default.
  CHECK(settings->setData(value("min_luma_ratio"), "1"));
  CHECK(settings->setData(value("min_peak_ratio"), "1"));
  CHECK(window.document()->trackingSettings().at("min_luma_ratio") == 1.0);
  CHECK(value("min_luma_ratio").data(Qt::FontRole).value<QFont>().bold());
  CHECK(window.document()->isModified());
  REQUIRE(window.trackPane()->track());
  window.trackPane()->job()->wait();
  CHECK(window.document()->trackSummary()->rejected_brightness > rejected_by_default + 10);

  CHECK_FALSE(settings->setData(value("lost_cost"), "-3"));  // refused: the old value stays
  CHECK(window.document()->trackingSettings().count("lost_cost") == 0);
  CHECK(value("lost_cost").data().toString() == "30");

  REQUIRE(window.saveProjectAs(capture.project));
  CHECK(pipeline::loadProject(capture.project).tracking.at("min_peak_ratio") == 1.0);
}
