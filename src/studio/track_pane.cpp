#include "ilme/studio/track_pane.hpp"

#include <QHeaderView>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QSignalBlocker>
#include <QTableView>
#include <QToolButton>
#include <memory>

#include "ilme/markers/calibrate_video.hpp"
#include "ilme/model/clip_csv.hpp"
#include "ilme/model/track_states.hpp"
#include "ilme/studio/background_job.hpp"
#include "ilme/studio/frame_view.hpp"
#include "ilme/studio/studio_document.hpp"
#include "ilme/studio/table_models.hpp"
#include "pane_visibility.hpp"
#include "ui_track_pane.h"

namespace ilme::studio {

namespace {

QColor stateColour(ValueState state) {
  switch (state) {
    case ValueState::observed:
      return {80, 230, 120};
    case ValueState::interpolated:
      return {240, 160, 40};
    default:
      return {230, 60, 60};
  }
}

}  // namespace

TrackPane::TrackPane(QWidget* parent)
    : QWidget(parent), ui_(std::make_unique<Ui::TrackPane>()), job_(new BackgroundJob(this)) {
  ui_->setupUi(this);
  setObjectName("trackPane");
  view_ = ui_->frameView;
  view_->setPlaceholder(tr("Calibrate first, then track the markers through the video."));
  view_->setZoomable(true);
  connect(ui_->frameZoomIn, &QToolButton::clicked, view_, &FrameView::zoomIn);
  connect(ui_->frameZoomOut, &QToolButton::clicked, view_, &FrameView::zoomOut);
  connect(ui_->frameZoomFit, &QToolButton::clicked, view_, &FrameView::fitToView);
  track_ = ui_->trackButton;
  cancel_ = ui_->trackCancel;
  next_span_ = ui_->nextSpan;
  previous_span_ = ui_->previousSpan;
  progress_ = ui_->trackProgress;
  summary_ = ui_->trackSummary;
  counts_model_ = new MarkerCountsModel(this);
  table_ = ui_->markerTable;
  table_->setModel(counts_model_);
  table_->verticalHeader()->setVisible(false);
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  table_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  settings_model_ = new TrackerSettingsModel(this);
  settings_ = ui_->trackerSettings;
  settings_->setModel(settings_model_);
  settings_->verticalHeader()->setVisible(false);
  settings_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::Stretch);
  settings_->horizontalHeader()->setSectionResizeMode(1, QHeaderView::ResizeToContents);
  connect(settings_model_, &TrackerSettingsModel::message, this, &TrackPane::message);
}

TrackPane::~TrackPane() = default;

void TrackPane::setDocument(StudioDocument* document) {
  document_ = document;
  settings_model_->setDocument(document_);
  connect(track_, &QPushButton::clicked, this, &TrackPane::track);
  connect(cancel_, &QPushButton::clicked, this, &TrackPane::cancel);
  connect(next_span_, &QPushButton::clicked, this, &TrackPane::goToNextSpan);
  connect(previous_span_, &QPushButton::clicked, this, &TrackPane::goToPreviousSpan);
  connect(job_, &BackgroundJob::progress, this,
          [this](qint64 done, qint64 total, const QString& label) {
            if (total > 0) progress_->setValue(static_cast<int>(done * 1000 / total));
            progress_->setFormat(label + " %p%");
          });
  connect(job_, &BackgroundJob::finished, this,
          [this](BackgroundJob::Outcome outcome, const QString& text) {
            updateButtons();
            if (outcome == BackgroundJob::Outcome::failed) {
              summary_->setStyleSheet("color: #e05050;");
              summary_->setText(tr("Tracking failed: %1").arg(text));
              emit message(tr("Tracking failed; see the Track pane"));
            } else if (outcome == BackgroundJob::Outcome::cancelled) {
              progress_->setValue(0);
              summary_->setText(tr("Tracking cancelled; the tracks are as they were."));
              emit message(tr("Tracking cancelled"));
            }
          });
  connect(document_, &StudioDocument::timeChanged, this, &TrackPane::showFrame);
  connect(document_, &StudioDocument::projectChanged, this, [this] {
    job_->cancel();  // a result for the previous project must not land in this one
    showSummary();
    showFrame();
  });
  connect(document_, &StudioDocument::tracksChanged, this, [this] {
    showSummary();
    showFrame();
  });
  connect(document_, &StudioDocument::calibrationChanged, this, [this] {
    job_->cancel();  // tracks made with the previous calibration must not land
    updateButtons();
  });
  showSummary();
}

QString TrackPane::summaryText() const { return summary_->text(); }

void TrackPane::updateButtons() {
  const bool running = job_->isRunning();
  track_->setEnabled(document_->hasProject() && document_->calibration() && !running);
  cancel_->setEnabled(running);
  next_span_->setEnabled(document_->hasTracks());
  previous_span_->setEnabled(document_->hasTracks());
}

bool TrackPane::track() {
  if (!document_->calibration() || job_->isRunning()) {
    if (!document_->calibration()) {
      summary_->setText(
          tr("No calibration yet: pick the three expressions in the Calibrate pane "
             "and press Calibrate, then track."));
    }
    return false;
  }
  const markers::Calibration calibration = *document_->calibration();
  const std::filesystem::path video = document_->project().sources.video;
  const std::string source = document_->calibrationPath().string();
  const markers::TrackVideoOptions options = document_->trackVideoOptions();
  auto result = std::make_shared<markers::TrackVideoResult>();
  summary_->setStyleSheet({});
  summary_->setText(tr("Tracking…"));
  progress_->setValue(0);
  job_->start(
      "track",
      [=](const Progress& progress) {
        *result = markers::trackVideo(video, calibration, options, progress, source);
      },
      [this, result] {
        document_->setTracks(result->tracks, result->summary);
        progress_->setValue(1000);
        emit message(tr("Tracked: %1").arg(QString::fromStdString(result->summary.brief())));
      });
  updateButtons();
  return true;
}

void TrackPane::cancel() { job_->cancel(); }

// Span to span: the start of the next (previous) stretch after (before) the cursor.
bool TrackPane::goToNextSpan() {
  if (auto span = nextSpan(anyMarkerStateSpans(document_->tracks()), document_->timeMs())) {
    document_->setTimeMs(span->start_ms);
    return true;
  }
  emit message(tr("No lost or filled-in stretch after the cursor"));
  return false;
}

bool TrackPane::goToPreviousSpan() {
  if (auto span = previousSpan(anyMarkerStateSpans(document_->tracks()), document_->timeMs())) {
    document_->setTimeMs(span->start_ms);
    return true;
  }
  emit message(tr("No lost or filled-in stretch before the cursor"));
  return false;
}

void TrackPane::showSummary() {
  updateButtons();
  counts_ = {};
  const Clip& tracks = document_->tracks();
  counts_model_->setCounts({}, {});
  if (!job_->isRunning()) {
    progress_->setValue(tracks.empty() ? 0 : 1000);
    progress_->setFormat(tracks.empty() ? "not tracked" : "tracked");
  }
  if (tracks.empty()) {
    summary_->setText(document_->calibration() ? tr("Not tracked yet: press Track.")
                                               : tr("Calibrate first, then track."));
    return;
  }
  const std::vector<std::string> markers = trackMarkers(tracks.channels());
  const std::vector<MarkerStateCounts> per_marker = countStatesPerMarker(tracks);
  for (const MarkerStateCounts& c : per_marker) counts_ += c;
  counts_model_->setCounts(markers, per_marker);
  QString text = tr("%1 frames; over all markers: %2 found, %3 lost, %4 filled in")
                     .arg(tracks.size())
                     .arg(counts_.found)
                     .arg(counts_.lost)
                     .arg(counts_.interpolated);
  // The tracker's own counts in the studio's words (its lost frames are the ones gap filling
  // then filled in, so they are not repeated here).
  if (const auto& summary = document_->trackSummary()) {
    QStringList turned_away;
    const std::pair<std::int64_t, const char*> reasons[] = {
        {summary->rejected_brightness, QT_TR_NOOP("%1 too dim (teeth, skin glints)")},
        {summary->rejected_area, QT_TR_NOOP("%1 of the wrong size")},
        {summary->rejected_shape, QT_TR_NOOP("%1 of the wrong shape")},
        {summary->rejected_envelope, QT_TR_NOOP("%1 outside where the face lets the marker go")}};
    for (const auto& [count, words] : reasons) {
      if (count > 0) turned_away << tr(words).arg(count);
    }
    if (summary->swaps_resolved > 0) {
      text += "\n" +
              tr("%1 mix-ups between neighbouring markers put right.").arg(summary->swaps_resolved);
    }
    if (!turned_away.isEmpty()) {
      text +=
          "\n" + tr("Bright spots near a marker not taken for it: %1.").arg(turned_away.join(", "));
    }
  }
  summary_->setStyleSheet({});
  summary_->setText(text);
}

void TrackPane::showFrame() {
  stale_ = onHiddenTab(this);
  if (stale_) return;
  if (!document_->hasProject()) {
    view_->setImage({});
    view_->setMarks({});
    return;
  }
  view_->setImage(document_->currentImage());
  std::vector<FrameMark> marks;
  const Clip& tracks = document_->tracks();
  if (!tracks.empty()) {
    if (auto index = tracks.indexAtOrBefore(document_->timeMs())) {
      const Frame& frame = tracks[*index];
      const std::vector<std::string> markers = trackMarkers(tracks.channels());
      for (std::size_t m = 0; m < markers.size(); ++m) {
        FrameMark mark;
        mark.x = frame.values[m * 3];
        mark.y = frame.values[m * 3 + 1];
        mark.radius_px = 6.0;
        mark.colour = stateColour(markerState(frame, m));
        mark.label = QString::fromStdString(markers[m]);
        marks.push_back(mark);
      }
    }
  }
  view_->setMarks(std::move(marks));
}

void TrackPane::showEvent(QShowEvent* event) {
  QWidget::showEvent(event);
  if (stale_) showFrame();
}

}  // namespace ilme::studio
