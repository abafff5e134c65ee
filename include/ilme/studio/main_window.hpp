// The studio's main window: the pipeline's panes in the order an animator works through them
// (calibrate, track, filter, map), the preview beside them and the timeline (the one current-time
// cursor) below. The layout is the Qt Designer form ui/main_window.ui (the panes, the preview and
// the timeline are promoted widgets there); this class wires its behaviour. The File menu makes,
// opens and saves projects (pipeline/project.hpp), processes every take and exports them; the
// title shows the project and a modified mark; closing with unsaved changes asks first. Window
// geometry and the splitter's state are kept in QSettings.
//
// Results are out of date when an input changed after the last Process all takes (calibration,
// tracks, tracker or smoothing settings, rig, takes; or, for an animation file found on open, a
// project, calibration or tracks file newer than it): Export then offers to process first and
// the status bar says so.
#pragma once

#include <QMainWindow>
#include <QMessageBox>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "ilme/export/animation_export.hpp"
#include "ilme/export/character_export.hpp"

class QAction;
class QLabel;
class QMenu;
class QProgressBar;
class QPushButton;
class QTabWidget;
class QUndoView;

namespace Ui {
class MainWindow;
}

namespace ilme::studio {

class BackgroundJob;
class CalibratePane;
class FilterPane;
class HeadLoader;
class MapPane;
class PreviewPane;
class StudioDocument;
class TimelineWidget;
class TrackPane;

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  QTabWidget* panes() const { return panes_; }
  StudioDocument* document() const { return document_; }
  CalibratePane* calibratePane() const { return calibrate_; }
  TrackPane* trackPane() const { return track_; }
  FilterPane* filterPane() const { return filter_; }
  MapPane* mapPane() const { return map_; }
  PreviewPane* previewPane() const { return preview_; }
  TimelineWidget* timeline() const { return timeline_; }
  BackgroundJob* processJob() const { return process_job_; }
  HeadLoader* headLoader() const { return head_; }
  QLabel* headCautions() const { return head_cautions_; }
  QAction* undoAction() const { return undo_action_; }
  QAction* redoAction() const { return redo_action_; }
  QUndoView* historyView() const { return history_; }

  // The File menu's actions without their dialogs; each shows what went wrong (naming the file
  // and what to do) and returns false on failure.
  bool openProject(const std::filesystem::path& file);
  bool newProjectFromVideo(const std::filesystem::path& video);
  bool saveProjectAs(const std::filesystem::path& file);
  bool save();  // Save As dialog when the project has no file yet
  // "Process all takes": saves, then runs processProject on a worker with progress and Cancel.
  void processAllTakes();
  // "Export takes": the animation file the last Process all takes wrote (or, on open, the one an
  // earlier `ilme process` of the project wrote to its output folder), as `ilme export` writes
  // it; every take when `take` is empty (glb and csv), else that take. False on failure (shown).
  // On out-of-date results it asks first (setStaleResultsPrompt): Yes processes, then exports
  // when processing succeeded (returns true: under way); No exports the old file and the status
  // says it is out of date; Cancel does nothing (false).
  bool exportTakes(const std::filesystem::path& output, exporter::ExportFormat format,
                   const std::string& take = {});
  // Why the animation file is out of date ("the smoothing changed", ...), empty when it is not
  // (or there is none).
  QString staleReason() const;
  // Asked on Export (and Play) with out-of-date results: Yes, No or Cancel. Tests replace it.
  void setStaleResultsPrompt(std::function<QMessageBox::StandardButton(const QString&)> prompt);
  // Asked by Process all takes the first time, when the project has no output folder: the folder
  // (empty = cancel). Tests replace it; the default is a folder dialog.
  void setOutputFolderPrompt(std::function<QString()> prompt);
  const std::filesystem::path& animationFile() const { return animation_file_; }
  // "Load character": a character file (character/import.hpp) or "default" becomes the project's
  // (StudioDocument::setCharacter, undoable); the preview shows it, the Map pane its bindings.
  // What the importer left out is shown as a warning (lastWarning). False on failure (shown).
  bool loadCharacter(const std::filesystem::path& file);
  // "Export takes onto character": the processed takes (animationFile(); every take when `take`
  // is empty) onto the project's character through the document's bindings: the character as
  // .glb, or the channel CSV / Live Link CSV (one take) of its bindings. False on failure (shown).
  bool exportTakesOntoCharacter(const std::filesystem::path& output, const std::string& take = {},
                                exporter::CharacterOutput format = exporter::CharacterOutput::glb);
  const QString& lastWarning() const { return last_warning_; }

  // Asked when unsaved changes would be lost (close, open, new): Save, Discard or Cancel. Tests
  // replace it; the default shows a question box.
  void setUnsavedChangesPrompt(std::function<QMessageBox::StandardButton()> prompt);
  // Asked after opening a project whose recovery file is newer than it: Yes restores the unsaved
  // edits, No removes the recovery files. Tests replace it; the default is a question box.
  void setRecoveryPrompt(std::function<QMessageBox::StandardButton(const QString&)> prompt);
  // At a start without a project: when a project that was never saved left a recovery (a crash,
  // a kill; StudioDocument::newestUnsavedRecovery), asks the recovery prompt; Yes opens it as a
  // new, modified project, No removes it. True when it was restored.
  bool offerUnsavedRecovery();
  // Asks (if modified) and saves when told to; false when the user cancelled.
  bool maybeSave();
  // The last error shown to the user (tests read it; the user sees a message box).
  const QString& lastError() const { return last_error_; }

 protected:
  void closeEvent(QCloseEvent* event) override;

 private:
  void buildMenus();
  void buildEditMenu();
  void offerRecovery();
  void wireTimeline();
  void showShortcuts();
  void showAbout();
  void goToTypedTime();
  void restoreLayout();
  void saveLayout();
  void updateTitle();
  void updateTimeLabel();
  void rememberRecent(const std::filesystem::path& file);
  void fillRecentMenu();
  void showError(const QString& what, const QString& message);
  void showJobProgress(qint64 done, qint64 total, const QString& label);
  void chooseExport();  // the menu action: format, file and take dialogs
  // The take of the processed animation a one-take format writes, asked in a dialog titled
  // `title`; nullopt when the animator cancels or the file cannot be read (said in a dialog).
  std::optional<std::string> chooseOneTake(const QString& title);

  StudioDocument* document_ = nullptr;
  std::unique_ptr<Ui::MainWindow> ui_;
  QTabWidget* panes_ = nullptr;
  CalibratePane* calibrate_ = nullptr;
  TrackPane* track_ = nullptr;
  FilterPane* filter_ = nullptr;
  MapPane* map_ = nullptr;
  PreviewPane* preview_ = nullptr;
  HeadLoader* head_ = nullptr;
  TimelineWidget* timeline_ = nullptr;
  QLabel* time_label_ = nullptr;
  QLabel* head_cautions_ = nullptr;  // the head summary's cautions, in the status bar
  QMenu* recent_menu_ = nullptr;
  BackgroundJob* process_job_ = nullptr;
  QProgressBar* process_progress_ = nullptr;
  QPushButton* process_cancel_ = nullptr;
  std::function<QMessageBox::StandardButton()> prompt_;
  QString last_error_;
  QString last_warning_;
  QAction* export_action_ = nullptr;
  QAction* undo_action_ = nullptr;
  QAction* redo_action_ = nullptr;
  QUndoView* history_ = nullptr;
  std::filesystem::path animation_file_;  // written by the last Process all takes
  std::uint64_t processed_version_ = 0;   // the document's inputsVersion() it was made at
  QString stale_on_open_;                 // why a file found on open is older than its inputs
  std::function<QMessageBox::StandardButton(const QString&)> stale_prompt_;
  std::function<QString()> output_prompt_;
  std::function<QMessageBox::StandardButton(const QString&)> recovery_prompt_;
  std::function<void()> after_process_;  // what to do when processing succeeded (export)
};

}  // namespace ilme::studio
