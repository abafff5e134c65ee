#include "ilme/studio/track_pane.hpp"

#include <QCheckBox>
#include <QHeaderView>
#include <QInputDialog>
#include <QLabel>
#include <QListWidget>
#include <QMenu>
#include <QProgressBar>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QTableView>
#include <QToolButton>
#include <QToolTip>
#include <algorithm>
#include <cmath>
#include <memory>

#include "ilme/markers/calibrate_video.hpp"
#include "ilme/model/clip_csv.hpp"
#include "ilme/model/track_states.hpp"
#include "ilme/studio/background_job.hpp"
#include "ilme/studio/frame_view.hpp"
#include "ilme/studio/studio_document.hpp"
#include "ilme/studio/suspects.hpp"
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

// A found marker under this confidence shows it in its label.
constexpr float kDoubtfulConfidence = 0.5f;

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
  // Every column as wide as its contents (whole marker names), the last one takes what is left.
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  settings_model_ = new TrackerSettingsModel(this);
  settings_ = ui_->trackerSettings;
  settings_->setModel(settings_model_);
  settings_->verticalHeader()->setVisible(false);
  settings_->horizontalHeader()->setSectionResizeMode(0, QHeaderView::Stretch);
  settings_->horizontalHeader()->setSectionResizeMode(1, QHeaderView::ResizeToContents);
  connect(settings_model_, &TrackerSettingsModel::message, this, &TrackPane::message);
  view_->setMarksDraggable(true);
  suspect_list_ = ui_->suspectList;
}

TrackPane::~TrackPane() = default;

void TrackPane::setDocument(StudioDocument* document) {
  document_ = document;
  settings_model_->setDocument(document_);
  connect(track_, &QPushButton::clicked, this, &TrackPane::track);
  connect(cancel_, &QPushButton::clicked, this, &TrackPane::cancel);
  connect(next_span_, &QPushButton::clicked, this, &TrackPane::goToNextSpan);
  connect(previous_span_, &QPushButton::clicked, this, &TrackPane::goToPreviousSpan);
  connect(ui_->nextSuspect, &QPushButton::clicked, this, &TrackPane::goToNextSuspect);
  connect(ui_->previousSuspect, &QPushButton::clicked, this, &TrackPane::goToPreviousSuspect);
  connect(suspect_list_, &QListWidget::itemClicked, this, [this](QListWidgetItem* item) {
    setFocusMarker(static_cast<std::size_t>(item->data(Qt::UserRole + 1).toULongLong()));
    document_->setTimeMs(item->data(Qt::UserRole).toLongLong());
  });
  connect(ui_->trailCheck, &QCheckBox::toggled, this, &TrackPane::showFrame);
  connect(ui_->trailFrames, &QSpinBox::valueChanged, this, &TrackPane::showFrame);
  connect(ui_->blobsCheck, &QCheckBox::toggled, this, &TrackPane::showFrame);
  connect(ui_->magnifierCheck, &QCheckBox::toggled, view_, &FrameView::setMagnifier);
  connect(view_, &FrameView::hovered, this,
          [this](std::optional<std::size_t> mark, double x, double y, QPoint global) {
            if (mark && mark != focus_) setFocusMarker(mark);
            const QString text = hoverText(mark, x, y);
            if (text.isEmpty()) {
              QToolTip::hideText();
            } else {
              QToolTip::showText(global, text, view_);
            }
          });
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
  connect(
      view_, &FrameView::markDragged, this,
      [this](std::size_t mark, double x, double y, Qt::KeyboardModifiers modifiers) {
        const std::string marker = markerOfMark(mark);
        if (marker.empty() || !correctAtCursor(marker, x, y, !(modifiers & Qt::ShiftModifier))) {
          showFrame();  // the mark goes back
        }
      });
  connect(view_, &FrameView::contextMenuAt, this,
          [this](std::optional<std::size_t> mark, double, double, QPoint global) {
            if (mark) showMarkerMenu(markerOfMark(*mark), global);
          });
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
  markers::TrackVideoOptions options = document_->trackVideoOptions();
  options.keep_candidates = true;  // a drag then re-tracks from memory (about 1 ms)
  const markers::Corrections corrections = document_->corrections();
  auto result = std::make_shared<markers::CorrectedTrackResult>();
  summary_->setStyleSheet({});
  summary_->setText(tr("Tracking…"));
  progress_->setValue(0);
  job_->start(
      "track",
      [=](const Progress& progress) {
        // The corrections made so far stay honoured, as `ilme track --corrections` does.
        *result = markers::trackVideoCorrected(video, calibration, options, corrections, progress,
                                               source);
      },
      [this, result] {
        markers::TrackVideoResult& tracked = result->tracked;
        document_->keepCandidates(std::move(tracked.candidates));
        document_->setTracks(tracked.tracks, tracked.summary);
        progress_->setValue(1000);
        emit message(tr("Tracked: %1").arg(QString::fromStdString(tracked.summary.brief())));
      });
  updateButtons();
  return true;
}

void TrackPane::cancel() { job_->cancel(); }

std::string TrackPane::markerOfMark(std::size_t mark) const {
  const std::vector<std::string> markers = trackMarkers(document_->tracks().channels());
  return mark < markers.size() ? markers[mark] : std::string();
}

bool TrackPane::correctAtCursor(const std::string& marker, double x_px, double y_px, bool snap) {
  if (!document_->hasTracks()) return false;
  const auto frame = static_cast<std::int64_t>(document_->frameIndexAt(document_->timeMs()));
  if (snap) {
    double best = kSnapPx;
    for (const markers::Candidate& blob : document_->candidatesAt(frame)) {
      const double distance = std::hypot(blob.x - x_px, blob.y - y_px);
      if (distance <= best) {
        best = distance;
        x_px = blob.x;
        y_px = blob.y;
      }
    }
  }
  try {
    document_->correct({{frame, marker, false, x_px, y_px}});
  } catch (const std::exception& error) {
    emit message(tr("Cannot correct %1: %2")
                     .arg(QString::fromStdString(marker), QString::fromStdString(error.what())));
    return false;
  }
  emit message(tr("%1 corrected on frame %2 and re-tracked (Ctrl+Z undoes)")
                   .arg(QString::fromStdString(marker))
                   .arg(frame));
  return true;
}

bool TrackPane::hideFromCursor(const std::string& marker, int frames) {
  if (!document_->hasTracks() || frames < 1) return false;
  const auto first = static_cast<std::int64_t>(document_->frameIndexAt(document_->timeMs()));
  const auto end =
      std::min<std::int64_t>(first + frames, static_cast<std::int64_t>(document_->tracks().size()));
  std::vector<markers::Correction> fixes;
  for (std::int64_t f = first; f < end; ++f) fixes.push_back({f, marker, true, 0.0, 0.0});
  try {
    document_->correct(
        fixes, end - first == 1
                   ? tr("Hide %1 on frame %2").arg(QString::fromStdString(marker)).arg(first)
                   : tr("Hide %1 on frames %2 to %3")
                         .arg(QString::fromStdString(marker))
                         .arg(first)
                         .arg(end - 1));
  } catch (const std::exception& error) {
    emit message(tr("Cannot hide %1: %2")
                     .arg(QString::fromStdString(marker), QString::fromStdString(error.what())));
    return false;
  }
  return true;
}

bool TrackPane::deleteCorrectionAtCursor(const std::string& marker) {
  const auto frame = static_cast<std::int64_t>(document_->frameIndexAt(document_->timeMs()));
  try {
    if (document_->removeCorrection(frame, marker)) return true;
  } catch (const std::exception& error) {
    emit message(QString::fromStdString(error.what()));
    return false;
  }
  emit message(tr("%1 has no correction on this frame").arg(QString::fromStdString(marker)));
  return false;
}

void TrackPane::showMarkerMenu(const std::string& marker, QPoint global) {
  if (marker.empty()) return;
  const QString name = QString::fromStdString(marker);
  const auto frame = static_cast<std::int64_t>(document_->frameIndexAt(document_->timeMs()));
  QMenu menu(this);
  menu.addAction(tr("%1 hidden on this frame").arg(name),
                 [this, marker] { hideFromCursor(marker, 1); });
  menu.addAction(tr("%1 hidden on the next frames…").arg(name), [this, marker, name] {
    bool ok = false;
    const int frames = QInputDialog::getInt(this, tr("Hide %1").arg(name),
                                            tr("Frames from this one:"), 10, 1, 100000, 1, &ok);
    if (ok) hideFromCursor(marker, frames);
  });
  QAction* remove = menu.addAction(tr("Delete the correction of %1 here").arg(name),
                                   [this, marker] { deleteCorrectionAtCursor(marker); });
  remove->setEnabled(document_->corrections().find(frame, marker) != nullptr);
  menu.exec(global);
}

// Span to span: the start of the next (previous) stretch after (before) the cursor.
bool TrackPane::goToNextSpan() {
  if (auto span = nextSpan(anyMarkerStateSpans(document_->tracks()), document_->timeMs())) {
    document_->setTimeMs(span->start_ms);
    return true;
  }
  emit message(tr("No lost or filled-in stretch after the cursor"));
  return false;
}

bool TrackPane::goToNextSuspect() {
  for (const SuspectSpan& s : document_->suspects()) {
    if (s.start_ms > document_->timeMs()) {
      document_->setTimeMs(s.start_ms);
      return true;
    }
  }
  emit message(tr("Nothing more to review after the cursor"));
  return false;
}

bool TrackPane::goToPreviousSuspect() {
  const std::vector<SuspectSpan>& suspects = document_->suspects();
  for (auto s = suspects.rbegin(); s != suspects.rend(); ++s) {
    if (s->start_ms < document_->timeMs()) {
      document_->setTimeMs(s->start_ms);
      return true;
    }
  }
  emit message(tr("Nothing to review before the cursor"));
  return false;
}

QString TrackPane::suspectCountsText() const { return ui_->suspectCounts->text(); }

void TrackPane::showSuspects() {
  suspect_list_->clear();
  const std::vector<SuspectSpan>& suspects = document_->suspects();
  const std::vector<std::string> markers = trackMarkers(document_->tracks().channels());
  std::vector<std::pair<int, std::string>> counts;
  for (std::size_t m = 0; m < markers.size(); ++m) {
    const auto n = std::count_if(suspects.begin(), suspects.end(),
                                 [m](const SuspectSpan& s) { return s.marker == m; });
    if (n > 0) counts.push_back({static_cast<int>(n), markers[m]});
  }
  std::stable_sort(counts.begin(), counts.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  QStringList per_marker;
  for (const auto& [n, marker] : counts) {
    per_marker << QString("%1 %2").arg(QString::fromStdString(marker)).arg(n);
  }
  ui_->suspectCounts->setText(
      suspects.empty() ? (document_->hasTracks() ? tr("Nothing to review.") : QString())
                       : tr("%1 to review: %2").arg(suspects.size()).arg(per_marker.join(", ")));
  for (const SuspectSpan& s : suspects) {
    const QString marker =
        s.marker < markers.size() ? QString::fromStdString(markers[s.marker]) : QString();
    const QString when = s.first_frame == s.last_frame
                             ? tr("frame %1").arg(s.first_frame)
                             : tr("frames %1–%2").arg(s.first_frame).arg(s.last_frame);
    auto* item = new QListWidgetItem(QString("%1 s  %2, %3: %4")
                                         .arg(static_cast<double>(s.start_ms) / 1000.0, 0, 'f', 2)
                                         .arg(marker, when, describeSuspect(s.reason)));
    item->setData(Qt::UserRole, QVariant::fromValue<qlonglong>(s.start_ms));
    item->setData(Qt::UserRole + 1, QVariant::fromValue<qulonglong>(s.marker));
    suspect_list_->addItem(item);
  }
  ui_->nextSuspect->setEnabled(!suspects.empty());
  ui_->previousSuspect->setEnabled(!suspects.empty());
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
  showSuspects();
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
  std::vector<double> mean(markers.size(), -1.0);
  for (std::size_t m = 0; m < markers.size(); ++m) {
    double sum = 0.0;
    std::int64_t n = 0;
    for (const Frame& frame : tracks.frames()) {
      if (m < frame.confidence.size() && markerState(frame, m) == ValueState::observed) {
        sum += frame.confidence[m];
        ++n;
      }
    }
    if (n > 0) mean[m] = sum / static_cast<double>(n);
  }
  counts_model_->setMeanConfidence(std::move(mean));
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
  std::vector<FrameMark> blobs;
  std::vector<FrameTrail> trails;
  std::vector<double> now;
  const Clip& tracks = document_->tracks();
  if (!tracks.empty()) {
    if (auto index = tracks.indexAtOrBefore(document_->timeMs())) {
      const Frame& frame = tracks[*index];
      const std::vector<std::string> markers = trackMarkers(tracks.channels());
      const auto* kept = document_->keptCandidates();
      if (ui_->blobsCheck->isChecked() && kept != nullptr && *index < kept->size()) {
        for (const markers::Candidate& c : (*kept)[*index].candidates) {
          FrameMark blob;
          blob.x = c.x;
          blob.y = c.y;
          blob.radius_px = std::max(1.5, std::sqrt(c.area_px2 / M_PI));
          blob.colour = QColor(200, 200, 200, 200);
          blobs.push_back(blob);
        }
      }
      if (ui_->trailCheck->isChecked() && focus_ && *focus_ < markers.size()) {
        const auto n = static_cast<std::size_t>(ui_->trailFrames->value());
        const std::size_t first = *index >= n ? *index - n : 0;
        const std::size_t last = std::min(tracks.size() - 1, *index + n);
        FrameTrail trail;
        for (std::size_t f = first; f <= last; ++f) {
          trail.points.emplace_back(tracks[f].values[*focus_ * 3],
                                    tracks[f].values[*focus_ * 3 + 1]);
          trail.colours.push_back(stateColour(markerState(tracks[f], *focus_)));
        }
        trail.current = *index - first;
        trails.push_back(std::move(trail));
      }
      for (std::size_t m = 0; m < markers.size(); ++m) {
        now.push_back(m < frame.confidence.size() ? frame.confidence[m] : -1.0);
        FrameMark mark;
        mark.x = frame.values[m * 3];
        mark.y = frame.values[m * 3 + 1];
        mark.radius_px = 6.0;
        mark.colour = stateColour(markerState(frame, m));
        if (document_->corrections().find(static_cast<std::int64_t>(*index), markers[m])) {
          mark.colour = QColor(90, 190, 255);  // corrected by hand
        }
        mark.label = QString::fromStdString(markers[m]);
        if (m < frame.confidence.size() && markerState(frame, m) == ValueState::observed &&
            frame.confidence[m] < kDoubtfulConfidence) {
          mark.label += QString(" %1").arg(frame.confidence[m], 0, 'f', 2);
        }
        marks.push_back(mark);
      }
    }
  }
  counts_model_->setConfidenceNow(std::move(now));
  view_->setBlobs(std::move(blobs));
  view_->setTrails(std::move(trails));
  view_->setMarks(std::move(marks));
}

void TrackPane::setFocusMarker(std::optional<std::size_t> marker) {
  focus_ = marker;
  showFrame();
}

QString TrackPane::hoverText(std::optional<std::size_t> mark, double x_px, double y_px) const {
  const Clip& tracks = document_->tracks();
  if (tracks.empty()) return {};
  const std::optional<std::size_t> index = tracks.indexAtOrBefore(document_->timeMs());
  if (!index) return {};
  const std::vector<std::string> markers = trackMarkers(tracks.channels());
  const Frame& frame = tracks[*index];
  QStringList lines;
  if (mark && *mark < markers.size()) {
    const ValueState state = markerState(frame, *mark);
    QString line = tr("%1: %2").arg(QString::fromStdString(markers[*mark]),
                                    state == ValueState::observed       ? tr("found")
                                    : state == ValueState::interpolated ? tr("filled in")
                                                                        : tr("lost"));
    if (*mark < frame.confidence.size() && state == ValueState::observed) {
      line += tr(", confidence %1").arg(frame.confidence[*mark], 0, 'f', 2);
    }
    lines << line;
  }
  const auto* kept = document_->keptCandidates();
  if (kept != nullptr && *index < kept->size()) {
    const std::vector<markers::Candidate>& blobs = (*kept)[*index].candidates;
    std::optional<std::size_t> nearest;
    double best = 6.0;
    for (std::size_t i = 0; i < blobs.size(); ++i) {
      const double d = std::hypot(blobs[i].x - x_px, blobs[i].y - y_px);
      if (d <= best) {
        best = d;
        nearest = i;
      }
    }
    if (nearest) {
      const markers::Candidate& c = blobs[*nearest];
      QString taken_by = tr("taken by no marker");
      for (std::size_t m = 0; m < markers.size(); ++m) {
        if (takenCandidate(tracks, *index, m, blobs) == static_cast<int>(*nearest)) {
          taken_by = tr("taken by %1").arg(QString::fromStdString(markers[m]));
        }
      }
      lines << tr("blob at %1, %2: area %3 px², brightness %4 (peak %5), %6")
                   .arg(c.x, 0, 'f', 1)
                   .arg(c.y, 0, 'f', 1)
                   .arg(c.area_px2, 0, 'f', 1)
                   .arg(c.mean_luma, 0, 'f', 0)
                   .arg(c.peak_luma, 0, 'f', 0)
                   .arg(taken_by);
      if (focus_ && *focus_ < markers.size() && document_->calibration() && *index > 0) {
        const Frame& previous = tracks[*index - 1];
        const std::vector<CandidateScore> scores = scoreCandidates(
            *document_->calibration(), *focus_,
            {previous.values[*focus_ * 3], previous.values[*focus_ * 3 + 1]}, blobs);
        const CandidateScore& score = scores[*nearest];
        lines << tr("for %1: %2 px from its last place, area %3 x its neutral, weight (3.2) "
                    "%4, rank %5 of %6")
                     .arg(QString::fromStdString(markers[*focus_]))
                     .arg(score.distance_px, 0, 'f', 1)
                     .arg(score.area_ratio, 0, 'f', 2)
                     .arg(score.weight, 0, 'g', 3)
                     .arg(score.rank)
                     .arg(blobs.size());
      }
    }
  }
  return lines.join("\n");
}

void TrackPane::showEvent(QShowEvent* event) {
  QWidget::showEvent(event);
  if (stale_) showFrame();
}

}  // namespace ilme::studio
