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
class QTableWidget;
class QTableWidgetItem;

namespace Ui {
class TrackPane;
}

namespace ilme::studio {

class BackgroundJob;
class FrameView;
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
  QTableWidget* settingsTable() const { return settings_; }

 signals:
  void message(const QString& text);  // for the status bar

 protected:
  void showEvent(QShowEvent* event) override;

 private:
  void showFrame();
  void showSummary();
  void updateButtons();
  void showSettings();
  void readSettings(QTableWidgetItem* item);

  StudioDocument* document_ = nullptr;
  std::unique_ptr<Ui::TrackPane> ui_;
  FrameView* view_ = nullptr;
  QPushButton* track_ = nullptr;
  QPushButton* cancel_ = nullptr;
  QPushButton* next_span_ = nullptr;
  QPushButton* previous_span_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QLabel* summary_ = nullptr;
  QTableWidget* table_ = nullptr;
  QTableWidget* settings_ = nullptr;
  BackgroundJob* job_ = nullptr;
  bool stale_ = false;  // the cursor moved while the pane's tab was hidden
  MarkerStateCounts counts_;
};

}  // namespace ilme::studio
