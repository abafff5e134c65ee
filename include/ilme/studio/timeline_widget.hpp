// TimelineWidget: the one current-time cursor of the studio, under every pane. From top to bottom:
// the seconds ruler; the takes lane (the project's cut list as named bands); the calibration
// expression times (neutral, min, max, their labels staggered so they stay readable); and the
// recording's audio waveform with the spans where tracking lost a marker (red) or filled one in
// (orange) drawn under it.
//
// Mouse: click or drag below the takes lane moves the cursor. In the takes lane, dragging over
// empty time makes a take, dragging a take's edge moves it, double-clicking a take names it, and
// the context menu names or deletes it; every edit goes to the project's cut list
// (StudioDocument::setTakes). The wheel scrolls, Ctrl+wheel zooms at the mouse.
// Keys: the arrows step one frame, Page Up / Page Down one second, Home / End go to either end,
// Delete removes the take under the cursor.
#pragma once

#include <QWidget>
#include <cstdint>
#include <optional>
#include <vector>

#include "ilme/pipeline/cut_list.hpp"

namespace ilme::studio {

class BackgroundJob;
class StudioDocument;

// A stretch of frames in one state, as times (ms) from the first frame's time to the last's.
struct TimelineSpan {
  std::int64_t start_ms = 0;
  std::int64_t end_ms = 0;
  bool lost = false;  // true: some marker lost; false: some marker interpolated (none lost)
};

class TimelineWidget : public QWidget {
  Q_OBJECT
 public:
  explicit TimelineWidget(QWidget* parent = nullptr);
  // Once, before the widget is shown.
  void setDocument(StudioDocument* document);

  const std::vector<TimelineSpan>& spans() const { return spans_; }
  // The review list's suspects other than lost and filled (StudioDocument::suspects()), drawn as
  // violet marks along the bottom of the bar (`lost` unused); the low-confidence ones also in
  // lowConfidenceSpans(), drawn as yellow marks along the bar's top.
  const std::vector<TimelineSpan>& suspectSpans() const { return suspect_spans_; }
  const std::vector<TimelineSpan>& lowConfidenceSpans() const { return low_confidence_spans_; }
  // The project's takes (pipeline::resolveCuts), drawn as named bands; empty when the project has
  // no cut list (processing then makes one take) or it cannot be read (the status bar says why
  // when the project is processed).
  const std::vector<pipeline::Take>& takes() const { return takes_; }
  // The audio's loudness, one peak (0..1) per kEnvelopeStepMs from time 0; empty until decoded
  // (or without audio).
  const std::vector<float>& envelope() const { return envelope_; }
  static constexpr std::int64_t kEnvelopeStepMs = 10;
  BackgroundJob* audioJob() const { return audio_job_; }

  // The time shown across the widget: [viewStartMs, viewStartMs + viewSpanMs).
  std::int64_t viewStartMs() const { return view_start_ms_; }
  std::int64_t viewSpanMs() const;
  // 0 shows the whole recording, 1 the closest zoom (kClosestSpanMs); logarithmic in between.
  double zoomLevel() const { return zoom_; }
  void setZoomLevel(double level);
  void fit() { setZoomLevel(0.0); }
  static constexpr std::int64_t kClosestSpanMs = 2000;

  // The widget x of a time and back (for tests and the painter).
  double xAtTime(std::int64_t time_ms) const;
  std::int64_t timeAtX(double x) const;
  // The takes lane, widget coordinates.
  QRectF takesLane() const;

  // Every kind of span, jumping span to span: the next (previous) start of a take, a calibration
  // pose or a lost or filled stretch after (before) the cursor. False (and a message) when there
  // is none.
  bool goToNextSpan();
  bool goToPreviousSpan();

  QSize sizeHint() const override { return {800, 96}; }
  QSize minimumSizeHint() const override { return {200, 96}; }

 signals:
  void message(const QString& text);  // for the status bar
  void zoomChanged(double level);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;
  void contextMenuEvent(QContextMenuEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void keyPressEvent(QKeyEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;

 private:
  void updateSpans();
  void updateTakes();
  void prepareAudio();
  QRectF bar() const;  // the waveform and state lane
  void step(int frames);
  void setView(std::int64_t start_ms, double zoom);
  void keepCursorInView();
  std::optional<std::size_t> takeAt(std::int64_t time_ms) const;
  // Replaces the takes through the document; false (and a message) when it refuses them.
  bool storeTakes(std::vector<pipeline::Take> takes);
  void renameTake(std::size_t index);
  void deleteTake(std::size_t index);
  std::vector<std::int64_t> spanStarts() const;
  std::int64_t snapToFrame(std::int64_t time_ms) const;

  StudioDocument* document_ = nullptr;
  BackgroundJob* audio_job_ = nullptr;
  std::vector<TimelineSpan> spans_;
  std::vector<TimelineSpan> suspect_spans_;
  std::vector<TimelineSpan> low_confidence_spans_;
  std::vector<pipeline::Take> takes_;
  std::vector<float> envelope_;
  bool audio_again_ = false;
  double zoom_ = 0.0;
  std::int64_t view_start_ms_ = 0;

  enum class Drag { none, cursor, new_take, start_edge, end_edge };
  Drag drag_ = Drag::none;
  std::size_t drag_take_ = 0;
  std::int64_t drag_anchor_ms_ = 0;
  std::vector<pipeline::Take> drag_takes_;  // the takes as the drag shows them
};

}  // namespace ilme::studio
