#include "ilme/studio/timeline_widget.hpp"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <algorithm>
#include <cmath>

#include "ilme/model/track_states.hpp"
#include "ilme/studio/studio_document.hpp"

namespace ilme::studio {

namespace {

constexpr double kMargin = 10.0;

}  // namespace

TimelineWidget::TimelineWidget(StudioDocument* document, QWidget* parent)
    : QWidget(parent), document_(document) {
  setFocusPolicy(Qt::StrongFocus);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
  setToolTip("Current time: click or drag; arrow keys step a frame, Page Up/Down a second");
  connect(document_, &StudioDocument::timeChanged, this, qOverload<>(&QWidget::update));
  connect(document_, &StudioDocument::expressionTimesChanged, this, qOverload<>(&QWidget::update));
  connect(document_, &StudioDocument::projectChanged, this, &TimelineWidget::updateSpans);
  connect(document_, &StudioDocument::projectChanged, this, &TimelineWidget::updateTakes);
  connect(document_, &StudioDocument::tracksChanged, this, &TimelineWidget::updateSpans);
}

void TimelineWidget::updateSpans() {
  spans_.clear();
  for (const StateSpan& span : anyMarkerStateSpans(document_->tracks())) {
    spans_.push_back({span.start_ms, span.end_ms, span.state != ValueState::interpolated});
  }
  update();
}

void TimelineWidget::updateTakes() {
  takes_.clear();
  if (document_->hasProject()) {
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

QRectF TimelineWidget::bar() const {
  return {kMargin, 16.0, std::max(1.0, width() - 2 * kMargin), std::max(8.0, height() - 32.0)};
}

double TimelineWidget::xAtTime(std::int64_t time_ms) const {
  const QRectF b = bar();
  const double duration = static_cast<double>(std::max<std::int64_t>(1, document_->durationMs()));
  return b.left() + b.width() * static_cast<double>(time_ms) / duration;
}

std::int64_t TimelineWidget::timeAtX(double x) const {
  const QRectF b = bar();
  const double share = std::clamp((x - b.left()) / b.width(), 0.0, 1.0);
  return std::llround(share * static_cast<double>(document_->durationMs()));
}

void TimelineWidget::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  painter.fillRect(rect(), palette().window());
  const QRectF b = bar();
  painter.fillRect(b, QColor(58, 62, 70));
  if (document_->frameTimesMs().empty()) return;
  // Seconds ticks.
  painter.setPen(QColor(150, 150, 150));
  const std::int64_t duration = document_->durationMs();
  const std::int64_t tick_ms = duration > 60000 ? 10000 : (duration > 15000 ? 5000 : 1000);
  QFont small = painter.font();
  small.setPointSizeF(std::max(6.5, small.pointSizeF() * 0.8));
  painter.setFont(small);
  for (std::int64_t t = 0; t <= duration; t += tick_ms) {
    const double x = xAtTime(t);
    painter.drawLine(QPointF(x, b.top() - 3), QPointF(x, b.top()));
    painter.drawText(QRectF(x - 20, b.bottom() + 1, 40, 14), Qt::AlignHCenter | Qt::AlignTop,
                     QString::number(t / 1000) + " s");
  }
  for (const TimelineSpan& span : spans_) {
    const double x0 = xAtTime(span.start_ms);
    const double x1 = std::max(x0 + 2.0, xAtTime(span.end_ms));
    painter.fillRect(QRectF(x0, b.top(), x1 - x0, b.height()),
                     span.lost ? QColor(220, 60, 60) : QColor(240, 160, 40));
  }
  // Takes: a band along the bar's top with the take's name.
  for (const pipeline::Take& take : takes_) {
    const double x0 = xAtTime(take.start_ms);
    const double x1 = std::max(x0 + 2.0, xAtTime(take.end_ms));
    const QRectF band(x0, b.top(), x1 - x0, 5.0);
    painter.fillRect(band, QColor(60, 170, 160));
    painter.setPen(QColor(150, 220, 210));
    painter.drawText(QRectF(x0 + 2, b.top() + 5, x1 - x0 - 4, b.height() - 5),
                     Qt::AlignLeft | Qt::AlignVCenter, QString::fromStdString(take.name));
  }
  // The calibration frames, once chosen (a new project has them all at 0).
  const auto& times = document_->expressionTimesMs();
  const bool chosen = document_->calibration() || times[0] != times[1] || times[1] != times[2];
  const char* names[] = {"N", "-", "+"};
  for (std::size_t e = 0; e < 3 && chosen; ++e) {
    const double x = xAtTime(times[e]);
    painter.setPen(QColor(120, 200, 255));
    painter.drawLine(QPointF(x, b.top()), QPointF(x, b.bottom()));
    painter.drawText(QPointF(x - 3, b.top() - 4), names[e]);
  }
  const double x = xAtTime(document_->timeMs());
  painter.setPen(QPen(QColor(255, 255, 255), 2));
  painter.drawLine(QPointF(x, 2), QPointF(x, height() - 2));
}

void TimelineWidget::mousePressEvent(QMouseEvent* event) {
  document_->setTimeMs(timeAtX(event->position().x()));
}

void TimelineWidget::mouseMoveEvent(QMouseEvent* event) {
  if (event->buttons() & Qt::LeftButton) document_->setTimeMs(timeAtX(event->position().x()));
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
    default:
      QWidget::keyPressEvent(event);
  }
}

}  // namespace ilme::studio
