// TrackPane (thesis §7): "Track" runs markers::trackVideo over the whole video on a worker thread
// with a progress bar and Cancel, with the project's calibration; then the summary (found, lost,
// interpolated per marker) and the tracked positions at the cursor drawn over the frame. The
// timeline shows the lost and interpolated spans.
#pragma once

#include <QWidget>
#include <cstdint>
#include <memory>

#include "ilme/model/track_states.hpp"

class QLabel;
class QProgressBar;
class QPushButton;
class QTableView;

namespace Ui {
class TrackPane;
}

namespace ilme::studio {

class BackgroundJob;
class FrameView;
class MarkerCountsModel;
class TrackerSettingsModel;
class StudioDocument;

class TrackPane : public QWidget {
  Q_OBJECT
 public:
  // The layout is ui/track_pane.ui; setDocument (once) wires it to the document.
  explicit TrackPane(QWidget* parent = nullptr);
  ~TrackPane() override;
  void setDocument(StudioDocument* document);

  // Starts tracking (what the button does); false when there is no calibration or a job runs.
  bool track();
  void cancel();
  // Moves the cursor to the next frame after it where a marker is lost or interpolated; false
  // (and a message) when there is none.
  bool goToNextSpan();
  bool goToPreviousSpan();
  BackgroundJob* job() const { return job_; }
  FrameView* frameView() const { return view_; }
  QString summaryText() const;
  MarkerStateCounts counts() const { return counts_; }
  // The project's tracker settings, one row per setting, editable (bold: not the default).
  QTableView* settingsTable() const { return settings_; }
  TrackerSettingsModel* settingsModel() const { return settings_model_; }
  MarkerCountsModel* countsModel() const { return counts_model_; }

 signals:
  void message(const QString& text);  // for the status bar

 protected:
  void showEvent(QShowEvent* event) override;

 private:
  void showFrame();
  void showSummary();
  void updateButtons();

  StudioDocument* document_ = nullptr;
  std::unique_ptr<Ui::TrackPane> ui_;
  FrameView* view_ = nullptr;
  QPushButton* track_ = nullptr;
  QPushButton* cancel_ = nullptr;
  QPushButton* next_span_ = nullptr;
  QPushButton* previous_span_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QLabel* summary_ = nullptr;
  QTableView* table_ = nullptr;
  QTableView* settings_ = nullptr;
  MarkerCountsModel* counts_model_ = nullptr;
  TrackerSettingsModel* settings_model_ = nullptr;
  BackgroundJob* job_ = nullptr;
  bool stale_ = false;  // the cursor moved while the pane's tab was hidden
  MarkerStateCounts counts_;
};

}  // namespace ilme::studio
