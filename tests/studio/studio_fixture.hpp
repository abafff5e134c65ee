// What the studio tests share: one QApplication per test process (offscreen, with QSettings in
// test mode); a small synthetic capture (640x360, 3.6 s, seed 5, sensor log, rendered once) with a
// project file on it in a TempDir per test case; and a window on it, calibrated and tracked.
#pragma once

#include <QApplication>
#include <QMouseEvent>
#include <QPointF>
#include <QStandardPaths>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <string>

#include "ilme/markers/calibrate_video.hpp"
#include "ilme/model/clip.hpp"
#include "ilme/pipeline/project.hpp"
#include "ilme/studio/background_job.hpp"
#include "ilme/studio/calibrate_pane.hpp"
#include "ilme/studio/main_window.hpp"
#include "ilme/studio/studio_document.hpp"
#include "ilme/studio/track_pane.hpp"
#include "ilme/synth/capture.hpp"
#include "ilme/synth/script.hpp"
#include "test_support.hpp"

namespace ilme::test {

inline QApplication& studioApp() {
  static int argc = 1;
  static char name[] = "test_studio";
  static char* argv[] = {name, nullptr};
  static QApplication* application = [] {
    QStandardPaths::setTestModeEnabled(true);
    // Recoveries of never-saved projects go to a temp folder of this process, not the user's.
    qputenv("ILME_RECOVERY_DIR",
            QByteArray::fromStdString((std::filesystem::temp_directory_path() /
                                       ("ilme-studio-test-recovery-" +
                                        std::to_string(QCoreApplication::applicationPid())))
                                          .string()));
    auto* app = new QApplication(argc, argv);
    QApplication::setOrganizationName("Ilme");
    QApplication::setApplicationName("Ilme studio test");
    return app;
  }();
  return *application;
}

// The capture for these options, rendered once per build into the temp folder and shared by
// every test process (read only: projects, calibrations and tracks go to each test's TempDir).
// The folder's name carries the `ilme` binary's build time, which changes whenever any layer (the
// synth layer included) does. A process renders into its own folder and renames it into place, so
// parallel tests never see a half-written capture.
inline std::filesystem::path sharedCapture(const synth::CaptureOptions& options) {
  namespace fs = std::filesystem;
  const auto build = fs::last_write_time(ILME_BINARY).time_since_epoch().count();
  const fs::path folder = fs::temp_directory_path() /
                          ("ilme-studio-test-capture-" + std::to_string(options.seed) + "-" +
                           std::to_string(options.width) + "x" + std::to_string(options.height) +
                           (options.sensors ? "-sensors-" : "-") + std::to_string(build));
  if (fs::exists(folder / "capture.mp4")) return folder;
  TempDir scratch;
  synth::generateCapture(options, scratch / "capture");
  std::error_code ec;
  fs::rename(scratch / "capture", folder, ec);  // fails harmlessly when another test won
  return folder;
}

struct StudioCapture {
  TempDir dir;
  std::filesystem::path video;
  std::filesystem::path project;  // project.json beside the capture (calibration not made yet)
  std::array<std::int64_t, 3> times_ms{};  // neutral, min, max from the capture's script
  synth::CaptureOptions options;

  StudioCapture() {
    studioApp();
    options.seed = 5;
    options.duration_s = 3.6;
    options.width = 640;
    options.height = 360;
    options.fps = 25;
    const std::filesystem::path folder = sharedCapture(options);
    video = folder / "capture.mp4";
    const synth::CaptureScript script(options.seed, options.duration_s);
    for (const auto& pose : script.calibration()) {
      const std::string name = pose.name;
      const std::size_t i = name == "neutral" ? 0 : name == "min" ? 1 : 2;
      times_ms[i] = static_cast<std::int64_t>(std::llround(pose.time_s * 1000.0));
    }
    pipeline::Project p;
    p.name = "studio test";
    p.sources.video = video;  // shared, read only
    p.sources.sensors = {folder / "sensors.csv"};
    p.head.offset_ms = options.sensor_lead_ms;
    p.calibration = dir / "calibration.json";
    project = dir / "project.json";
    pipeline::saveProject(p, project);
  }

  markers::CalibrateVideoOptions calibrateOptions() const {
    markers::CalibrateVideoOptions o;
    o.layout = synth::captureLayout(options);
    o.times_ms = times_ms;
    return o;
  }
};

// A window on the capture's project, calibrated and tracked through its panes.
struct TrackedStudio {
  StudioCapture capture;
  studio::MainWindow window;

  TrackedStudio() {
    // Process all takes asks for its output folder the first time: the folder beside the project.
    window.setOutputFolderPrompt(
        [this] { return QString::fromStdString((capture.dir / "project-out").string()); });
    REQUIRE(window.openProject(capture.project));
    for (markers::Expression e : markers::kExpressions) {
      window.document()->setExpressionTimeMs(e, capture.times_ms[static_cast<std::size_t>(e)]);
    }
    window.calibratePane()->calibrate();
    window.calibratePane()->job()->wait();
    REQUIRE(window.document()->calibration().has_value());
    REQUIRE(window.trackPane()->track());
    window.trackPane()->job()->wait();
    INFO(window.trackPane()->summaryText().toStdString());
    REQUIRE(window.document()->hasTracks());
  }
};

// A mouse event sent to `widget` at `at` (widget coordinates).
inline void mouse(QWidget* widget, QEvent::Type type, QPointF at, Qt::MouseButton button,
                  Qt::MouseButtons held, Qt::KeyboardModifiers modifiers) {
  QMouseEvent event(type, at, widget->mapToGlobal(at), button, held, modifiers);
  QApplication::sendEvent(widget, &event);
}

// A left-button drag from `from` to `to` in four moves, `modifiers` held after the press.
inline void drag(QWidget* widget, QPointF from, QPointF to, Qt::KeyboardModifiers modifiers) {
  mouse(widget, QEvent::MouseButtonPress, from, Qt::LeftButton, Qt::LeftButton, Qt::NoModifier);
  for (int i = 1; i <= 4; ++i) {
    mouse(widget, QEvent::MouseMove, from + (to - from) * (i / 4.0), Qt::NoButton, Qt::LeftButton,
          modifiers);
  }
  mouse(widget, QEvent::MouseButtonRelease, to, Qt::LeftButton, Qt::NoButton, modifiers);
}

// A marker's image position in a tracks clip.
inline QPointF markerAt(const Clip& tracks, std::size_t frame, std::size_t marker) {
  return {tracks[frame].values[marker * 3], tracks[frame].values[marker * 3 + 1]};
}

}  // namespace ilme::test
