// Review and correct (issue 14): undo and redo of every edit, drag-to-correct in the Track pane,
// the recovery file after a kill, and bad corrections files.
#include <signal.h>

#include <QAction>
#include <QApplication>
#include <QLabel>
#include <QListWidget>
#include <QMouseEvent>
#include <QProcess>
#include <QTabWidget>
#include <QTest>
#include <QUndoStack>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>

#include "ilme/markers/corrections.hpp"
#include "ilme/model/clip_csv.hpp"
#include "ilme/model/track_states.hpp"
#include "ilme/pipeline/project.hpp"
#include "ilme/studio/filter_pane.hpp"
#include "ilme/studio/frame_view.hpp"
#include "ilme/studio/head_loader.hpp"
#include "ilme/studio/main_window.hpp"
#include "ilme/studio/plot_widget.hpp"
#include "ilme/studio/studio_document.hpp"
#include "ilme/studio/suspects.hpp"
#include "ilme/studio/track_pane.hpp"
#include "studio_fixture.hpp"

using namespace ilme;
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kFrame = 40;  // a frame in the middle of the 90-frame capture
constexpr std::size_t kMarker = 5;  // a lower-face marker of the layout

using test::drag;
using test::markerAt;
using test::mouse;

std::vector<std::vector<double>> allValues(const Clip& tracks) {
  std::vector<std::vector<double>> values;
  for (std::size_t i = 0; i < tracks.size(); ++i) values.push_back(tracks[i].values);
  return values;
}

// The plotted smoothed x of the marker at a time (the Filter pane's first series is the raw one,
// the others follow the smoothing; every series is compared).
std::vector<double> plottedAt(studio::FilterPane& pane, std::int64_t time_ms) {
  std::vector<double> values;
  for (const studio::PlotSeries& series : pane.plot()->series()) {
    for (std::size_t i = 0; i < series.time_ms.size(); ++i) {
      if (series.time_ms[i] == time_ms) values.push_back(series.values[i]);
    }
  }
  return values;
}

// A tracked window, shown and active (shortcuts need an active window), on the Track pane at
// kFrame.
struct ActiveStudio : test::TrackedStudio {
  ActiveStudio() {
    window.resize(1280, 800);
    window.show();
    window.activateWindow();
    REQUIRE(QTest::qWaitForWindowActive(&window));
    window.panes()->setCurrentWidget(window.trackPane());
    window.document()->setTimeMs(window.document()->frameTimesMs()[kFrame]);
    QApplication::processEvents();
  }
  std::string marker() const {
    return trackMarkers(window.document()->tracks().channels())[kMarker];
  }
};

void writeText(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

}  // namespace

TEST_CASE(
    "dragging a marker corrects the tracks and the plot; Ctrl+Z and Ctrl+Shift+Z undo and redo "
    "it") {
  ActiveStudio studio;
  studio::StudioDocument& doc = *studio.window.document();
  const std::string marker = studio.marker();
  studio.window.filterPane()->setChannel(QString::fromStdString(marker), "x");
  const std::int64_t time_ms = doc.frameTimesMs()[kFrame];
  const auto before = allValues(doc.tracks());
  const std::vector<double> plotted_before = plottedAt(*studio.window.filterPane(), time_ms);
  REQUIRE_FALSE(plotted_before.empty());

  studio::FrameView* view = studio.window.trackPane()->frameView();
  const QPointF tracked = markerAt(doc.tracks(), kFrame, kMarker);
  const QPointF from = view->widgetPositionOf(tracked.x(), tracked.y());
  REQUIRE(view->markAt(from) == kMarker);
  const QPointF to = from + QPointF(14, 6);
  const std::optional<QPointF> dropped = view->framePixelAt(to);
  REQUIRE(dropped);
  // Shift: exactly where dropped, no snapping.
  drag(view, from, to, Qt::ShiftModifier);

  REQUIRE(doc.corrections().size() == 1);
  const markers::Correction& fix = doc.corrections().items().front();
  CHECK(fix.frame == static_cast<std::int64_t>(kFrame));
  CHECK(fix.marker == marker);
  CHECK_FALSE(fix.hidden);
  const QPointF corrected = markerAt(doc.tracks(), kFrame, kMarker);
  CHECK(corrected.x() == Approx(dropped->x()).margin(1e-9));
  CHECK(corrected.y() == Approx(dropped->y()).margin(1e-9));
  CHECK(markerState(doc.tracks()[kFrame], kMarker) == ValueState::observed);
  const auto after = allValues(doc.tracks());
  CHECK(after != before);
  const std::vector<double> plotted_after = plottedAt(*studio.window.filterPane(), time_ms);
  CHECK(plotted_after != plotted_before);
  // The other markers are untouched on every frame.
  for (std::size_t f = 0; f < before.size(); ++f) {
    for (std::size_t c = 0; c < before[f].size(); ++c) {
      if (c / 3 != kMarker) CHECK(after[f][c] == before[f][c]);
    }
  }
  CHECK(studio.window.isWindowModified());

  QTest::keyClick(&studio.window, Qt::Key_Z, Qt::ControlModifier);
  CHECK(doc.corrections().empty());
  CHECK(allValues(doc.tracks()) == before);
  CHECK(plottedAt(*studio.window.filterPane(), time_ms) == plotted_before);

  QTest::keyClick(&studio.window, Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
  CHECK(doc.corrections().size() == 1);
  CHECK(allValues(doc.tracks()) == after);
  CHECK(plottedAt(*studio.window.filterPane(), time_ms) == plotted_after);
}

TEST_CASE("a marker dragged near a blob snaps onto it unless Shift is held") {
  ActiveStudio studio;
  studio::StudioDocument& doc = *studio.window.document();
  const std::vector<markers::Candidate> blobs = doc.candidatesAt(kFrame);
  REQUIRE_FALSE(blobs.empty());
  const QPointF tracked = markerAt(doc.tracks(), kFrame, kMarker);
  // The blob the marker sits on, found independently of the pane.
  const markers::Candidate* own = nullptr;
  for (const markers::Candidate& blob : blobs) {
    if (own == nullptr || std::hypot(blob.x - tracked.x(), blob.y - tracked.y()) <
                              std::hypot(own->x - tracked.x(), own->y - tracked.y())) {
      own = &blob;
    }
  }
  REQUIRE(std::hypot(own->x - tracked.x(), own->y - tracked.y()) < 2.0);
  REQUIRE(studio.window.trackPane()->correctAtCursor(studio.marker(), own->x + 4.0, own->y - 3.0,
                                                     true));
  const QPointF snapped = markerAt(doc.tracks(), kFrame, kMarker);
  CHECK(snapped.x() == Approx(own->x).margin(1e-9));
  CHECK(snapped.y() == Approx(own->y).margin(1e-9));
  REQUIRE(studio.window.trackPane()->correctAtCursor(studio.marker(), own->x + 4.0, own->y - 3.0,
                                                     false));
  CHECK(markerAt(doc.tracks(), kFrame, kMarker).x() == Approx(own->x + 4.0).margin(1e-9));
  CHECK(doc.corrections().size() == 1);  // the same marker-frame, replaced
}

TEST_CASE("hiding a marker over a span takes it off those frames; undo brings them back") {
  ActiveStudio studio;
  studio::StudioDocument& doc = *studio.window.document();
  const auto before = allValues(doc.tracks());
  for (std::size_t f = kFrame; f < kFrame + 5; ++f) {
    REQUIRE(markerState(doc.tracks()[f], kMarker) == ValueState::observed);
  }
  REQUIRE(studio.window.trackPane()->hideFromCursor(studio.marker(), 5));
  CHECK(doc.corrections().size() == 5);
  for (std::size_t f = kFrame; f < kFrame + 5; ++f) {
    const markers::Correction* fix =
        doc.corrections().find(static_cast<std::int64_t>(f), studio.marker());
    REQUIRE(fix != nullptr);
    CHECK(fix->hidden);
    // Hidden, then filled in as `ilme track --corrections` fills it: never observed.
    CHECK(markerState(doc.tracks()[f], kMarker) != ValueState::observed);
  }
  CHECK(markerState(doc.tracks()[kFrame + 5], kMarker) == ValueState::observed);
  CHECK(doc.undoStack()->undoText().contains("Hide"));
  studio.window.undoAction()->trigger();
  CHECK(doc.corrections().empty());
  CHECK(allValues(doc.tracks()) == before);
}

TEST_CASE("deleting a correction gives the tracker's own result back there") {
  ActiveStudio studio;
  studio::StudioDocument& doc = *studio.window.document();
  const QPointF tracked = markerAt(doc.tracks(), kFrame, kMarker);
  REQUIRE(studio.window.trackPane()->correctAtCursor(studio.marker(), tracked.x() + 9.0,
                                                     tracked.y(), false));
  REQUIRE(studio.window.trackPane()->deleteCorrectionAtCursor(studio.marker()));
  CHECK(doc.corrections().empty());
  const QPointF back = markerAt(doc.tracks(), kFrame, kMarker);
  CHECK(std::hypot(back.x() - tracked.x(), back.y() - tracked.y()) < 0.5);
  CHECK_FALSE(studio.window.trackPane()->deleteCorrectionAtCursor(studio.marker()));
}

TEST_CASE(
    "corrections on several frames undo and redo one step at a time to exactly the tracks each "
    "step left") {
  test::TrackedStudio studio;
  studio::StudioDocument& doc = *studio.window.document();
  const std::vector<std::string> ids = trackMarkers(doc.tracks().channels());
  // Every frame's values, states and confidence (an undo step keeps only the frames it changed,
  // so what it puts back must be the whole take as it was).
  auto same = [](const Clip& a, const Clip& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t f = 0; f < a.size(); ++f) {
      if (a[f].time_ms != b[f].time_ms || a[f].values != b[f].values ||
          a[f].states != b[f].states || a[f].confidence != b[f].confidence) {
        return false;
      }
    }
    return true;
  };
  std::vector<Clip> steps{doc.tracks()};
  const QPointF p = markerAt(doc.tracks(), kFrame, kMarker);
  doc.correct({{static_cast<std::int64_t>(kFrame), ids[kMarker], false, p.x() + 6.0, p.y()}});
  steps.push_back(doc.tracks());
  const QPointF q = markerAt(doc.tracks(), 70, kMarker + 1);
  doc.correct({{70, ids[kMarker + 1], false, q.x(), q.y() - 5.0}});
  steps.push_back(doc.tracks());
  doc.correct({{10, ids[kMarker], true, 0.0, 0.0}});  // hidden
  steps.push_back(doc.tracks());
  REQUIRE(doc.removeCorrection(static_cast<std::int64_t>(kFrame), ids[kMarker]));
  steps.push_back(doc.tracks());
  for (std::size_t k = 1; k < steps.size(); ++k) {
    INFO("step " << k);
    CHECK_FALSE(same(steps[k], steps[k - 1]));
  }
  // Hidden on one frame: lost there, then filled from both sides by the gap filling.
  CHECK(markerState(steps[3][10], kMarker) == ValueState::interpolated);
  CHECK(markerAt(steps[1], kFrame, kMarker).x() == Approx(p.x() + 6.0).margin(1e-9));

  for (std::size_t k = steps.size() - 1; k > 0; --k) {
    doc.undoStack()->undo();
    INFO("undone to step " << k - 1);
    CHECK(same(doc.tracks(), steps[k - 1]));
  }
  CHECK(doc.corrections().empty());
  for (std::size_t k = 1; k < steps.size(); ++k) {
    doc.undoStack()->redo();
    INFO("redone to step " << k);
    CHECK(same(doc.tracks(), steps[k]));
  }
  CHECK(doc.corrections().size() == 2);
}

TEST_CASE("every studio edit is one undo step and the modified mark follows the stack") {
  ActiveStudio studio;
  studio::MainWindow& window = studio.window;
  studio::StudioDocument& doc = *window.document();
  REQUIRE(window.saveProjectAs(studio.capture.project));
  CHECK_FALSE(doc.isModified());
  CHECK_FALSE(window.isWindowModified());
  CHECK(doc.undoStack()->isClean());

  // Each edit, then Undo: the value before and the saved mark again; Redo: the edit again.
  auto undoRedo = [&](auto read, auto edit) {
    const auto before = read();
    edit();
    const auto after = read();
    REQUIRE(after != before);
    CHECK(doc.isModified());
    CHECK(window.isWindowModified());
    window.undoAction()->trigger();
    CHECK(read() == before);
    CHECK_FALSE(doc.isModified());
    CHECK_FALSE(window.isWindowModified());
    window.redoAction()->trigger();
    CHECK(read() == after);
    CHECK(doc.isModified());
    window.undoAction()->trigger();
  };
  SECTION("smoothing") {
    undoRedo([&] { return doc.filterSettings().smoothing; },
             [&] {
               pipeline::MarkerFilterSettings s = doc.filterSettings();
               s.smoothing = pipeline::Smoothing::moving_average;
               doc.setFilterSettings(s);
             });
  }
  SECTION("tracker settings") {
    undoRedo([&] { return doc.trackingSettings(); },
             [&] {
               doc.setTrackingSettings({{"max_area_ratio", 4.0}});
             });
  }
  SECTION("takes") {
    undoRedo([&] { return doc.project().inline_cuts.takes.size(); },
             [&] {
               doc.setTakes(pipeline::CutList{{{"a", 500, 1500}}});
             });
  }
  SECTION("rig scales") {
    const std::string bone = doc.rig().bones.front().bone;
    undoRedo([&] { return doc.rig().bones.front().scale; },
             [&] {
               doc.setBoneScale(bone, {1.7, 0.6});
             });
  }
  SECTION("expression times") {
    undoRedo([&] { return doc.expressionTimesMs(); },
             [&] { doc.setExpressionTimeMs(markers::Expression::max, 120); });
  }
  SECTION("hand-placed calibration markers") {
    undoRedo([&] { return doc.handMarkers().size(); },
             [&] { doc.setHandMarker(markers::Expression::neutral, studio.marker(), 10, 20); });
  }
  SECTION("threshold") {
    undoRedo([&] { return doc.detectorOptions().offset; },
             [&] {
               markers::DetectorOptions o = doc.detectorOptions();
               o.offset += 7.0;
               doc.setDetectorOptions(o);
             });
  }
  SECTION("tracks (Track again)") {
    undoRedo([&] { return doc.hasTracks(); },
             [&] { doc.setTracks(Clip(), markers::TrackSummary{}); });
    CHECK(fs::exists(doc.tracksPath()));
  }
}

TEST_CASE("a bad corrections file is shown naming the file and line, and stays as it was") {
  test::TrackedStudio studio;
  studio::MainWindow& window = studio.window;
  REQUIRE(window.saveProjectAs(studio.capture.project));
  const std::string marker = trackMarkers(window.document()->tracks().channels())[kMarker];
  const fs::path file = studio.capture.dir / "corrections.csv";
  pipeline::Project project = pipeline::loadProject(studio.capture.project);
  project.sources.corrections = file;
  pipeline::saveProject(project, studio.capture.project);

  const std::string header = "frame,marker,x,y,state\n";
  const std::pair<std::string, std::string> cases[] = {
      {header + "12,no_such_marker,100,100,found\n", ":2"},
      {header + "5000," + marker + ",100,100,found\n", ":2"},
      {header + "12," + marker + ",nan,100,found\n", ":2"},
      {"frame,mark,x,y,state\n12," + marker + ",100,100,found\n", ""},
  };
  for (const auto& [text, line] : cases) {
    writeText(file, text);
    studio::MainWindow reopened;
    reopened.setRecoveryPrompt([](const QString&) { return QMessageBox::No; });
    REQUIRE(reopened.openProject(studio.capture.project));
    INFO(reopened.lastError().toStdString());
    CHECK(reopened.lastError().contains(QString::fromStdString(file.string() + line)));
    CHECK(reopened.document()->corrections().empty());
    CHECK(
        reopened.document()->correctionsProblem().contains(QString::fromStdString(file.string())));
    // Saving the project (without new corrections) leaves the file as the user wrote it.
    REQUIRE(reopened.saveProjectAs(studio.capture.project));
    CHECK(test::readText(file) == text);
    CHECK(pipeline::loadProject(studio.capture.project).sources.corrections == file);
  }
}

TEST_CASE("corrections are saved beside the project, listed in it, and come back on open") {
  ActiveStudio studio;
  studio::StudioDocument& doc = *studio.window.document();
  const QPointF tracked = markerAt(doc.tracks(), kFrame, kMarker);
  REQUIRE(studio.window.trackPane()->correctAtCursor(studio.marker(), tracked.x() + 5.0,
                                                     tracked.y() + 1.0, false));
  REQUIRE(studio.window.saveProjectAs(studio.capture.project));
  const fs::path file = studio.capture.dir / "corrections.csv";
  CHECK(fs::exists(file));
  CHECK(pipeline::loadProject(studio.capture.project).sources.corrections == file);
  studio::MainWindow reopened;
  REQUIRE(reopened.openProject(studio.capture.project));
  REQUIRE(reopened.document()->corrections().size() == 1);
  const QPointF again = markerAt(reopened.document()->tracks(), kFrame, kMarker);
  CHECK(again.x() == Approx(tracked.x() + 5.0).margin(1e-6));
  CHECK(again.y() == Approx(tracked.y() + 1.0).margin(1e-6));
}

TEST_CASE("after the studio is killed mid-edit, the next start restores the edits") {
  test::TrackedStudio studio;
  REQUIRE(studio.window.saveProjectAs(studio.capture.project));
  const std::string marker = trackMarkers(studio.window.document()->tracks().channels())[kMarker];
  const QPointF tracked = markerAt(studio.window.document()->tracks(), kFrame, kMarker);
  const QPointF moved = tracked + QPointF(7.0, -3.0);
  const fs::path recovery = studio::StudioDocument::recoveryPath(studio.capture.project);
  REQUIRE_FALSE(fs::exists(recovery));

  QProcess child;
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert("QT_QPA_PLATFORM", "offscreen");
  env.insert("XDG_CONFIG_HOME", QString::fromStdString((studio.capture.dir / "config").string()));
  child.setProcessEnvironment(env);
  child.start(ILME_BINARY,
              {"studio", QString::fromStdString(studio.capture.project.string()), "--test-correct",
               QString("%1,%2,%3,%4")
                   .arg(kFrame)
                   .arg(QString::fromStdString(marker))
                   .arg(moved.x(), 0, 'g', 17)
                   .arg(moved.y(), 0, 'g', 17)});
  REQUIRE(child.waitForStarted(10000));
  QByteArray said;
  while (!said.contains("edited") && child.state() == QProcess::Running) {
    child.waitForReadyRead(60000);
    said += child.readAllStandardOutput();
  }
  INFO(child.readAllStandardError().toStdString());
  REQUIRE(said.contains("edited"));
  CHECK(fs::exists(recovery));
  ::kill(static_cast<pid_t>(child.processId()), SIGKILL);
  REQUIRE(child.waitForFinished(10000));
  CHECK(child.exitStatus() == QProcess::CrashExit);

  studio::MainWindow next;
  QString asked;
  next.setRecoveryPrompt([&](const QString& question) {
    asked = question;
    return QMessageBox::Yes;
  });
  REQUIRE(next.openProject(studio.capture.project));
  CHECK(asked.contains("unsaved edits"));
  studio::StudioDocument& doc = *next.document();
  REQUIRE(doc.corrections().size() == 1);
  CHECK(doc.corrections().items().front().marker == marker);
  const QPointF restored = markerAt(doc.tracks(), kFrame, kMarker);
  CHECK(restored.x() == Approx(moved.x()).margin(1e-9));
  CHECK(restored.y() == Approx(moved.y()).margin(1e-9));
  CHECK(doc.isModified());
  // Save keeps them in the project's own files and removes the recovery.
  REQUIRE(next.saveProjectAs(studio.capture.project));
  CHECK_FALSE(fs::exists(recovery));
  CHECK(pipeline::loadProject(studio.capture.project).sources.corrections ==
        studio.capture.dir / "corrections.csv");
}

TEST_CASE("declining the restore removes the recovery file and keeps the saved project") {
  ActiveStudio studio;
  REQUIRE(studio.window.saveProjectAs(studio.capture.project));
  studio::StudioDocument& doc = *studio.window.document();
  pipeline::MarkerFilterSettings s = doc.filterSettings();
  s.smoothing = pipeline::Smoothing::none;
  doc.setFilterSettings(s);
  const fs::path recovery = studio::StudioDocument::recoveryPath(studio.capture.project);
  REQUIRE(fs::exists(recovery));  // written on the edit itself
  CHECK(pipeline::loadProject(recovery).filters.smoothing == pipeline::Smoothing::none);
  // Undo back to the saved state: nothing left to recover.
  studio.window.undoAction()->trigger();
  CHECK_FALSE(fs::exists(recovery));
  studio.window.redoAction()->trigger();
  REQUIRE(fs::exists(recovery));

  studio::MainWindow next;
  next.setRecoveryPrompt([](const QString&) { return QMessageBox::No; });
  REQUIRE(next.openProject(studio.capture.project));
  CHECK(next.document()->filterSettings().smoothing != pipeline::Smoothing::none);
  CHECK_FALSE(fs::exists(recovery));
}

TEST_CASE("a marker on the wrong blob for four frames is one suspect span, and only that marker") {
  const std::vector<std::string> names = {"a", "b", "c", "d"};
  std::vector<std::string> channels;
  for (const std::string& n : names) {
    for (const char* axis : {".x", ".y", ".area"}) channels.push_back(n + axis);
  }
  Clip tracks{ChannelLayout(channels)};
  for (std::size_t f = 0; f < 60; ++f) {
    Frame frame(static_cast<std::int64_t>(f) * 40, channels.size());
    for (std::size_t m = 0; m < names.size(); ++m) {
      // The face drifts 1 px a frame; marker c sits 20 px off on frames 30..33.
      frame.values[m * 3] = 100.0 + 50.0 * static_cast<double>(m) + static_cast<double>(f);
      frame.values[m * 3 + 1] = 200.0 + (m == 2 && f >= 30 && f <= 33 ? 20.0 : 0.0);
      frame.values[m * 3 + 2] = 30.0;
      for (std::size_t c = 0; c < 3; ++c) frame.states[m * 3 + c] = ValueState::observed;
    }
    tracks.append(frame);
  }
  const std::vector<studio::SuspectSpan> suspects = studio::findSuspects(tracks, nullptr);
  REQUIRE(suspects.size() == 1);
  CHECK(suspects[0].marker == 2);
  CHECK(suspects[0].first_frame == 30);
  CHECK(suspects[0].last_frame == 33);
  CHECK(suspects[0].start_ms == 1200);
  CHECK(suspects[0].reason == studio::SuspectReason::jump);
}

TEST_CASE("the Track pane lists the suspects with a count per marker and steps through them") {
  ActiveStudio studio;
  studio::StudioDocument& doc = *studio.window.document();
  // Hide a marker over three frames: a lost-then-filled stretch the review list must show.
  REQUIRE(studio.window.trackPane()->hideFromCursor(studio.marker(), 3));
  const auto& suspects = doc.suspects();
  const auto here = std::find_if(suspects.begin(), suspects.end(), [&](const auto& s) {
    return s.marker == kMarker && s.first_frame == kFrame;
  });
  REQUIRE(here != suspects.end());
  CHECK(here->last_frame == kFrame + 2);
  CHECK(studio.window.trackPane()->suspectList()->count() == static_cast<int>(suspects.size()));
  CHECK(studio.window.trackPane()->suspectCountsText().contains(
      QString::fromStdString(studio.marker())));
  doc.setTimeMs(doc.frameTimesMs()[kFrame - 1]);
  REQUIRE(studio.window.trackPane()->goToNextSuspect());
  CHECK(doc.timeMs() >= doc.frameTimesMs()[kFrame - 1]);
  CHECK(doc.timeMs() <= here->start_ms);
  const std::int64_t at = doc.timeMs();
  REQUIRE(studio.window.trackPane()->goToPreviousSuspect() == (suspects.front().start_ms < at));
}
