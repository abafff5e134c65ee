#include "ilme/studio/main_window.hpp"

#include <QApplication>
#include <QCloseEvent>
#include <QDateTime>
#include <QDesktopServices>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QInputDialog>
#include <QLabel>
#include <QLineEdit>
#include <QMenuBar>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QSignalBlocker>
#include <QSlider>
#include <QSplitter>
#include <QStatusBar>
#include <QTabWidget>
#include <QToolButton>
#include <QUndoStack>
#include <QUndoView>
#include <QUrl>
#include <algorithm>
#include <cmath>

#include "ilme/animation/animation_file.hpp"
#include "ilme/export/character_export.hpp"
#include "ilme/model/assets.hpp"
#include "ilme/pipeline/process.hpp"
#include "ilme/studio/background_job.hpp"
#include "ilme/studio/calibrate_pane.hpp"
#include "ilme/studio/filter_pane.hpp"
#include "ilme/studio/head_loader.hpp"
#include "ilme/studio/map_pane.hpp"
#include "ilme/studio/preview_pane.hpp"
#include "ilme/studio/studio_document.hpp"
#include "ilme/studio/timeline_widget.hpp"
#include "ilme/studio/track_pane.hpp"
#include "ui_main_window.h"

namespace ilme::studio {

namespace fs = std::filesystem;

namespace {

constexpr int kMaxRecent = 8;

QString qpath(const fs::path& path) { return QString::fromStdString(path.string()); }
fs::path fspath(const QString& path) { return fs::path(path.toStdString()); }

// Where file dialogs start: the project's folder, else its video's, else the last one used.
QString projectFolder(const StudioDocument& document) {
  if (document.hasFile()) return qpath(document.file().parent_path());
  if (document.hasProject()) return qpath(document.project().sources.video.parent_path());
  return QSettings().value("folders/project").toString();
}

// docs/studio.md as installed (PREFIX/share/doc/ilme, beside PREFIX/share/ilme/assets), else the
// source tree's name for it.
fs::path studioDocsPath() {
  std::error_code ec;
  const fs::path assets = assetsDir();
  if (!assets.empty()) {
    const fs::path installed = assets.parent_path().parent_path() / "doc" / "ilme" / "studio.md";
    if (fs::exists(installed, ec)) return installed;
  }
  return "docs/studio.md";
}

}  // namespace

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent),
      document_(new StudioDocument(this)),
      ui_(std::make_unique<Ui::MainWindow>()),
      process_job_(new BackgroundJob(this)) {
  ui_->setupUi(this);
  panes_ = ui_->panes;
  calibrate_ = ui_->calibratePane;
  track_ = ui_->trackPane;
  filter_ = ui_->filterPane;
  map_ = ui_->mapPane;
  preview_ = ui_->previewPane;
  timeline_ = ui_->timeline;
  time_label_ = ui_->timeLabel;
  recent_menu_ = ui_->menuRecent;
  export_action_ = ui_->actionExport;
  for (auto* pane : std::initializer_list<QWidget*>{calibrate_, track_, filter_, map_}) {
    pane->setAutoFillBackground(false);
  }
  calibrate_->setDocument(document_);
  track_->setDocument(document_);
  filter_->setDocument(document_);
  map_->setDocument(document_);
  preview_->setDocument(document_);
  timeline_->setDocument(document_);
  ui_->mainSplitter->setStretchFactor(0, 3);
  ui_->mainSplitter->setStretchFactor(1, 2);

  process_progress_ = new QProgressBar;
  process_progress_->setMaximumWidth(260);
  process_progress_->setVisible(false);
  process_cancel_ = new QPushButton(tr("Cancel"));
  process_cancel_->setVisible(false);
  statusBar()->addPermanentWidget(process_progress_);
  statusBar()->addPermanentWidget(process_cancel_);
  connect(process_cancel_, &QPushButton::clicked, process_job_, &BackgroundJob::cancel);
  connect(process_job_, &BackgroundJob::progress, this, &MainWindow::showJobProgress);

  buildMenus();
  wireTimeline();
  connect(document_, &StudioDocument::modifiedChanged, this, &MainWindow::updateTitle);
  connect(document_, &StudioDocument::projectChanged, this, [this] {
    updateTitle();
    updateTimeLabel();
    // Export what `ilme process` wrote for this project, if it has been processed before.
    animation_file_.clear();
    stale_on_open_.clear();
    processed_version_ = document_->inputsVersion();
    if (document_->hasProject() && !document_->project().file.empty()) {
      const fs::path processed = pipeline::defaultAnimationFile(document_->project());
      if (fs::exists(processed)) {
        animation_file_ = processed;
        std::error_code ec;
        const auto made = fs::last_write_time(processed, ec);
        const std::pair<fs::path, const char*> inputs[] = {
            {document_->project().file, QT_TR_NOOP("the project file")},
            {document_->calibrationPath(), QT_TR_NOOP("the calibration")},
            {document_->tracksPath(), QT_TR_NOOP("the tracks")}};
        for (const auto& [file, what] : inputs) {
          std::error_code missing;
          if (!ec && fs::exists(file, missing) && fs::last_write_time(file, missing) > made) {
            stale_on_open_ = tr("%1 is newer than the processed animation").arg(tr(what));
            break;
          }
        }
      }
    }
    export_action_->setEnabled(!animation_file_.empty());
    ui_->actionExportCharacter->setEnabled(document_->character() != nullptr &&
                                           !animation_file_.empty());
  });
  connect(document_, &StudioDocument::timeChanged, this, &MainWindow::updateTimeLabel);
  connect(document_, &StudioDocument::problem, this, [this](const QString& text) {
    showError(tr("Cannot show this part of the project"), text);
  });
  auto show_message = [this](const QString& text) { statusBar()->showMessage(text, 8000); };
  connect(calibrate_, &CalibratePane::message, this, show_message);
  connect(track_, &TrackPane::message, this, show_message);
  connect(map_, &MapPane::message, this, show_message);
  connect(preview_, &PreviewPane::message, this, show_message);
  connect(timeline_, &TimelineWidget::message, this, show_message);
  preview_->setStaleCheck([this] { return staleReason(); });
  head_ = new HeadLoader(document_, this);
  connect(head_, &HeadLoader::message, this, show_message);
  // Under the head's status line: where the head rotation is less sure, as the summary says.
  head_cautions_ = new QLabel;
  head_cautions_->setObjectName("headCautions");
  head_cautions_->setWordWrap(true);
  head_cautions_->setStyleSheet("color: #d09030;");
  head_cautions_->setVisible(false);
  statusBar()->addPermanentWidget(head_cautions_, 1);
  connect(head_, &HeadLoader::cautionsChanged, this, [this](const QStringList& cautions) {
    head_cautions_->setText(cautions.join("\n"));
    head_cautions_->setToolTip(head_->statusText() + "\n" + cautions.join("\n"));
    head_cautions_->setVisible(!cautions.isEmpty());
  });
  connect(head_, &HeadLoader::failed, this, [this](const QString& text) {
    showError(tr("Cannot estimate the head rotation"),
              text + "\n" +
                  tr("The face still animates; fix or remove the sensor log in the "
                     "project."));
  });
  restoreLayout();
  updateTitle();
  updateTimeLabel();
  statusBar()->showMessage(tr("Open a project or make one from a video (File menu) to begin."));
}

MainWindow::~MainWindow() = default;

// The window's size and place and the splitter between the panes and the preview, as the user
// left them.
void MainWindow::restoreLayout() {
  QSettings settings;
  if (!restoreGeometry(settings.value("window/geometry").toByteArray())) resize(1440, 900);
  ui_->mainSplitter->restoreState(settings.value("window/splitter").toByteArray());
  panes_->setCurrentIndex(std::clamp(settings.value("window/pane", 0).toInt(), 0, 3));
}

void MainWindow::saveLayout() {
  QSettings settings;
  settings.setValue("window/geometry", saveGeometry());
  settings.setValue("window/splitter", ui_->mainSplitter->saveState());
  settings.setValue("window/pane", panes_->currentIndex());
}

// Edit: Undo (Ctrl+Z), Redo (Ctrl+Shift+Z) and the history of edits (a dock with a QUndoView;
// clicking an entry goes back or forward to it).
void MainWindow::buildEditMenu() {
  QUndoStack* stack = document_->undoStack();
  QMenu* edit = new QMenu(tr("&Edit"), this);
  edit->setObjectName("menuEdit");
  ui_->menubar->insertMenu(ui_->menuView->menuAction(), edit);
  undo_action_ = stack->createUndoAction(this, tr("&Undo"));
  undo_action_->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_Z));
  undo_action_->setObjectName("actionUndo");
  redo_action_ = stack->createRedoAction(this, tr("&Redo"));
  redo_action_->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z));
  redo_action_->setObjectName("actionRedo");
  edit->addAction(undo_action_);
  edit->addAction(redo_action_);
  edit->addSeparator();
  auto* dock = new QDockWidget(tr("History"), this);
  dock->setObjectName("historyDock");
  history_ = new QUndoView(stack, dock);
  history_->setEmptyLabel(tr("<as opened>"));
  dock->setWidget(history_);
  addDockWidget(Qt::RightDockWidgetArea, dock);
  dock->hide();
  QAction* history = dock->toggleViewAction();
  history->setText(tr("&History"));
  history->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_H));
  edit->addAction(history);
  // The shortcuts work wherever the focus is in the window.
  addAction(undo_action_);
  addAction(redo_action_);
}

void MainWindow::buildMenus() {
  buildEditMenu();
  connect(ui_->actionNew, &QAction::triggered, this, [this] {
    if (!maybeSave()) return;
    const QString video = QFileDialog::getOpenFileName(
        this, tr("New project from video"), QSettings().value("folders/video").toString(),
        tr("Videos (*.mp4 *.mov *.m4v *.mkv *.avi);;All (*)"));
    if (video.isEmpty()) return;
    QSettings().setValue("folders/video", QFileInfo(video).absolutePath());
    newProjectFromVideo(fspath(video));
  });
  connect(ui_->actionOpen, &QAction::triggered, this, [this] {
    if (!maybeSave()) return;
    const QString project = QFileDialog::getOpenFileName(
        this, tr("Open project"), QSettings().value("folders/project").toString(),
        tr("Ilme projects (*.json);;All (*)"));
    if (!project.isEmpty()) openProject(fspath(project));
  });
  connect(recent_menu_, &QMenu::aboutToShow, this, &MainWindow::fillRecentMenu);
  connect(ui_->actionSave, &QAction::triggered, this, [this] { save(); });
  connect(ui_->actionSaveAs, &QAction::triggered, this, [this] {
    const QString target = QFileDialog::getSaveFileName(
        this, tr("Save project as"), projectFolder(*document_), tr("Ilme projects (*.json)"));
    if (!target.isEmpty()) saveProjectAs(fspath(target));
  });
  connect(ui_->actionProcess, &QAction::triggered, this, &MainWindow::processAllTakes);
  connect(ui_->actionExport, &QAction::triggered, this, &MainWindow::chooseExport);
  export_action_->setEnabled(false);
  connect(ui_->actionLoadCharacter, &QAction::triggered, this, [this] {
    const QString file = QFileDialog::getOpenFileName(
        this, tr("Load character"),
        QSettings().value("folders/character", projectFolder(*document_)).toString(),
        tr("Characters (*.glb *.gltf *.vrm *.fbx *.dae);;All (*)"));
    if (file.isEmpty()) return;
    QSettings().setValue("folders/character", QFileInfo(file).absolutePath());
    loadCharacter(fspath(file));
  });
  connect(ui_->actionExportCharacter, &QAction::triggered, this, [this] {
    QString filter;
    const QString target = QFileDialog::getSaveFileName(
        this, tr("Export takes onto character"), projectFolder(*document_),
        tr("glTF binary, the character with every take (*.glb);;CSV of its bindings, every take "
           "(*.csv);;Live Link Face CSV of its bindings, one take (*.csv)"),
        &filter);
    if (target.isEmpty()) return;
    exporter::CharacterOutput format = exporter::CharacterOutput::glb;
    if (filter.startsWith("CSV")) format = exporter::CharacterOutput::channel_csv;
    std::string take;
    if (filter.startsWith("Live Link")) {
      format = exporter::CharacterOutput::livelink;
      const std::optional<std::string> chosen = chooseOneTake(tr("Export takes onto character"));
      if (!chosen) return;
      take = *chosen;
    }
    exportTakesOntoCharacter(fspath(target), take, format);
  });
  ui_->actionExportCharacter->setEnabled(false);
  connect(document_, &StudioDocument::characterChanged, this, [this] {
    ui_->actionExportCharacter->setEnabled(document_->character() != nullptr &&
                                           !animation_file_.empty());
  });
  connect(ui_->actionQuit, &QAction::triggered, this, &QWidget::close);
  connect(ui_->actionFrameHead, &QAction::triggered, preview_, &PreviewPane::frameHead);
  connect(ui_->actionResetLayout, &QAction::triggered, this, [this] {
    QSettings().remove("window");
    ui_->mainSplitter->setSizes({width() * 3 / 5, width() * 2 / 5});
    resize(1440, 900);
  });
  connect(ui_->actionShortcuts, &QAction::triggered, this, &MainWindow::showShortcuts);
  connect(ui_->actionDocs, &QAction::triggered, this, [this] {
    const QString docs = QString::fromStdString(studioDocsPath().string());
    if (!QDesktopServices::openUrl(QUrl::fromLocalFile(docs))) {
      statusBar()->showMessage(tr("The studio's documentation is %1").arg(docs), 15000);
    }
  });
  connect(ui_->actionAbout, &QAction::triggered, this, &MainWindow::showAbout);
}

void MainWindow::wireTimeline() {
  connect(ui_->previousSpan, &QToolButton::clicked, timeline_, &TimelineWidget::goToPreviousSpan);
  connect(ui_->nextSpan, &QToolButton::clicked, timeline_, &TimelineWidget::goToNextSpan);
  ui_->previousSpan->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Left));
  ui_->nextSpan->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Right));
  connect(ui_->timeBox, &QLineEdit::returnPressed, this, &MainWindow::goToTypedTime);
  connect(ui_->timelineFit, &QToolButton::clicked, timeline_, &TimelineWidget::fit);
  connect(ui_->timelineZoom, &QSlider::valueChanged, timeline_,
          [this](int value) { timeline_->setZoomLevel(value / 100.0); });
  connect(timeline_, &TimelineWidget::zoomChanged, this, [this](double level) {
    const QSignalBlocker quiet(ui_->timelineZoom);
    ui_->timelineZoom->setValue(static_cast<int>(std::lround(level * 100.0)));
  });
}

// "12.5", "12.5 s", "1:02.5" are times; "#310" or "f310" a frame (1-based, as the label shows).
void MainWindow::goToTypedTime() {
  if (!document_->hasProject()) return;
  QString text = ui_->timeBox->text().trimmed().toLower();
  bool ok = false;
  if (text.startsWith('#') || text.startsWith('f')) {
    const int frame = text.mid(1).trimmed().toInt(&ok);
    const auto& times = document_->frameTimesMs();
    if (ok && frame >= 1 && static_cast<std::size_t>(frame) <= times.size()) {
      document_->setTimeMs(times[static_cast<std::size_t>(frame - 1)]);
      return;
    }
    statusBar()->showMessage(tr("There is no frame %1: the recording has frames 1 to %2")
                                 .arg(text.mid(1))
                                 .arg(times.size()),
                             8000);
    return;
  }
  if (text.endsWith('s')) text.chop(1);
  double seconds = 0.0;
  const QStringList parts = text.trimmed().split(':');
  ok = !parts.isEmpty() && parts.size() <= 2;
  for (const QString& part : parts) {
    bool number = false;
    seconds = seconds * 60.0 + part.toDouble(&number);
    ok = ok && number;
  }
  if (!ok || seconds < 0.0) {
    statusBar()->showMessage(
        tr("'%1' is neither a time (12.5 or 1:02.5) nor a frame (#310)").arg(ui_->timeBox->text()),
        8000);
    return;
  }
  document_->setTimeMs(std::llround(seconds * 1000.0));
}

void MainWindow::showShortcuts() {
  const QString text = tr(
      "<table>"
      "<tr><td><b>Space</b></td><td>Play / Pause</td></tr>"
      "<tr><td><b>Left / Right</b></td><td>one frame back / on (timeline focused)</td></tr>"
      "<tr><td><b>Page Up / Down</b></td><td>one second back / on</td></tr>"
      "<tr><td><b>Home / End</b></td><td>the start / end</td></tr>"
      "<tr><td><b>Ctrl+Shift+Left / Right</b></td><td>previous / next span (take, "
      "calibration pose, lost or filled stretch)</td></tr>"
      "<tr><td><b>Ctrl+wheel</b></td><td>zoom the timeline at the mouse; the wheel alone "
      "scrolls it</td></tr>"
      "<tr><td><b>Drag with Shift</b></td><td>on the timeline: make a take; drag a take's edge "
      "to move it; double-click a take to name it; Delete removes the take at the cursor</td></tr>"
      "<tr><td><b>Ctrl+1 / 2 / 3</b></td><td>neutral / minimum / maximum expression at the "
      "cursor (Calibrate)</td></tr>"
      "<tr><td><b>Wheel, + / - / 0</b></td><td>zoom a frame view; middle or right drag "
      "pans</td></tr>"
      "<tr><td><b>F</b></td><td>frame the head in the preview; left drag orbits, middle drag "
      "pans, the wheel zooms</td></tr>"
      "<tr><td><b>Ctrl+Z / Ctrl+Shift+Z</b></td><td>undo / redo any edit; Ctrl+H shows the "
      "history</td></tr>"
      "<tr><td><b>Drag a marker</b></td><td>Track: correct it on this frame (snaps to a blob; "
      "Shift: exactly where dropped); right-click: hide it, delete its correction</td></tr>"
      "<tr><td><b>Ctrl+N / O / S</b></td><td>new project from a video / open / save</td></tr>"
      "<tr><td><b>Ctrl+P / E</b></td><td>Process all takes / Export takes</td></tr>"
      "</table>");
  auto* box = new QMessageBox(QMessageBox::Information, tr("Keyboard shortcuts"), text,
                              QMessageBox::Ok, this);
  box->setObjectName("shortcutsBox");
  box->setTextFormat(Qt::RichText);
  box->setAttribute(Qt::WA_DeleteOnClose);
  box->open();
}

void MainWindow::showAbout() {
  auto* box = new QMessageBox(
      QMessageBox::Information, tr("About Ilme studio"),
      tr("<b>Ilme studio %1</b><p>Facial motion capture for indie game developers: markers on "
         "the face, a helmet phone's video and sensors, a game character's bones.</p><p>The "
         "documentation: %2</p>")
          .arg(QApplication::applicationVersion(),
               QString::fromStdString(studioDocsPath().string()).toHtmlEscaped()),
      QMessageBox::Ok, this);
  box->setObjectName("aboutBox");
  box->setAttribute(Qt::WA_DeleteOnClose);
  box->open();
}

void MainWindow::updateTitle() {
  const QString name = document_->hasProject() ? document_->displayName() : tr("no project");
  setWindowTitle(tr("%1[*] — Ilme studio").arg(name));
  setWindowModified(document_->isModified());
}

void MainWindow::updateTimeLabel() {
  if (!document_->hasProject()) {
    time_label_->setText("—");
    return;
  }
  const std::int64_t t = document_->timeMs();
  time_label_->setText(tr("%1 s  frame %2 / %3")
                           .arg(static_cast<double>(t) / 1000.0, 0, 'f', 3)
                           .arg(document_->frameIndexAt(t) + 1)
                           .arg(document_->frameTimesMs().size()));
}

void MainWindow::showError(const QString& what, const QString& message) {
  last_error_ = what + ": " + message;
  statusBar()->showMessage(last_error_, 15000);
  auto* box = new QMessageBox(QMessageBox::Warning, what, message, QMessageBox::Ok, this);
  box->setAttribute(Qt::WA_DeleteOnClose);
  box->open();  // window-modal without a nested event loop
}

bool MainWindow::openProject(const fs::path& file) {
  try {
    document_->open(file);
  } catch (const std::exception& error) {
    showError(tr("Cannot open the project"), QString::fromStdString(error.what()));
    return false;
  }
  rememberRecent(document_->file());
  QSettings().setValue("folders/project", qpath(document_->file().parent_path()));
  statusBar()->showMessage(tr("Opened %1").arg(qpath(document_->file())), 5000);
  offerRecovery();
  return true;
}

// Edits the studio wrote to the recovery file but never saved (a crash, a kill): restore them
// (the project then shows as modified; Save keeps them) or throw them away.
void MainWindow::offerRecovery() {
  const fs::path file = document_->file();
  if (!StudioDocument::hasNewerRecovery(file)) return;
  const QString when = QFileInfo(qpath(StudioDocument::recoveryPath(file)))
                           .lastModified()
                           .toString("yyyy-MM-dd hh:mm:ss");
  const QString question =
      tr("The studio stopped on %1 with unsaved edits to this project. Restore them?").arg(when);
  const QMessageBox::StandardButton answer =
      recovery_prompt_
          ? recovery_prompt_(question)
          : QMessageBox::question(this, tr("Restore unsaved edits"), question,
                                  QMessageBox::Yes | QMessageBox::No, QMessageBox::Yes);
  if (answer != QMessageBox::Yes) {
    document_->discardRecovery();
    return;
  }
  try {
    document_->restoreRecovery();
    statusBar()->showMessage(tr("Restored the unsaved edits; save to keep them"), 8000);
  } catch (const std::exception& error) {
    showError(tr("Cannot restore the unsaved edits"), QString::fromStdString(error.what()));
  }
}

bool MainWindow::offerUnsavedRecovery() {
  const std::optional<fs::path> recovery = StudioDocument::newestUnsavedRecovery();
  if (!recovery) return false;
  QString video;
  try {
    video = qpath(pipeline::loadProject(*recovery).sources.video);
  } catch (const std::exception&) {
    StudioDocument::discardUnsavedRecovery(*recovery);  // damaged: nothing to offer
    return false;
  }
  const QString when = QFileInfo(qpath(*recovery)).lastModified().toString("yyyy-MM-dd hh:mm:ss");
  const QString question = tr("The studio stopped on %1 with unsaved edits to a new project on "
                              "%2 that was never saved. Restore it?")
                               .arg(when, video);
  const QMessageBox::StandardButton answer =
      recovery_prompt_
          ? recovery_prompt_(question)
          : QMessageBox::question(this, tr("Restore unsaved edits"), question,
                                  QMessageBox::Yes | QMessageBox::No, QMessageBox::Yes);
  if (answer != QMessageBox::Yes) {
    StudioDocument::discardUnsavedRecovery(*recovery);
    return false;
  }
  try {
    document_->restoreUnsaved(*recovery);
  } catch (const std::exception& error) {
    showError(tr("Cannot restore the unsaved edits"), QString::fromStdString(error.what()));
    return false;
  }
  statusBar()->showMessage(tr("Restored the new project's unsaved edits; save to keep them"), 8000);
  return true;
}

void MainWindow::setRecoveryPrompt(
    std::function<QMessageBox::StandardButton(const QString&)> prompt) {
  recovery_prompt_ = std::move(prompt);
}

bool MainWindow::newProjectFromVideo(const fs::path& video) {
  try {
    document_->newFromVideo(video);
  } catch (const std::exception& error) {
    showError(tr("Cannot make a project from this video"), QString::fromStdString(error.what()));
    return false;
  }
  statusBar()->showMessage(
      tr("New project on %1: pick the three expressions and calibrate, then save it")
          .arg(qpath(video)),
      8000);
  return true;
}

bool MainWindow::saveProjectAs(const fs::path& file) {
  if (!document_->hasProject()) return false;
  try {
    document_->saveAs(file);
  } catch (const std::exception& error) {
    showError(tr("Cannot save the project"),
              QString::fromStdString(error.what()) + "\n" +
                  tr("Pick another folder or free some disk space."));
    return false;
  }
  rememberRecent(document_->file());
  updateTitle();
  statusBar()->showMessage(tr("Saved %1").arg(qpath(document_->file())), 5000);
  return true;
}

bool MainWindow::save() {
  if (!document_->hasProject()) return false;
  if (document_->hasFile()) return saveProjectAs(document_->file());
  const QString target = QFileDialog::getSaveFileName(
      this, tr("Save project"), projectFolder(*document_), tr("Ilme projects (*.json)"));
  return !target.isEmpty() && saveProjectAs(fspath(target));
}

void MainWindow::setUnsavedChangesPrompt(std::function<QMessageBox::StandardButton()> prompt) {
  prompt_ = std::move(prompt);
}

bool MainWindow::maybeSave() {
  if (!document_->hasProject() || !document_->isModified()) return true;
  const QMessageBox::StandardButton answer =
      prompt_
          ? prompt_()
          : QMessageBox::question(this, tr("Unsaved changes"),
                                  tr("The project '%1' has unsaved changes. Save them?")
                                      .arg(document_->displayName()),
                                  QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel,
                                  QMessageBox::Save);
  if (answer == QMessageBox::Save) return save();
  if (answer == QMessageBox::Discard) document_->discardRecovery();
  return answer == QMessageBox::Discard;
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (maybeSave()) {
    saveLayout();
    event->accept();
  } else {
    event->ignore();
  }
}

void MainWindow::rememberRecent(const fs::path& file) {
  QSettings settings;
  QStringList recent = settings.value("recent_projects").toStringList();
  recent.removeAll(qpath(file));
  recent.prepend(qpath(file));
  while (recent.size() > kMaxRecent) recent.removeLast();
  settings.setValue("recent_projects", recent);
}

void MainWindow::fillRecentMenu() {
  recent_menu_->clear();
  const QStringList recent = QSettings().value("recent_projects").toStringList();
  if (recent.isEmpty()) recent_menu_->addAction(tr("(none yet)"))->setEnabled(false);
  for (const QString& file : recent) {
    recent_menu_->addAction(file, this, [this, file] {
      if (maybeSave()) openProject(fspath(file));
    });
  }
}

void MainWindow::showJobProgress(qint64 done, qint64 total, const QString& label) {
  process_progress_->setFormat(label + " %p%");
  process_progress_->setRange(0, total > 0 ? 1000 : 0);
  if (total > 0) process_progress_->setValue(static_cast<int>(done * 1000 / total));
}

void MainWindow::chooseExport() {
  if (animation_file_.empty()) return;
  QString filter;
  const QString target = QFileDialog::getSaveFileName(
      this, tr("Export takes"), projectFolder(*document_),
      tr("glTF binary, every take (*.glb);;BVH, one take (*.bvh);;CSV, every take (*.csv);;"
         "Live Link Face CSV, one take (*.csv)"),
      &filter);
  if (target.isEmpty()) return;
  exporter::ExportFormat format = exporter::ExportFormat::glb;
  if (filter.startsWith("BVH")) format = exporter::ExportFormat::bvh;
  if (filter.startsWith("CSV")) format = exporter::ExportFormat::csv;
  if (filter.startsWith("Live Link")) format = exporter::ExportFormat::livelink;
  std::string take;
  if (format == exporter::ExportFormat::bvh || format == exporter::ExportFormat::livelink) {
    const std::optional<std::string> chosen = chooseOneTake(tr("Export takes"));
    if (!chosen) return;
    take = *chosen;
  }
  exportTakes(fspath(target), format, take);
}

std::optional<std::string> MainWindow::chooseOneTake(const QString& title) {
  QStringList names;
  try {
    for (const runtime::Take& t : animation::readAnimationFile(animation_file_).takes) {
      names << QString::fromStdString(t.name);
    }
  } catch (const std::exception& error) {
    showError(tr("Cannot export"), QString::fromStdString(error.what()));
    return std::nullopt;
  }
  bool chosen = false;
  const QString take = QInputDialog::getItem(this, title, tr("This format holds one take:"), names,
                                             0, false, &chosen);
  if (!chosen) return std::nullopt;
  return take.toStdString();
}

QString MainWindow::staleReason() const {
  if (animation_file_.empty()) return {};
  if (processed_version_ != document_->inputsVersion()) {
    return tr("the project changed after it was processed");
  }
  return stale_on_open_;
}

void MainWindow::setStaleResultsPrompt(
    std::function<QMessageBox::StandardButton(const QString&)> prompt) {
  stale_prompt_ = std::move(prompt);
}

void MainWindow::setOutputFolderPrompt(std::function<QString()> prompt) {
  output_prompt_ = std::move(prompt);
}

bool MainWindow::exportTakes(const fs::path& output, exporter::ExportFormat format,
                             const std::string& take) {
  if (animation_file_.empty()) return false;
  const QString stale = staleReason();
  if (!stale.isEmpty()) {
    const QString question =
        tr("The processed animation is out of date: %1. Process all takes first, then export?")
            .arg(stale);
    const QMessageBox::StandardButton answer =
        stale_prompt_
            ? stale_prompt_(question)
            : QMessageBox::question(this, tr("Out-of-date animation"), question,
                                    QMessageBox::Yes | QMessageBox::No | QMessageBox::Cancel,
                                    QMessageBox::Yes);
    if (answer == QMessageBox::Cancel) return false;
    if (answer == QMessageBox::Yes) {
      statusBar()->showMessage(
          tr("Processing first: the animation was out of date (%1)").arg(stale));
      after_process_ = [this, output, format, take] { exportTakes(output, format, take); };
      processAllTakes();
      if (!process_job_->isRunning()) {
        after_process_ = nullptr;
        return false;
      }
      return true;
    }
  }
  exporter::ExportRequest request;
  request.animation = animation_file_;
  request.format = format;
  request.output = output;
  request.take = take;
  request.all_takes = take.empty();
  try {
    const exporter::ExportSummary summary = exporter::exportAnimation(request);
    QString text =
        tr("Exported %1: %2").arg(qpath(output), QString::fromStdString(summary.brief()));
    if (!stale.isEmpty()) text += tr(" (out of date: %1)").arg(stale);
    statusBar()->showMessage(text, 10000);
  } catch (const std::exception& error) {
    showError(tr("Cannot export"), QString::fromStdString(error.what()));
    return false;
  }
  return true;
}

bool MainWindow::loadCharacter(const fs::path& file) {
  try {
    document_->setCharacter(file);
  } catch (const std::exception& error) {
    showError(tr("Cannot load the character"), QString::fromStdString(error.what()));
    return false;
  }
  const character::LoadedCharacter* loaded = document_->character();
  QString text = tr("Loaded %1").arg(QString::fromStdString(loaded->brief()));
  last_warning_.clear();
  if (!loaded->notes.empty()) {
    QStringList notes;
    for (const std::string& note : loaded->notes) notes << QString::fromStdString(note);
    last_warning_ = notes.join("; ");
    text += tr(" (warning: %1)").arg(last_warning_);
  }
  statusBar()->showMessage(text, 15000);
  return true;
}

bool MainWindow::exportTakesOntoCharacter(const fs::path& output, const std::string& take,
                                          exporter::CharacterOutput format) {
  const character::LoadedCharacter* loaded = document_->character();
  if (loaded == nullptr) {
    showError(tr("Cannot export onto the character"),
              tr("load a character first (File > Load character)"));
    return false;
  }
  if (animation_file_.empty()) {
    showError(tr("Cannot export onto the character"),
              tr("process the takes first (File > Process all takes)"));
    return false;
  }
  try {
    exporter::CharacterExportRequest request;
    request.animation = animation_file_;
    request.output = output;
    request.take = take;
    request.format = format;
    const exporter::CharacterExportSummary summary =
        exporter::exportTakesOntoCharacter(*loaded, document_->characterTargets(), document_->rig(),
                                           animation::readAnimationFile(animation_file_), request);
    QString text =
        tr("Exported %1: %2").arg(qpath(output), QString::fromStdString(summary.brief()));
    if (const QString stale = staleReason(); !stale.isEmpty()) {
      text += tr(" (out of date: %1)").arg(stale);
    }
    statusBar()->showMessage(text, 10000);
  } catch (const std::exception& error) {
    showError(tr("Cannot export onto the character"), QString::fromStdString(error.what()));
    return false;
  }
  return true;
}

void MainWindow::processAllTakes() {
  if (!document_->hasProject() || process_job_->isRunning()) return;
  // The first time, where to write (then remembered in the project's `output`).
  if (document_->project().output_dir.empty()) {
    QString folder;
    if (output_prompt_) {
      folder = output_prompt_();
    } else {
      const QString suggested = document_->hasFile()
                                    ? qpath(pipeline::defaultOutputFolder(document_->project()))
                                    : projectFolder(*document_);
      folder = QFileDialog::getExistingDirectory(
          this, tr("Process all takes: the folder for the animation files"), suggested);
    }
    if (folder.isEmpty()) {
      statusBar()->showMessage(tr("Processing needs an output folder: nothing was processed"),
                               8000);
      return;
    }
    document_->setOutputFolder(fspath(folder));
  }
  // Without takes, the recording after the calibration poses becomes the take "full".
  const pipeline::Project& held = document_->project();
  QString made_take;
  if (!held.cut_list_file && held.inline_cuts.takes.empty() && document_->calibration()) {
    const pipeline::Take take = takeAfterCalibration(
        document_->expressionTimesMs(),
        std::max<std::int64_t>(document_->videoInfo().duration_ms, document_->durationMs() + 1));
    if (take.start_ms > 0) {
      try {
        document_->setTakes({{take}});
        made_take = tr("; no takes were given, so the take 'full' starts after the calibration "
                       "poses, at %1 s (change it on the timeline)")
                        .arg(static_cast<double>(take.start_ms) / 1000.0, 0, 'f', 2);
      } catch (const std::exception&) {
        // Keep the whole recording; processProject names any problem with the cut list.
      }
    }
  }
  if (document_->isModified() || !document_->hasFile()) {
    statusBar()->showMessage(tr("Saving the project first: processing reads it from disk"));
    if (!save()) {
      after_process_ = nullptr;
      return;
    }
  }
  const std::uint64_t version = document_->inputsVersion();
  const pipeline::Project project = document_->project();
  auto summary = std::make_shared<pipeline::ProcessSummary>();
  process_progress_->setVisible(true);
  process_cancel_->setVisible(true);
  process_progress_->setValue(0);
  statusBar()->showMessage(tr("Processing every take of %1…").arg(document_->displayName()) +
                           made_take);
  connect(
      process_job_, &BackgroundJob::finished, this,
      [this, summary, version, made_take](BackgroundJob::Outcome outcome, const QString& message) {
        process_progress_->setVisible(false);
        process_cancel_->setVisible(false);
        std::function<void()> then = std::move(after_process_);
        after_process_ = nullptr;
        if (outcome == BackgroundJob::Outcome::done) {
          const QString done = tr("Processed %1 takes into %2 (%3 s)")
                                   .arg(summary->takes.size())
                                   .arg(qpath(summary->animation_file))
                                   .arg(summary->seconds, 0, 'f', 1) +
                               made_take;
          statusBar()->showMessage(done);
          animation_file_ = summary->animation_file;
          processed_version_ = version;
          stale_on_open_.clear();
          export_action_->setEnabled(true);
          ui_->actionExportCharacter->setEnabled(document_->character() != nullptr);
          QStringList lines;
          for (const std::string& line : summary->lines()) lines << QString::fromStdString(line);
          if (then) {
            then();  // the export that asked for processing
          } else {
            auto* box = new QMessageBox(QMessageBox::Information, tr("Processed all takes"), done,
                                        QMessageBox::Ok, this);
            box->setObjectName("processSummary");
            box->setDetailedText(lines.join("\n"));
            box->setAttribute(Qt::WA_DeleteOnClose);
            box->open();
          }
        } else if (outcome == BackgroundJob::Outcome::cancelled) {
          statusBar()->showMessage(tr("Processing cancelled; the output folder is as it was"),
                                   8000);
        } else {
          showError(tr("Processing failed"), message);
        }
      },
      Qt::SingleShotConnection);
  process_job_->start("process", [project, summary](const Progress& progress) {
    *summary = pipeline::processProject(project, {}, progress);
  });
}

}  // namespace ilme::studio
