// The studio's second pass (issue 15): the preview's camera, takes made on the timeline, the
// timeline's zoom and span jumps, out-of-date results, every missing marker in one message, the
// Help menu.
#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QKeyEvent>
#include <QLineEdit>
#include <QMessageBox>
#include <QMouseEvent>
#include <QStatusBar>
#include <QWheelEvent>
#include <algorithm>
#include <catch2/catch.hpp>
#include <set>

#include "ilme/animation/animation_file.hpp"
#include "ilme/markers/calibrate_video.hpp"
#include "ilme/pipeline/project.hpp"
#include "ilme/studio/calibrate_pane.hpp"
#include "ilme/studio/frame_view.hpp"
#include "ilme/studio/main_window.hpp"
#include "ilme/studio/preview_pane.hpp"
#include "ilme/studio/studio_document.hpp"
#include "ilme/studio/timeline_widget.hpp"
#include "studio_fixture.hpp"

using namespace ilme;
using ilme::markers::Expression;

namespace {

void mouse(QWidget* widget, QEvent::Type type, QPointF at, Qt::MouseButton button,
           Qt::MouseButtons held) {
  QMouseEvent event(type, at, widget->mapToGlobal(at), button, held, Qt::NoModifier);
  QApplication::sendEvent(widget, &event);
}

void drag(QWidget* widget, QPointF from, QPointF to, Qt::MouseButton button = Qt::LeftButton) {
  mouse(widget, QEvent::MouseButtonPress, from, button, button);
  for (int i = 1; i <= 4; ++i) {
    mouse(widget, QEvent::MouseMove, from + (to - from) * (i / 4.0), Qt::NoButton, button);
  }
  mouse(widget, QEvent::MouseButtonRelease, to, button, Qt::NoButton);
}

void wheel(QWidget* widget, QPointF at, int steps, Qt::KeyboardModifiers modifiers) {
  QWheelEvent event(at, widget->mapToGlobal(at), QPoint(), QPoint(0, 120 * steps), Qt::NoButton,
                    modifiers, Qt::NoScrollPhase, false);
  QApplication::sendEvent(widget, &event);
}

// Pixels that are not the preview's background (0.18, 0.20, 0.23).
bool isHead(QRgb p) {
  return std::abs(qRed(p) - 46) + std::abs(qGreen(p) - 51) + std::abs(qBlue(p) - 59) > 12;
}

struct Box {
  int left = 1 << 30, top = 1 << 30, right = -1, bottom = -1;
};
Box headBox(const QImage& image) {
  Box box;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      if (!isHead(image.pixel(x, y))) continue;
      box.left = std::min(box.left, x);
      box.right = std::max(box.right, x);
      box.top = std::min(box.top, y);
      box.bottom = std::max(box.bottom, y);
    }
  }
  return box;
}

}  // namespace

TEST_CASE("orbiting the preview with the left button changes the rendered image") {
  test::TrackedStudio studio;
  studio::PreviewPane& preview = *studio.window.previewPane();
  preview.setRenderSize(320, 240);
  const QImage front = preview.image();
  QWidget* view = preview.findChild<QWidget*>("previewImage");
  REQUIRE(view != nullptr);
  drag(view, {100, 100}, {160, 100});
  CHECK(preview.yawDeg() == Approx(-24.0));
  CHECK(preview.image() != front);
  const double distance = preview.distanceM();
  wheel(view, {100, 100}, 2, Qt::NoModifier);
  CHECK(preview.distanceM() < distance);
}

TEST_CASE("the preview frames the whole head in every preset, without letterbox bars") {
  test::TrackedStudio studio;
  studio::PreviewPane& preview = *studio.window.previewPane();
  preview.setRenderSize(640, 480);
  for (auto view : {studio::PreviewPane::View::front, studio::PreviewPane::View::three_quarter,
                    studio::PreviewPane::View::side}) {
    preview.setView(view);
    const QImage image = preview.image();
    REQUIRE(image.size() == QSize(640, 480));  // the renderer's size is the view's
    const Box box = headBox(image);
    INFO("head from (" << box.left << ", " << box.top << ") to (" << box.right << ", " << box.bottom
                       << ")");
    CHECK(box.left > 0);
    CHECK(box.top > 0);
    CHECK(box.right < 639);
    CHECK(box.bottom < 479);
    CHECK(box.bottom - box.top > 480 / 3);  // framed, not a speck
  }
  // Panned away and framed again (F): back in view.
  preview.pan(0.5, 0.0);
  CHECK(headBox(preview.image()).right < 0);
  preview.frameHead();
  CHECK(headBox(preview.image()).right > 0);
}

TEST_CASE("the preview renders once per cursor move") {
  test::TrackedStudio studio;
  studio::PreviewPane& preview = *studio.window.previewPane();
  const std::int64_t before = preview.renderCount();
  studio.window.document()->setTimeMs(1000);
  CHECK(preview.renderCount() == before + 1);
}

TEST_CASE("a take dragged on the timeline lands in the project's cut list") {
  test::StudioCapture capture;
  studio::MainWindow window;
  window.show();
  REQUIRE(window.openProject(capture.project));
  studio::TimelineWidget& timeline = *window.timeline();
  timeline.resize(900, timeline.height());
  const double y = timeline.takesLane().center().y();
  drag(&timeline, {timeline.xAtTime(1000), y}, {timeline.xAtTime(2000), y});
  const auto& cuts = window.document()->project().inline_cuts.takes;
  REQUIRE(cuts.size() == 1);
  CHECK(std::abs(cuts[0].start_ms - 1000) <= 40);
  CHECK(std::abs(cuts[0].end_ms - 2000) <= 40);
  CHECK(window.isWindowModified());
  REQUIRE(timeline.takes().size() == 1);

  // Its end edge dragged later, then saved: the project file holds the take.
  const std::int64_t end = cuts[0].end_ms;
  drag(&timeline, {timeline.xAtTime(end), y}, {timeline.xAtTime(3000), y});
  REQUIRE(cuts.size() == 1);
  CHECK(std::abs(cuts[0].end_ms - 3000) <= 40);
  REQUIRE(window.saveProjectAs(capture.project));
  const pipeline::Project saved = pipeline::loadProject(capture.project);
  REQUIRE(saved.inline_cuts.takes.size() == 1);
  CHECK(saved.inline_cuts.takes[0].end_ms == cuts[0].end_ms);

  // A drag over it cannot make a second, overlapping take; Delete at the cursor removes it.
  drag(&timeline, {timeline.xAtTime(500), y}, {timeline.xAtTime(1500), y});
  CHECK(cuts.size() == 1);
  window.document()->setTimeMs(1500);
  QKeyEvent del(QEvent::KeyPress, Qt::Key_Delete, Qt::NoModifier);
  QApplication::sendEvent(&timeline, &del);
  CHECK(window.document()->project().inline_cuts.takes.empty());
}

TEST_CASE("Ctrl+wheel zooms the timeline and the wheel alone scrolls it") {
  test::StudioCapture capture;
  studio::MainWindow window;
  window.show();
  REQUIRE(window.openProject(capture.project));
  studio::TimelineWidget& timeline = *window.timeline();
  timeline.resize(900, timeline.height());
  const std::int64_t whole = timeline.viewSpanMs();
  CHECK(whole == window.document()->durationMs());
  const double x = timeline.xAtTime(2000);
  wheel(&timeline, {x, 40}, 3, Qt::ControlModifier);
  CHECK(timeline.viewSpanMs() < whole);
  CHECK(std::abs(timeline.timeAtX(x) - 2000) <= 20);  // zoomed about the mouse
  const std::int64_t start = timeline.viewStartMs();
  wheel(&timeline, {x, 40}, -1, Qt::NoModifier);
  CHECK(timeline.viewStartMs() > start);
  timeline.fit();
  CHECK(timeline.viewSpanMs() == whole);
}

TEST_CASE("the time box goes to a typed time or frame") {
  test::StudioCapture capture;
  studio::MainWindow window;
  REQUIRE(window.openProject(capture.project));
  auto* box = window.findChild<QLineEdit*>("timeBox");
  REQUIRE(box != nullptr);
  auto enter = [&](const QString& text) {
    box->setText(text);
    QKeyEvent key(QEvent::KeyPress, Qt::Key_Return, Qt::NoModifier);
    QApplication::sendEvent(box, &key);
  };
  enter("2.0");
  CHECK(window.document()->timeMs() == 2000);
  enter("#11");  // the 11th frame at 25 fps
  CHECK(window.document()->timeMs() == window.document()->frameTimesMs()[10]);
  enter("0:01.2 s");
  CHECK(window.document()->timeMs() == 1200);
  const std::int64_t before = window.document()->timeMs();
  enter("soon");
  CHECK(window.document()->timeMs() == before);
  CHECK(window.statusBar()->currentMessage().contains("neither a time"));
}

TEST_CASE("Previous and Next jump from span to span of every kind") {
  test::TrackedStudio studio;
  studio::StudioDocument& doc = *studio.window.document();
  studio::TimelineWidget& timeline = *studio.window.timeline();
  // Every start: the calibration poses and the lost or filled stretches.
  std::set<std::int64_t> starts;
  for (std::int64_t t : doc.expressionTimesMs())
    starts.insert(doc.frameTimesMs()[doc.frameIndexAt(t)]);
  for (const studio::TimelineSpan& span : timeline.spans()) starts.insert(span.start_ms);
  doc.setTimeMs(0);
  REQUIRE(doc.timeMs() == 0);
  std::vector<std::int64_t> visited;
  while (timeline.goToNextSpan()) visited.push_back(doc.timeMs());
  CHECK(visited == std::vector<std::int64_t>(starts.upper_bound(0), starts.end()));
  REQUIRE_FALSE(visited.empty());
  std::vector<std::int64_t> back;
  while (timeline.goToPreviousSpan()) back.push_back(doc.timeMs());
  std::reverse(back.begin(), back.end());
  CHECK(back == std::vector<std::int64_t>(starts.begin(), starts.lower_bound(visited.back())));
}

TEST_CASE("Export after an edit offers to process first and exports the new animation") {
  test::TrackedStudio studio;
  REQUIRE(studio.window.saveProjectAs(studio.capture.project));
  studio.window.processAllTakes();
  studio.window.processJob()->wait();
  const std::filesystem::path animation_file = studio.window.animationFile();
  REQUIRE_FALSE(animation_file.empty());
  CHECK(studio.window.staleReason().isEmpty());
  const std::string before = test::readText(animation_file);

  pipeline::MarkerFilterSettings filters = studio.window.document()->filterSettings();
  filters.smoothing = pipeline::Smoothing::moving_average;
  filters.moving_average_window = 4;
  studio.window.document()->setFilterSettings(filters);
  CHECK_FALSE(studio.window.staleReason().isEmpty());

  QString asked;
  studio.window.setStaleResultsPrompt([&](const QString& question) {
    asked = question;
    return QMessageBox::Yes;
  });
  const std::filesystem::path csv = studio.capture.dir / "after-edit.csv";
  REQUIRE(studio.window.exportTakes(csv, exporter::ExportFormat::csv));
  CHECK(asked.contains("out of date"));
  REQUIRE(studio.window.processJob()->isRunning());
  studio.window.processJob()->wait();
  CHECK(std::filesystem::exists(csv));
  CHECK(test::readText(animation_file) != before);  // processed again with the new smoothing
  CHECK(studio.window.staleReason().isEmpty());
}

TEST_CASE("exporting out-of-date results anyway says so in the status bar") {
  test::TrackedStudio studio;
  REQUIRE(studio.window.saveProjectAs(studio.capture.project));
  studio.window.processAllTakes();
  studio.window.processJob()->wait();
  studio.window.document()->setBoneScale("jaw", {2.0, 3.0});
  studio.window.setStaleResultsPrompt([](const QString&) { return QMessageBox::No; });
  const std::filesystem::path csv = studio.capture.dir / "old.csv";
  REQUIRE(studio.window.exportTakes(csv, exporter::ExportFormat::csv));
  CHECK_FALSE(studio.window.processJob()->isRunning());
  CHECK(studio.window.statusBar()->currentMessage().contains("out of date"));
  studio.window.setStaleResultsPrompt([](const QString&) { return QMessageBox::Cancel; });
  CHECK_FALSE(
      studio.window.exportTakes(studio.capture.dir / "none.csv", exporter::ExportFormat::csv));
  CHECK_FALSE(std::filesystem::exists(studio.capture.dir / "none.csv"));
}

TEST_CASE("Process all takes asks for its output folder once and keeps it in the project") {
  test::TrackedStudio studio;
  int asked = 0;
  const std::filesystem::path out = studio.capture.dir / "chosen";
  studio.window.setOutputFolderPrompt([&] {
    ++asked;
    return QString::fromStdString(out.string());
  });
  REQUIRE(studio.window.saveProjectAs(studio.capture.project));
  studio.window.processAllTakes();
  studio.window.processJob()->wait();
  CHECK(asked == 1);
  CHECK(std::filesystem::exists(out / "studio_test.ilmeanim"));
  CHECK(pipeline::loadProject(studio.capture.project).output_dir == out);
  studio.window.processAllTakes();
  studio.window.processJob()->wait();
  CHECK(asked == 1);
  // Cancelled: nothing processed.
  test::TrackedStudio other;
  other.window.setOutputFolderPrompt([] { return QString(); });
  REQUIRE(other.window.saveProjectAs(other.capture.project));
  other.window.processAllTakes();
  CHECK_FALSE(other.window.processJob()->isRunning());
}

TEST_CASE("without takes, the take Process all takes makes leaves the calibration poses out") {
  // Poses at 4, 6 and 8 s in a 60 s recording: the take starts after the last one is held.
  const pipeline::Take take = studio::takeAfterCalibration({4000, 6000, 8000}, 60000);
  CHECK(take.name == "full");
  CHECK(take.start_ms == 8000 + studio::kCalibrationHoldMs);
  CHECK(take.end_ms == 60000);
  // Poses at the very end leave too little: the whole recording.
  const pipeline::Take whole = studio::takeAfterCalibration({1000, 2000, 59500}, 60000);
  CHECK(whole.start_ms == 0);
  CHECK(whole.end_ms == 60000);
}

TEST_CASE("a failed calibration lists every missing marker of every expression at once") {
  test::TrackedStudio studio;
  studio::StudioDocument& doc = *studio.window.document();
  const markers::Calibration good = *doc.calibration();
  // Only the upper half of the face is searched: the markers below it are missing everywhere.
  std::vector<double> ys;
  for (const auto& m : good.at(Expression::neutral).markers) ys.push_back(m.y);
  std::sort(ys.begin(), ys.end());
  const double cut = (ys[ys.size() / 2 - 1] + ys[ys.size() / 2]) / 2.0;
  markers::DetectorOptions upper = doc.detectorOptions();
  upper.roi = markers::RegionOfInterest{0, 0, 640, static_cast<int>(cut)};
  doc.setDetectorOptions(upper);
  studio.window.calibratePane()->calibrate();
  studio.window.calibratePane()->job()->wait();
  const QString text = studio.window.calibratePane()->resultText();
  INFO(text.toStdString());
  CHECK(text.startsWith("Calibration failed"));
  CHECK_FALSE(text.contains("--"));  // the studio's words, not the command line's
  const studio::MissingMarkers& missing = studio.window.calibratePane()->expectedMarkers();
  std::set<std::string> below;
  const auto ids = good.layout.ids();
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (good.at(Expression::neutral).markers[i].y > cut + 15.0) below.insert(ids[i]);
  }
  REQUIRE_FALSE(below.empty());
  for (Expression e : markers::kExpressions) {
    std::set<std::string> listed;
    for (const studio::MissingMarker& m : missing) {
      if (m.expression == e) listed.insert(m.marker);
    }
    for (const std::string& id : below) {
      INFO("expression " << static_cast<int>(e) << ", marker " << id);
      CHECK(listed.count(id) == 1);
      CHECK(text.contains(QString::fromStdString(id)));
    }
  }
  CHECK(text.contains("neutral"));
  CHECK(text.contains("minimum"));
  CHECK(text.contains("maximum"));
  // The expected spots are drawn on an expression's frame.
  doc.setTimeMs(doc.expressionTimesMs()[0]);
  int dashed = 0;
  for (const studio::FrameMark& mark : studio.window.calibratePane()->frameView()->marks()) {
    dashed += mark.dashed;
  }
  CHECK(dashed == static_cast<int>(below.size()));
}

TEST_CASE("the Help menu shows the keyboard shortcuts and About") {
  test::studioApp();
  studio::MainWindow window;
  window.show();
  auto* shortcuts = window.findChild<QAction*>("actionShortcuts");
  REQUIRE(shortcuts != nullptr);
  shortcuts->trigger();
  auto* box = window.findChild<QMessageBox*>("shortcutsBox");
  REQUIRE(box != nullptr);
  CHECK(box->text().contains("Ctrl+wheel"));
  window.findChild<QAction*>("actionAbout")->trigger();
  CHECK(window.findChild<QMessageBox*>("aboutBox") != nullptr);
}

TEST_CASE("Save As renames a project whose name the studio made") {
  test::StudioCapture capture;
  studio::MainWindow window;
  REQUIRE(window.newProjectFromVideo(capture.video));
  CHECK(window.document()->displayName() == "capture");
  REQUIRE(window.saveProjectAs(capture.dir / "helmet day one.json"));
  CHECK(window.document()->displayName() == "helmet day one");
  CHECK(window.windowTitle().contains("helmet day one"));
}

TEST_CASE("the preview's video inset shows the frame with the markers beside the character") {
  test::TrackedStudio studio;
  studio::PreviewPane& preview = *studio.window.previewPane();
  preview.setRenderSize(480, 360);
  const QImage plain = preview.image();
  auto* inset = preview.findChild<QCheckBox*>("videoInset");
  REQUIRE(inset != nullptr);
  inset->setChecked(true);
  const QImage shown = preview.image();
  REQUIRE(shown.size() == plain.size());
  // The lower left third holds the video; the upper right is the character as before.
  int changed_inset = 0;
  for (int y = 300; y < 350; ++y) {
    for (int x = 10; x < 150; ++x) changed_inset += shown.pixel(x, y) != plain.pixel(x, y);
  }
  CHECK(changed_inset > 1000);
  CHECK(shown.copy(300, 0, 180, 150) == plain.copy(300, 0, 180, 150));
}

TEST_CASE("the timeline shows the recording's audio as a waveform") {
  test::StudioCapture capture;
  studio::MainWindow window;
  REQUIRE(window.openProject(capture.project));
  studio::TimelineWidget& timeline = *window.timeline();
  if (timeline.audioJob()->isRunning()) timeline.audioJob()->wait();
  REQUIRE(window.document()->videoInfo().has_audio);  // the synthetic capture speaks
  const std::vector<float>& envelope = timeline.envelope();
  REQUIRE_FALSE(envelope.empty());
  const auto expected =
      window.document()->videoInfo().duration_ms / studio::TimelineWidget::kEnvelopeStepMs;
  CHECK(std::abs(static_cast<std::int64_t>(envelope.size()) - expected) <= 5);
  CHECK(*std::max_element(envelope.begin(), envelope.end()) > 0.01f);
}

TEST_CASE("the wheel zooms the calibrate frame at the mouse and Fit shows it whole") {
  test::StudioCapture capture;
  studio::MainWindow window;
  window.show();
  REQUIRE(window.openProject(capture.project));
  studio::FrameView& view = *window.calibratePane()->frameView();
  view.resize(640, 360);
  const QPointF at(400, 150);
  const auto before = view.framePixelAt(at);
  REQUIRE(before.has_value());
  wheel(&view, at, 3, Qt::NoModifier);
  CHECK(view.zoom() > 1.9);
  const auto after = view.framePixelAt(at);
  REQUIRE(after.has_value());
  CHECK(std::abs(after->x() - before->x()) < 1.0);  // the pixel under the mouse stays
  CHECK(std::abs(after->y() - before->y()) < 1.0);
  view.fitToView();
  CHECK(view.zoom() == 1.0);
}
