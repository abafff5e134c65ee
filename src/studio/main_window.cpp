#include "ilme/studio/main_window.hpp"

#include <QApplication>
#include <QDockWidget>
#include <QLabel>
#include <QMenuBar>
#include <QSlider>
#include <QSplitter>
#include <QStatusBar>
#include <QTabWidget>
#include <QVBoxLayout>

#include "ilme/studio/studio.hpp"

namespace ilme::studio {

namespace {

QWidget* makePane(const QString& title, const QString& what) {
  auto* pane = new QWidget;
  pane->setObjectName(title.toLower() + "Pane");
  auto* layout = new QVBoxLayout(pane);
  auto* heading = new QLabel("<h3>" + title + "</h3><p>" + what + "</p>");
  heading->setWordWrap(true);
  layout->addWidget(heading);
  layout->addStretch();
  return pane;
}

}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setWindowTitle("Ilme studio");
  resize(1280, 800);

  auto* file_menu = menuBar()->addMenu("&File");
  file_menu->addAction("&Quit", QKeySequence::Quit, qApp, &QApplication::quit);

  panes_ = new QTabWidget;
  panes_->setObjectName("panes");
  panes_->addTab(makePane("Calibrate", "Pick the neutral, minimum and maximum expressions, tune "
                                       "the threshold and confirm each marker."),
                 "Calibrate");
  panes_->addTab(makePane("Track", "Track every marker through the clip and review lost spans."),
                 "Track");
  panes_->addTab(makePane("Filter", "Smooth and normalize marker and head motion."), "Filter");
  panes_->addTab(makePane("Map", "Map normalized motion onto the character's bones with "
                                 "ControlSticks and per-bone scales."),
                 "Map");

  auto* preview = makePane("Preview", "The animated character against the audio.");
  auto* split = new QSplitter(Qt::Horizontal);
  split->addWidget(panes_);
  split->addWidget(preview);
  split->setStretchFactor(0, 1);
  split->setStretchFactor(1, 2);

  auto* timeline = new QSlider(Qt::Horizontal);
  timeline->setObjectName("timeline");
  auto* central = new QWidget;
  auto* layout = new QVBoxLayout(central);
  layout->addWidget(split, 1);
  layout->addWidget(timeline);
  setCentralWidget(central);
  statusBar()->showMessage("Open a project or a capture to begin.");
}

int runStudio(int argc, char** argv) {
  QApplication application(argc, argv);
  QApplication::setApplicationName("Ilme");
  MainWindow window;
  window.show();
  return application.exec();
}

}  // namespace ilme::studio
