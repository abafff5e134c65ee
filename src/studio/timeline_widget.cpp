#include "ilme/studio/timeline_widget.hpp"

#include <QContextMenuEvent>
#include <QInputDialog>
#include <QKeyEvent>
#include <QMenu>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QWheelEvent>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "ilme/media/audio_track.hpp"
#include "ilme/model/track_states.hpp"
#include "ilme/studio/background_job.hpp"
#include "ilme/studio/studio_document.hpp"

namespace ilme::studio {

namespace {

constexpr double kMargin = 10.0;
constexpr double kRulerHeight = 16.0;
constexpr double kTakesHeight = 20.0;
constexpr double kMarksHeight = 24.0;       // two rows of labels
constexpr double kEdgeGrabPx = 5.0;         // how close to a take's edge a press grabs it
constexpr std::int64_t kShortestTake = 40;  // ms; a shorter drag is a click
constexpr int kEnvelopeRateHz = 8000;       // enough for a loudness envelope

// The loudness envelope: the largest |sample| per step.
std::vector<float> envelopeOf(const media::AudioTrack& audio, std::int64_t step_ms) {
  std::vector<float> out;
  const std::int64_t per_step = std::max<std::int64_t>(1, audio.sample_rate_hz * step_ms / 1000);
  const auto channels = static_cast<std::size_t>(std::max(1, audio.channels));
  const std::size_t frames = audio.samples.size() / channels;
  for (std::size_t start = 0; start < frames; start += static_cast<std::size_t>(per_step)) {
    float peak = 0.0f;
    const std::size_t end = std::min(frames, start + static_cast<std::size_t>(per_step));
    for (std::size_t i = start * channels; i < end * channels; ++i) {
      peak = std::max(peak, std::abs(audio.samples[i]));
    }
    out.push_back(std::min(1.0f, peak));
  }
  return out;
}

QString takeName(std::size_t n) { return QString("take_%1").arg(n, 2, 10, QChar('0')); }

}  // namespace

TimelineWidget::TimelineWidget(QWidget* parent)
    : QWidget(parent), audio_job_(new BackgroundJob(this)) {
  setFocusPolicy(Qt::StrongFocus);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
  setMouseTracking(true);
  setToolTip(
      tr("Click or drag to move the cursor; drag in the takes lane (top) to make a take, drag its "
         "edges to move them, double-click to name it, right-click to delete. Ctrl+wheel zooms."));
}

void TimelineWidget::setDocument(StudioDocument* document) {
  document_ = document;
  connect(document_, &StudioDocument::timeChanged, this, [this] {
    keepCursorInView();
    update();
  });
  connect(document_, &StudioDocument::expressionTimesChanged, this, qOverload<>(&QWidget::update));
  connect(document_, &StudioDocument::projectChanged, this, [this] {
    zoom_ = 0.0;
    view_start_ms_ = 0;
    emit zoomChanged(zoom_);
    updateSpans();
    updateTakes();
    prepareAudio();
  });
  connect(document_, &StudioDocument::takesChanged, this, &TimelineWidget::updateTakes);
  connect(document_, &StudioDocument::tracksChanged, this, &TimelineWidget::updateSpans);
  connect(audio_job_, &BackgroundJob::finished, this, [this] {
    if (audio_again_) {
      audio_again_ = false;
      prepareAudio();
    }
  });
}

void TimelineWidget::updateSpans() {
  spans_.clear();
  suspect_spans_.clear();
  low_confidence_spans_.clear();
  for (const SuspectSpan& s : document_->suspects()) {
    if (s.reason != SuspectReason::lost && s.reason != SuspectReason::filled) {
      suspect_spans_.push_back({s.start_ms, s.end_ms, false});
    }
    if (s.reason == SuspectReason::low_confidence) {
      low_confidence_spans_.push_back({s.start_ms, s.end_ms, false});
    }
  }
  for (const StateSpan& span : anyMarkerStateSpans(document_->tracks())) {
    spans_.push_back({span.start_ms, span.end_ms, span.state != ValueState::interpolated});
  }
  update();
}

void TimelineWidget::updateTakes() {
  takes_.clear();
  // Without a cut list the project is one implicit take: the lane stays empty for making takes.
  const bool any = document_->hasProject() && (document_->project().cut_list_file ||
                                               !document_->project().inline_cuts.takes.empty());
  if (any) {
    try {
      takes_ = pipeline::resolveCuts(document_->project(), document_->videoInfo().nominal_fps,
                                     document_->videoInfo().duration_ms)
                   .takes;
    } catch (const std::exception&) {
      takes_.clear();  // Process all takes reports the cut list's problem with its file
    }
  }
  update();
}

// The waveform: the recording's audio decoded at a low rate on a worker, reduced to an envelope.
void TimelineWidget::prepareAudio() {
  envelope_.clear();
  update();
  if (audio_job_->isRunning()) {
    audio_again_ = true;
    audio_job_->cancel();
    return;
  }
  if (!document_->hasProject()) return;
  const pipeline::Project& project = document_->project();
  if (!project.sources.audio && !document_->videoInfo().has_audio) return;
  const auto source = project.sources.audio.value_or(project.sources.video);
  auto envelope = std::make_shared<std::vector<float>>();
  audio_job_->start(
      "waveform",
      [source, envelope](const Progress& progress) {
        media::AudioDecodeOptions options;
        options.sample_rate_hz = kEnvelopeRateHz;
        *envelope =
            envelopeOf(media::AudioTrack::decode(source, options, progress), kEnvelopeStepMs);
      },
      [this, envelope] {
        envelope_ = std::move(*envelope);
        update();
      });
}

QRectF TimelineWidget::takesLane() const {
  return {kMargin, kRulerHeight, std::max(1.0, width() - 2 * kMargin), kTakesHeight};
}

QRectF TimelineWidget::bar() const {
  const double top = kRulerHeight + kTakesHeight + kMarksHeight;
  return {kMargin, top, std::max(1.0, width() - 2 * kMargin), std::max(12.0, height() - top - 4)};
}

std::int64_t TimelineWidget::viewSpanMs() const {
  const double whole =
      static_cast<double>(std::max<std::int64_t>(1, document_ ? document_->durationMs() : 1));
  const double closest = std::min(whole, static_cast<double>(kClosestSpanMs));
  return std::max<std::int64_t>(1, std::llround(whole * std::pow(closest / whole, zoom_)));
}

double TimelineWidget::xAtTime(std::int64_t time_ms) const {
  const QRectF b = bar();
  return b.left() + b.width() * static_cast<double>(time_ms - view_start_ms_) /
                        static_cast<double>(viewSpanMs());
}

std::int64_t TimelineWidget::timeAtX(double x) const {
  const QRectF b = bar();
  const double share = std::clamp((x - b.left()) / b.width(), 0.0, 1.0);
  const std::int64_t t = view_start_ms_ + std::llround(share * static_cast<double>(viewSpanMs()));
  return std::clamp<std::int64_t>(t, 0, document_ ? document_->durationMs() : 0);
}

void TimelineWidget::setView(std::int64_t start_ms, double zoom) {
  zoom_ = std::clamp(zoom, 0.0, 1.0);
  const std::int64_t duration = document_ ? document_->durationMs() : 0;
  view_start_ms_ =
      std::clamp<std::int64_t>(start_ms, 0, std::max<std::int64_t>(0, duration - viewSpanMs()));
  update();
}

void TimelineWidget::setZoomLevel(double level) {
  if (document_ == nullptr) return;
  // Zoom about the cursor: it stays where it is on screen.
  const std::int64_t cursor = document_->timeMs();
  const double share =
      static_cast<double>(cursor - view_start_ms_) / static_cast<double>(viewSpanMs());
  const double old_zoom = zoom_;
  zoom_ = std::clamp(level, 0.0, 1.0);
  const std::int64_t span = viewSpanMs();
  zoom_ = old_zoom;
  setView(cursor - std::llround(std::clamp(share, 0.0, 1.0) * static_cast<double>(span)), level);
  emit zoomChanged(zoom_);
}

void TimelineWidget::keepCursorInView() {
  if (document_ == nullptr || zoom_ <= 0.0 || drag_ != Drag::none) return;
  const std::int64_t t = document_->timeMs();
  const std::int64_t span = viewSpanMs();
  if (t < view_start_ms_ || t > view_start_ms_ + span) setView(t - span / 4, zoom_);
}

void TimelineWidget::resizeEvent(QResizeEvent* event) {
  QWidget::resizeEvent(event);
  setView(view_start_ms_, zoom_);
}

std::int64_t TimelineWidget::snapToFrame(std::int64_t time_ms) const {
  const auto& times = document_->frameTimesMs();
  if (times.empty()) return time_ms;
  return times[document_->frameIndexAt(time_ms)];
}

void TimelineWidget::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  painter.fillRect(rect(), palette().window());
  const QRectF b = bar();
  const QRectF lane = takesLane();
  painter.fillRect(b, QColor(40, 43, 50));
  painter.fillRect(lane, QColor(48, 52, 60));
  if (document_ == nullptr || document_->frameTimesMs().empty()) return;
  painter.setClipRect(QRectF(0, 0, width(), height()));
  QFont small = painter.font();
  small.setPointSizeF(std::max(6.5, small.pointSizeF() * 0.8));
  painter.setFont(small);

  // The ruler: a tick step that leaves at least ~70 px between labels.
  const std::int64_t span = viewSpanMs();
  const double px_per_ms = b.width() / static_cast<double>(span);
  std::int64_t tick_ms = 100;
  for (std::int64_t step : {100, 200, 500, 1000, 2000, 5000, 10000, 20000, 30000, 60000, 120000}) {
    tick_ms = step;
    if (static_cast<double>(step) * px_per_ms >= 70.0) break;
  }
  painter.setPen(QColor(150, 150, 150));
  const std::int64_t first_tick = (view_start_ms_ / tick_ms) * tick_ms;
  for (std::int64_t t = first_tick; t <= view_start_ms_ + span; t += tick_ms) {
    const double x = xAtTime(t);
    if (x < b.left() - 1) continue;
    painter.drawLine(QPointF(x, kRulerHeight - 4), QPointF(x, kRulerHeight));
    const QString label = tick_ms >= 1000
                              ? QString("%1 s").arg(t / 1000)
                              : QString("%1 s").arg(static_cast<double>(t) / 1000.0, 0, 'f', 1);
    painter.drawText(QRectF(x - 35, 0, 70, kRulerHeight - 3), Qt::AlignHCenter | Qt::AlignBottom,
                     label);
  }

  // The waveform, mirrored about the bar's middle, with the state spans under it.
  for (const TimelineSpan& s : spans_) {
    const double x0 = xAtTime(s.start_ms);
    const double x1 = std::max(x0 + 2.0, xAtTime(s.end_ms));
    if (x1 < b.left() || x0 > b.right()) continue;
    painter.fillRect(QRectF(x0, b.top(), x1 - x0, b.height()).intersected(b),
                     s.lost ? QColor(200, 55, 55, 170) : QColor(230, 150, 40, 150));
  }
  // Suspects (the lost and filled ones are the spans above already).
  for (const TimelineSpan& s : suspect_spans_) {
    const double x0 = xAtTime(s.start_ms);
    const double x1 = std::max(x0 + 3.0, xAtTime(s.end_ms));
    if (x1 < b.left() || x0 > b.right()) continue;
    painter.fillRect(QRectF(x0, b.bottom() - 4.0, x1 - x0, 4.0).intersected(b),
                     QColor(170, 90, 240, 220));
  }
  for (const TimelineSpan& s : low_confidence_spans_) {
    const double x0 = xAtTime(s.start_ms);
    const double x1 = std::max(x0 + 3.0, xAtTime(s.end_ms));
    if (x1 < b.left() || x0 > b.right()) continue;
    painter.fillRect(QRectF(x0, b.top(), x1 - x0, 3.0).intersected(b), QColor(235, 210, 60, 220));
  }
  if (!envelope_.empty()) {
    const double mid = b.center().y();
    const double half = b.height() / 2.0 - 1.0;
    QPainterPath wave;
    bool started = false;
    std::vector<QPointF> lower;
    for (int px = 0; px < static_cast<int>(b.width()); ++px) {
      const std::int64_t t0 = timeAtX(b.left() + px);
      const std::int64_t t1 = std::max(t0 + 1, timeAtX(b.left() + px + 1));
      float peak = 0.0f;
      for (std::int64_t i = t0 / kEnvelopeStepMs;
           i <= t1 / kEnvelopeStepMs && i < static_cast<std::int64_t>(envelope_.size()); ++i) {
        peak = std::max(peak, envelope_[static_cast<std::size_t>(i)]);
      }
      const double h = std::sqrt(static_cast<double>(peak)) * half;  // quiet speech stays visible
      const QPointF top(b.left() + px, mid - h);
      if (!started) {
        wave.moveTo(top);
        started = true;
      } else {
        wave.lineTo(top);
      }
      lower.emplace_back(b.left() + px, mid + h);
    }
    for (auto it = lower.rbegin(); it != lower.rend(); ++it) wave.lineTo(*it);
    wave.closeSubpath();
    painter.setPen(Qt::NoPen);
    painter.setBrush(QColor(120, 190, 230, 190));
    painter.drawPath(wave);
  }

  // The takes lane.
  const std::vector<pipeline::Take>& shown =
      drag_ != Drag::none && drag_ != Drag::cursor ? drag_takes_ : takes_;
  for (const pipeline::Take& take : shown) {
    const double x0 = xAtTime(take.start_ms);
    const double x1 = std::max(x0 + 2.0, xAtTime(take.end_ms));
    if (x1 < lane.left() || x0 > lane.right()) continue;
    const QRectF band = QRectF(x0, lane.top() + 2, x1 - x0, lane.height() - 4).intersected(lane);
    painter.fillRect(band, QColor(50, 150, 140));
    painter.setPen(QColor(150, 230, 220));
    painter.drawLine(QPointF(x0, lane.top() + 1), QPointF(x0, lane.bottom() - 1));
    painter.drawLine(QPointF(x1, lane.top() + 1), QPointF(x1, lane.bottom() - 1));
    painter.setPen(QColor(235, 250, 248));
    painter.drawText(
        band.adjusted(4, 0, -2, 0), Qt::AlignLeft | Qt::AlignVCenter,
        painter.fontMetrics().elidedText(QString::fromStdString(take.name), Qt::ElideRight,
                                         static_cast<int>(band.width()) - 6));
  }

  // The calibration frames, once chosen (a new project has them all at 0); a label that would
  // touch the one before it moves down a row.
  const auto& times = document_->expressionTimesMs();
  const bool chosen = document_->calibration() || times[0] != times[1] || times[1] != times[2];
  if (chosen) {
    const QString names[] = {tr("neutral"), tr("min"), tr("max")};
    std::array<std::size_t, 3> order = {0, 1, 2};
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t c) { return times[a] < times[c]; });
    std::array<double, 2> right_of_row = {-1e9, -1e9};
    for (std::size_t e : order) {
      const double x = xAtTime(times[e]);
      painter.setPen(QColor(120, 200, 255));
      painter.drawLine(QPointF(x, lane.bottom()), QPointF(x, b.bottom()));
      const double w = painter.fontMetrics().horizontalAdvance(names[e]) + 6.0;
      const std::size_t row = x >= right_of_row[0] ? 0 : (x >= right_of_row[1] ? 1 : 0);
      right_of_row[row] = x + w;
      painter.drawText(QPointF(x + 3, lane.bottom() + (row == 0 ? 10.0 : 21.0)), names[e]);
    }
  }

  const double x = xAtTime(document_->timeMs());
  if (x >= b.left() - 1 && x <= b.right() + 1) {
    painter.setPen(QPen(QColor(255, 255, 255), 2));
    painter.drawLine(QPointF(x, 2), QPointF(x, height() - 2));
  }
}

std::optional<std::size_t> TimelineWidget::takeAt(std::int64_t time_ms) const {
  for (std::size_t i = 0; i < takes_.size(); ++i) {
    if (time_ms >= takes_[i].start_ms && time_ms < takes_[i].end_ms) return i;
  }
  return std::nullopt;
}

void TimelineWidget::mousePressEvent(QMouseEvent* event) {
  if (document_ == nullptr || !document_->hasProject()) return;
  const QPointF at = event->position();
  if (event->button() != Qt::LeftButton) return;
  const QRectF lane = takesLane();
  if (lane.contains(at)) {
    drag_takes_ = takes_;
    for (std::size_t i = 0; i < takes_.size(); ++i) {
      if (std::abs(at.x() - xAtTime(takes_[i].start_ms)) <= kEdgeGrabPx) {
        drag_ = Drag::start_edge;
        drag_take_ = i;
        return;
      }
      if (std::abs(at.x() - xAtTime(takes_[i].end_ms)) <= kEdgeGrabPx) {
        drag_ = Drag::end_edge;
        drag_take_ = i;
        return;
      }
    }
    const std::int64_t t = timeAtX(at.x());
    if (!takeAt(t)) {
      drag_ = Drag::new_take;
      drag_anchor_ms_ = snapToFrame(t);
      std::size_t n = takes_.size() + 1;
      auto taken = [&](const QString& name) {
        return std::any_of(takes_.begin(), takes_.end(),
                           [&](const pipeline::Take& k) { return k.name == name.toStdString(); });
      };
      while (taken(takeName(n))) ++n;
      drag_takes_.push_back({takeName(n).toStdString(), drag_anchor_ms_, drag_anchor_ms_});
      drag_take_ = drag_takes_.size() - 1;
      return;
    }
  }
  drag_ = Drag::cursor;
  document_->setTimeMs(timeAtX(at.x()));
}

void TimelineWidget::mouseMoveEvent(QMouseEvent* event) {
  if (document_ == nullptr) return;
  const QPointF at = event->position();
  if (drag_ == Drag::none) {
    // The cursor shape tells what a press in the takes lane does.
    bool edge = false;
    if (takesLane().contains(at)) {
      for (const pipeline::Take& take : takes_) {
        edge = edge || std::abs(at.x() - xAtTime(take.start_ms)) <= kEdgeGrabPx ||
               std::abs(at.x() - xAtTime(take.end_ms)) <= kEdgeGrabPx;
      }
    }
    setCursor(edge ? Qt::SizeHorCursor : Qt::ArrowCursor);
    return;
  }
  const std::int64_t t = snapToFrame(timeAtX(at.x()));
  switch (drag_) {
    case Drag::cursor:
      document_->setTimeMs(timeAtX(at.x()));
      return;
    case Drag::new_take:
      drag_takes_[drag_take_].start_ms = std::min(drag_anchor_ms_, t);
      drag_takes_[drag_take_].end_ms = std::max(drag_anchor_ms_, t);
      break;
    case Drag::start_edge:
      drag_takes_[drag_take_].start_ms = std::min(t, drag_takes_[drag_take_].end_ms - 1);
      break;
    case Drag::end_edge:
      drag_takes_[drag_take_].end_ms = std::max(t, drag_takes_[drag_take_].start_ms + 1);
      break;
    case Drag::none:
      break;
  }
  update();
}

void TimelineWidget::mouseReleaseEvent(QMouseEvent* event) {
  if (document_ == nullptr || event->button() != Qt::LeftButton) return;
  const Drag drag = drag_;
  drag_ = Drag::none;
  if (drag == Drag::new_take || drag == Drag::start_edge || drag == Drag::end_edge) {
    std::vector<pipeline::Take> takes = std::move(drag_takes_);
    drag_takes_.clear();
    if (drag == Drag::new_take && takes.back().durationMs() < kShortestTake) {
      document_->setTimeMs(takes.back().start_ms);  // a click in the lane: just the cursor
      update();
      return;
    }
    std::sort(takes.begin(), takes.end(), [](const pipeline::Take& a, const pipeline::Take& b) {
      return a.start_ms < b.start_ms;
    });
    if (storeTakes(std::move(takes)) && drag == Drag::new_take) {
      emit message(tr("New take: double-click it to name it, drag its edges to move them"));
    }
  }
  update();
}

void TimelineWidget::mouseDoubleClickEvent(QMouseEvent* event) {
  if (document_ == nullptr || !takesLane().contains(event->position())) return;
  if (auto i = takeAt(timeAtX(event->position().x()))) renameTake(*i);
}

void TimelineWidget::contextMenuEvent(QContextMenuEvent* event) {
  if (document_ == nullptr || !takesLane().contains(event->pos())) return;
  const auto i = takeAt(timeAtX(event->pos().x()));
  if (!i) return;
  QMenu menu(this);
  menu.addAction(tr("Name take '%1'…").arg(QString::fromStdString(takes_[*i].name)), this,
                 [this, i] { renameTake(*i); });
  menu.addAction(tr("Delete take '%1'").arg(QString::fromStdString(takes_[*i].name)), this,
                 [this, i] { deleteTake(*i); });
  menu.exec(event->globalPos());
}

bool TimelineWidget::storeTakes(std::vector<pipeline::Take> takes) {
  try {
    document_->setTakes(pipeline::CutList{std::move(takes)});
  } catch (const std::exception& error) {
    emit message(tr("The takes were not changed: %1").arg(error.what()));
    updateTakes();
    return false;
  }
  return true;
}

void TimelineWidget::renameTake(std::size_t index) {
  if (index >= takes_.size()) return;
  bool ok = false;
  const QString name =
      QInputDialog::getText(this, tr("Name the take"), tr("Take name:"), QLineEdit::Normal,
                            QString::fromStdString(takes_[index].name), &ok)
          .trimmed();
  if (!ok || name.isEmpty()) return;
  std::vector<pipeline::Take> takes = takes_;
  takes[index].name = name.toStdString();
  storeTakes(std::move(takes));
}

void TimelineWidget::deleteTake(std::size_t index) {
  if (index >= takes_.size()) return;
  std::vector<pipeline::Take> takes = takes_;
  const QString name = QString::fromStdString(takes[index].name);
  takes.erase(takes.begin() + static_cast<std::ptrdiff_t>(index));
  if (storeTakes(std::move(takes))) emit message(tr("Deleted the take '%1'").arg(name));
}

void TimelineWidget::wheelEvent(QWheelEvent* event) {
  if (document_ == nullptr || !document_->hasProject()) return;
  const double steps = event->angleDelta().y() / 120.0 + event->angleDelta().x() / 120.0;
  if (event->modifiers() & Qt::ControlModifier) {
    // Zoom about the time under the mouse.
    const std::int64_t anchor = timeAtX(event->position().x());
    const double share = (event->position().x() - bar().left()) / bar().width();
    const double old_zoom = zoom_;
    zoom_ = std::clamp(zoom_ + 0.08 * steps, 0.0, 1.0);
    const std::int64_t span = viewSpanMs();
    const double zoom = zoom_;
    zoom_ = old_zoom;
    setView(anchor - std::llround(std::clamp(share, 0.0, 1.0) * static_cast<double>(span)), zoom);
    emit zoomChanged(zoom_);
  } else {
    setView(view_start_ms_ - std::llround(steps * 0.1 * static_cast<double>(viewSpanMs())), zoom_);
  }
  event->accept();
}

std::vector<std::int64_t> TimelineWidget::spanStarts() const {
  std::vector<std::int64_t> starts;
  for (const pipeline::Take& take : takes_) starts.push_back(take.start_ms);
  for (const TimelineSpan& span : spans_) starts.push_back(span.start_ms);
  const auto& times = document_->expressionTimesMs();
  if (document_->calibration() || times[0] != times[1] || times[1] != times[2]) {
    starts.insert(starts.end(), times.begin(), times.end());
  }
  std::sort(starts.begin(), starts.end());
  starts.erase(std::unique(starts.begin(), starts.end()), starts.end());
  return starts;
}

bool TimelineWidget::goToNextSpan() {
  if (document_ == nullptr || !document_->hasProject()) return false;
  for (std::int64_t start : spanStarts()) {
    if (snapToFrame(start) > document_->timeMs()) {
      document_->setTimeMs(start);
      return true;
    }
  }
  emit message(tr("No take, calibration pose or lost or filled stretch after the cursor"));
  return false;
}

bool TimelineWidget::goToPreviousSpan() {
  if (document_ == nullptr || !document_->hasProject()) return false;
  const std::vector<std::int64_t> starts = spanStarts();
  for (auto it = starts.rbegin(); it != starts.rend(); ++it) {
    if (snapToFrame(*it) < document_->timeMs()) {
      document_->setTimeMs(*it);
      return true;
    }
  }
  emit message(tr("No take, calibration pose or lost or filled stretch before the cursor"));
  return false;
}

void TimelineWidget::step(int frames) {
  const auto& times = document_->frameTimesMs();
  if (times.empty()) return;
  const auto index = static_cast<std::int64_t>(document_->frameIndexAt(document_->timeMs()));
  const auto target =
      std::clamp<std::int64_t>(index + frames, 0, static_cast<std::int64_t>(times.size()) - 1);
  document_->setTimeMs(times[static_cast<std::size_t>(target)]);
}

void TimelineWidget::keyPressEvent(QKeyEvent* event) {
  if (document_ == nullptr) return;
  switch (event->key()) {
    case Qt::Key_Left:
      step(-1);
      break;
    case Qt::Key_Right:
      step(1);
      break;
    case Qt::Key_PageUp:
      document_->setTimeMs(document_->timeMs() - 1000);
      break;
    case Qt::Key_PageDown:
      document_->setTimeMs(document_->timeMs() + 1000);
      break;
    case Qt::Key_Home:
      document_->setTimeMs(0);
      break;
    case Qt::Key_End:
      document_->setTimeMs(document_->durationMs());
      break;
    case Qt::Key_Delete:
    case Qt::Key_Backspace:
      if (auto i = takeAt(document_->timeMs())) deleteTake(*i);
      break;
    default:
      QWidget::keyPressEvent(event);
  }
}

}  // namespace ilme::studio
