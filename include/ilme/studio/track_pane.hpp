// TrackPane (thesis §7): "Track" runs markers::trackVideo over the whole video on a worker thread
// with a progress bar and Cancel, with the project's calibration; then the summary (found, lost,
// interpolated per marker) and the tracked positions at the cursor drawn over the frame. The
// timeline shows the lost and interpolated spans.
//
// Correcting (markers/corrections.hpp): drag a marker to its true place on the frame (it snaps to
// the nearest detected blob within kSnapPx unless Shift is held); right-click a marker for hidden
// on this frame, hidden over the next frames, or delete its correction here. Each fix is one
// undoable step of the document and re-tracks its span at once. Corrected markers are drawn blue.
//
// Reviewing: the trail of the marker under the mouse (or of the suspect picked in the list) over
// the last and next frames; the blobs the tracker chose from (kept by Track), each with how well
// it fits the marker when the mouse rests on it; a magnifier; the tracker's confidence per marker
// (the table's columns, and a label under 0.5 carries its value).
#pragma once

#include <QWidget>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "ilme/model/track_states.hpp"

class QLabel;
class QListWidget;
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

// How far a dragged marker snaps to a detected blob (frame pixels).
inline constexpr double kSnapPx = 12.0;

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
  // The same over the review list (document suspects()): the next (previous) suspect starting
  // after (before) the cursor; the buttons' shortcuts are Ctrl+. and Ctrl+,.
  bool goToNextSuspect();
  bool goToPreviousSuspect();
  QListWidget* suspectList() const { return suspect_list_; }
  // "12 to review: lip_lower 5, ..." (per marker, most first).
  QString suspectCountsText() const;
  // What a drag, and the right-click menu, do on the frame at the cursor; false (and a message)
  // when they cannot (no tracks, a frame that cannot be corrected).
  bool correctAtCursor(const std::string& marker, double x_px, double y_px, bool snap);
  bool hideFromCursor(const std::string& marker, int frames);  // 1 = this frame only
  bool deleteCorrectionAtCursor(const std::string& marker);
  // The marker whose trail is drawn (layout index), nullopt for none.
  std::optional<std::size_t> focusMarker() const { return focus_; }
  void setFocusMarker(std::optional<std::size_t> marker);
  // What the tooltip says with the mouse at this frame pixel on the cursor's frame, over `mark`
  // (a tracked marker) or a blob within 6 px: the marker's state and confidence, the blob's area
  // and brightness, and how it fits the focus marker (distance from its last place, area over its
  // neutral area, weight (3.2) and rank). Empty over nothing.
  QString hoverText(std::optional<std::size_t> mark, double x_px, double y_px) const;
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
  void showMarkerMenu(const std::string& marker, QPoint global);
  std::string markerOfMark(std::size_t mark) const;
  void showSummary();
  void updateButtons();
  void showSuspects();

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
  QListWidget* suspect_list_ = nullptr;
  QTableView* settings_ = nullptr;
  MarkerCountsModel* counts_model_ = nullptr;
  TrackerSettingsModel* settings_model_ = nullptr;
  BackgroundJob* job_ = nullptr;
  bool stale_ = false;  // the cursor moved while the pane's tab was hidden
  std::optional<std::size_t> focus_;
  MarkerStateCounts counts_;
};

}  // namespace ilme::studio
