#include "ilme/studio/main_window.hpp"

#include <QApplication>
#include <QKeyEvent>
#include <QSettings>
#include <QTabWidget>
#include <catch2/catch.hpp>

#include "ilme/pipeline/project.hpp"
#include "ilme/studio/calibrate_pane.hpp"
#include "ilme/studio/frame_view.hpp"
#include "ilme/studio/studio_document.hpp"
#include "ilme/studio/timeline_widget.hpp"
#include "studio_fixture.hpp"

using namespace ilme;
using ilme::studio::MainWindow;

TEST_CASE("the studio window shows the panes in the order an animator works through them") {
  test::studioApp();
  MainWindow window;
  window.show();
  QTabWidget* panes = window.panes();
  REQUIRE(panes != nullptr);
  REQUIRE(panes->count() == 4);
  CHECK(panes->tabText(0) == "Calibrate");
  CHECK(panes->tabText(1) == "Track");
  CHECK(panes->tabText(2) == "Filter");
  CHECK(panes->tabText(3) == "Map");
  CHECK(window.findChild<QWidget*>("previewPane") != nullptr);
  CHECK(window.findChild<QWidget*>("timeline") != nullptr);
  const QImage shot = window.grab().toImage();
  CHECK(shot.width() > 0);
}

TEST_CASE("opening a project fills the document, the title and the calibrate pane") {
  test::StudioCapture capture;
  MainWindow window;
  window.show();
  REQUIRE(window.openProject(capture.project));
  const studio::StudioDocument& doc = *window.document();
  CHECK(doc.hasProject());
  CHECK(doc.project().sources.video == capture.video);
  CHECK(doc.videoInfo().width == 640);
  CHECK(doc.frameTimesMs().size() == 90);
  CHECK_FALSE(doc.isModified());
  CHECK(window.windowTitle().contains("studio test"));
  CHECK_FALSE(window.isWindowModified());
  CHECK(window.calibratePane()->frameView()->image().width() == 640);
}

TEST_CASE("an opened project is first in Open recent") {
  test::StudioCapture capture;
  MainWindow window;
  REQUIRE(window.openProject(capture.project));
  const QStringList recent = QSettings().value("recent_projects").toStringList();
  REQUIRE_FALSE(recent.isEmpty());
  CHECK(recent.front().toStdString() == capture.project.string());
}

TEST_CASE("a project that cannot be opened is refused naming the file") {
  test::StudioCapture capture;
  test::writeText(capture.dir / "broken.json", "{ not json");
  MainWindow window;
  CHECK_FALSE(window.openProject(capture.dir / "broken.json"));
  CHECK(window.lastError().contains("broken.json"));
  CHECK_FALSE(window.document()->hasProject());
}

TEST_CASE("a damaged calibration beside a project still opens it and says what to do") {
  test::StudioCapture capture;
  test::writeText(capture.dir / "calibration.json", "{\"format\": \"something else\"}");
  MainWindow window;
  REQUIRE(window.openProject(capture.project));
  CHECK(window.document()->hasProject());
  CHECK_FALSE(window.document()->calibration().has_value());
  CHECK(window.lastError().contains("calibration.json"));
  CHECK(window.lastError().contains("calibrate again"));
}

TEST_CASE("moving the timeline moves the one cursor and changes the frame the panes show") {
  test::StudioCapture capture;
  MainWindow window;
  window.show();
  REQUIRE(window.openProject(capture.project));
  studio::StudioDocument& doc = *window.document();
  const QImage first = window.calibratePane()->frameView()->image();
  QKeyEvent right(QEvent::KeyPress, Qt::Key_PageDown, Qt::NoModifier);
  QApplication::sendEvent(window.timeline(), &right);
  CHECK(doc.timeMs() == 1000);
  CHECK(doc.currentFrame().time_ms == 1000);
  CHECK(window.calibratePane()->frameView()->image() != first);
  doc.setTimeMs(1013);  // between frames: the cursor snaps to the frame shown then
  CHECK(doc.timeMs() == 1000);
}

TEST_CASE("a new project from a video is unsaved and modified until saved") {
  test::StudioCapture capture;
  MainWindow window;
  REQUIRE(window.newProjectFromVideo(capture.video));
  CHECK(window.document()->isModified());
  CHECK(window.isWindowModified());
  CHECK_FALSE(window.document()->hasFile());
  REQUIRE(window.saveProjectAs(capture.dir / "new.json"));
  CHECK_FALSE(window.isWindowModified());
  const pipeline::Project back = pipeline::loadProject(capture.dir / "new.json");
  CHECK(back.sources.video == capture.video);
  CHECK(back.calibration == capture.dir / "calibration.json");
}

TEST_CASE("saving writes a project that loadProject reads back equal") {
  test::StudioCapture capture;
  MainWindow window;
  REQUIRE(window.openProject(capture.project));
  pipeline::MarkerFilterSettings filters = window.document()->filterSettings();
  filters.smoothing = pipeline::Smoothing::moving_average;
  filters.moving_average_window = 3;
  window.document()->setFilterSettings(filters);
  CHECK(window.isWindowModified());
  REQUIRE(window.saveProjectAs(capture.dir / "saved.json"));
  const pipeline::Project saved = pipeline::loadProject(capture.dir / "saved.json");
  const pipeline::Project& held = window.document()->project();
  CHECK(saved.file == held.file);
  CHECK(saved.name == held.name);
  CHECK(saved.sources.video == held.sources.video);
  CHECK(saved.calibration == held.calibration);
  CHECK(saved.rig == held.rig);
  CHECK(saved.filters.smoothing == pipeline::Smoothing::moving_average);
  CHECK(saved.filters.moving_average_window == 3);
  CHECK(saved.head.offset_ms == held.head.offset_ms);
}

TEST_CASE("closing with unsaved changes asks, and Cancel keeps the project open") {
  test::StudioCapture capture;
  MainWindow window;
  window.show();
  REQUIRE(window.openProject(capture.project));
  int asked = 0;
  window.setUnsavedChangesPrompt([&] {
    ++asked;
    return QMessageBox::Cancel;
  });
  CHECK(window.close());  // nothing changed: no question
  CHECK(asked == 0);
  window.show();
  pipeline::MarkerFilterSettings filters = window.document()->filterSettings();
  filters.smoothing = pipeline::Smoothing::none;
  window.document()->setFilterSettings(filters);
  CHECK_FALSE(window.close());
  CHECK(asked == 1);
  CHECK(window.isVisible());
  window.setUnsavedChangesPrompt([] { return QMessageBox::Discard; });
  CHECK(window.close());
}

TEST_CASE("a calibration of another video size beside a new project is not used") {
  test::StudioCapture capture;
  markers::Calibration other = markers::calibrateVideo(capture.video, capture.calibrateOptions());
  other.video_width = 1280;
  other.video_height = 720;
  const std::filesystem::path folder = capture.dir / "other";
  std::filesystem::create_directories(folder);
  std::filesystem::copy_file(capture.video, folder / "capture.mp4");
  markers::writeCalibration(other, folder / "calibration.json");
  MainWindow window;
  REQUIRE(window.newProjectFromVideo(folder / "capture.mp4"));
  CHECK_FALSE(window.document()->calibration().has_value());
  CHECK(window.lastError().contains("calibrate again"));
}

TEST_CASE("the timeline shows the project's takes") {
  test::StudioCapture capture;
  pipeline::Project project = pipeline::loadProject(capture.project);
  project.inline_cuts.takes = {{"hello", 400, 1500}, {"laugh", 2000, 3400}};
  pipeline::saveProject(project, capture.project);
  MainWindow window;
  REQUIRE(window.openProject(capture.project));
  const auto& takes = window.timeline()->takes();
  REQUIRE(takes.size() == 2);
  CHECK(takes[1].name == "laugh");
  CHECK(takes[1].start_ms == 2000);
}
