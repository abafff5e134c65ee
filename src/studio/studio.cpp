#include "ilme/studio/studio.hpp"

#include <QApplication>
#include <QElapsedTimer>
#include <QStatusBar>
#include <QTabWidget>
#include <QTimer>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>

#include "ilme/studio/background_job.hpp"
#include "ilme/studio/head_loader.hpp"
#include "ilme/studio/main_window.hpp"
#include "ilme/studio/studio_document.hpp"

namespace ilme::studio {

namespace {

struct StudioArguments {
  std::string project;
  std::string video;
  std::string tab;
  std::optional<double> time_s;
  std::string screenshot;
  std::string test_correct;  // FRAME,MARKER,X,Y: the recovery test's edit (not in the usage)
  bool help = false;
  std::string error;  // a usage error, empty when the arguments are fine
};

// A file the studio opens as a video rather than a project, by its extension.
bool isVideoFile(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* video : {".mp4", ".mov", ".m4v", ".mkv", ".webm", ".avi", ".3gp"}) {
    if (ext == video) return true;
  }
  return false;
}

StudioArguments parseArguments(int argc, char** argv) {
  StudioArguments a;
  int i = 1;
  if (i < argc && std::string(argv[i]) == "studio") ++i;
  for (; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) {
        a.error = arg + " needs a value";
        return;
      }
      out = argv[++i];
    };
    if (arg == "-h" || arg == "--help") {
      a.help = true;
    } else if (arg == "--project") {
      value(a.project);
    } else if (arg == "--video") {
      value(a.video);
    } else if (arg == "--tab") {
      value(a.tab);
    } else if (arg == "--test-correct") {
      value(a.test_correct);
    } else if (arg == "--screenshot") {
      value(a.screenshot);
    } else if (arg == "--time") {
      std::string text;
      value(text);
      try {
        a.time_s = std::stod(text);
      } catch (const std::exception&) {
        a.error = "--time '" + text + "' must be a number of seconds";
      }
    } else if (!arg.empty() && arg[0] != '-' && a.project.empty() && a.video.empty()) {
      // `ilme studio shoot.json`, or a video (the desktop's "Open with"): a new project on it.
      (isVideoFile(arg) ? a.video : a.project) = arg;
    } else {
      a.error = "unknown option '" + arg + "'";
    }
    if (!a.error.empty()) break;
  }
  return a;
}

}  // namespace

std::string studioUsage() {
  return "Usage: ilme studio [PROJECT.json | VIDEO] [OPTIONS]\n\n"
         "Opens the studio: calibrate, track, filter and map a capture, and preview the animated\n"
         "head against the audio (docs/studio.md). 'ilme' without a command does the same.\n\n"
         "Options:\n"
         "  --project FILE     open this project (the same as giving PROJECT.json)\n"
         "  --video FILE       start a new project on this video (the same as giving a .mp4,\n"
         "                     .mov, .m4v, .mkv, .webm, .avi or .3gp file)\n"
         "  --tab NAME         show this pane first: calibrate, track, filter or map\n"
         "  --time S           put the cursor at S seconds\n"
         "  --screenshot FILE  save the window as a PNG once shown, then quit\n"
         "  -h, --help         show this help\n";
}

int runStudio(int argc, char** argv) {
  const StudioArguments args = parseArguments(argc, argv);
  if (args.help) {
    std::cout << studioUsage();
    return 0;
  }
  if (!args.error.empty()) {
    std::cerr << "ilme studio: " << args.error << "\nSee 'ilme studio --help'.\n";
    return 2;
  }
  QApplication application(argc, argv);
  QApplication::setOrganizationName("Ilme");
  QApplication::setApplicationName("Ilme studio");
  MainWindow window;
  window.show();
  bool opened = true;
  if (!args.project.empty()) opened = window.openProject(args.project);
  if (!args.video.empty()) opened = window.newProjectFromVideo(args.video);
  // A new project that was never saved, left by a crash or kill: offered at a plain start.
  if (args.project.empty() && args.video.empty() && args.screenshot.empty()) {
    window.offerUnsavedRecovery();
  }
  if (!args.tab.empty()) {
    for (int t = 0; t < window.panes()->count(); ++t) {
      if (window.panes()->tabText(t).compare(QString::fromStdString(args.tab),
                                             Qt::CaseInsensitive) == 0) {
        window.panes()->setCurrentIndex(t);
      }
    }
  }
  if (args.time_s) window.document()->setTimeMs(std::llround(*args.time_s * 1000.0));
  // The recovery test (tests/studio/review_test.cpp) makes one correction, says so and waits to
  // be killed.
  if (!args.test_correct.empty() && opened) {
    const QStringList parts = QString::fromStdString(args.test_correct).split(',');
    if (parts.size() == 4) {
      try {
        window.document()->correct({{parts[0].toLongLong(), parts[1].toStdString(), false,
                                     parts[2].toDouble(), parts[3].toDouble()}});
        std::cout << "edited" << std::endl;
      } catch (const std::exception& error) {
        std::cerr << "ilme studio: " << error.what() << std::endl;
      }
    }
  }
  if (!args.screenshot.empty()) {
    // Once the window has settled and the head estimation (if any) is done, or after 20 s.
    auto* poll = new QTimer(&window);
    QElapsedTimer waited;
    waited.start();
    QObject::connect(poll, &QTimer::timeout, &window, [&, poll, waited] {
      const bool settled = waited.elapsed() > 600 && !window.headLoader()->job()->isRunning();
      if (!settled && waited.elapsed() < 20000) return;
      poll->stop();
      const bool saved = window.grab().save(QString::fromStdString(args.screenshot), "PNG");
      if (!saved) std::cerr << "ilme studio: cannot write " << args.screenshot << '\n';
      window.document()->close();  // a screenshot never asks about unsaved changes
      application.exit(saved && opened ? 0 : 1);
    });
    poll->start(100);
  }
  return application.exec();
}

}  // namespace ilme::studio
