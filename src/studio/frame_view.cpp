#include "ilme/studio/frame_view.hpp"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QWheelEvent>
#include <algorithm>
#include <array>
#include <cmath>

namespace ilme::studio {

namespace {

constexpr double kLargestZoom = 16.0;

}  // namespace

FrameView::FrameView(QWidget* parent) : QWidget(parent) {
  setMinimumSize(240, 160);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
  setFocusPolicy(Qt::ClickFocus);
  setMouseTracking(true);  // hover: the Track pane's blob scores and the magnifier
}

void FrameView::setBlobs(std::vector<FrameMark> blobs) {
  blobs_ = std::move(blobs);
  update();
}

void FrameView::setTrails(std::vector<FrameTrail> trails) {
  trails_ = std::move(trails);
  update();
}

void FrameView::setMagnifier(bool on) {
  magnifier_ = on;
  update();
}

std::optional<QPointF> FrameView::magnifiedPixel() const {
  if (!magnifier_ || !hover_ || image_.isNull()) return std::nullopt;
  if (auto mark = markAt(*hover_)) return QPointF(marks_[*mark].x, marks_[*mark].y);
  return framePixelAt(*hover_);
}

void FrameView::leaveEvent(QEvent* event) {
  hover_.reset();
  if (magnifier_) update();
  QWidget::leaveEvent(event);
}

void FrameView::setImage(const QImage& image) {
  if (image.size() != image_.size()) {
    zoom_ = 1.0;
    centre_px_ = QPointF(image.width() / 2.0, image.height() / 2.0);
  }
  image_ = image;
  update();
}

void FrameView::setMarks(std::vector<FrameMark> marks) {
  marks_ = std::move(marks);
  update();
}

void FrameView::setPlaceholder(const QString& text) {
  placeholder_ = text;
  update();
}

void FrameView::fitToView() {
  zoom_ = 1.0;
  centre_px_ = QPointF(image_.width() / 2.0, image_.height() / 2.0);
  update();
}

void FrameView::setZoom(double zoom, std::optional<QPointF> anchor_widget) {
  if (image_.isNull()) return;
  const double next = std::clamp(zoom, 1.0, kLargestZoom);
  // The frame pixel under the anchor stays under it.
  const QPointF anchor = anchor_widget.value_or(QPointF(width() / 2.0, height() / 2.0));
  const QRectF before = imageRect();
  const double scale_before = before.width() / image_.width();
  const QPointF pixel = (anchor - before.topLeft()) / scale_before;
  zoom_ = next;
  const double fit = std::min(static_cast<double>(width()) / image_.width(),
                              static_cast<double>(height()) / image_.height());
  const double scale = fit * zoom_;
  centre_px_ = pixel - (anchor - QPointF(width() / 2.0, height() / 2.0)) / scale;
  update();
}

QRectF FrameView::imageRect() const {
  if (image_.isNull()) return {};
  const double scale = std::min(static_cast<double>(width()) / image_.width(),
                                static_cast<double>(height()) / image_.height()) *
                       zoom_;
  const double w = image_.width() * scale;
  const double h = image_.height() * scale;
  if (zoom_ <= 1.0) return {(width() - w) / 2.0, (height() - h) / 2.0, w, h};
  // Zoomed: centre_px_ at the widget's centre, kept so the image covers what it can.
  double left = width() / 2.0 - centre_px_.x() * scale;
  double top = height() / 2.0 - centre_px_.y() * scale;
  left = w > width() ? std::clamp(left, width() - w, 0.0) : (width() - w) / 2.0;
  top = h > height() ? std::clamp(top, height() - h, 0.0) : (height() - h) / 2.0;
  return {left, top, w, h};
}

std::optional<QPointF> FrameView::framePixelAt(const QPointF& widget_position) const {
  const QRectF target = imageRect();
  if (target.isEmpty() || !target.contains(widget_position)) return std::nullopt;
  const double scale = target.width() / image_.width();
  return (widget_position - target.topLeft()) / scale;
}

void FrameView::mouseDoubleClickEvent(QMouseEvent* event) {
  if (auto p = framePixelAt(event->position())) emit doubleClicked(p->x(), p->y());
}

std::optional<std::size_t> FrameView::markAt(const QPointF& widget_position) const {
  const QRectF target = imageRect();
  if (image_.isNull() || target.width() <= 0) return std::nullopt;
  const double scale = target.width() / std::max(1, image_.width());
  std::optional<std::size_t> best;
  double best_distance = 0.0;
  for (std::size_t i = 0; i < marks_.size(); ++i) {
    const QPointF at = widgetPositionOf(marks_[i].x, marks_[i].y);
    const double distance = std::hypot(at.x() - widget_position.x(), at.y() - widget_position.y());
    if (distance <= std::max(8.0, marks_[i].radius_px * scale) &&
        (!best || distance < best_distance)) {
      best = i;
      best_distance = distance;
    }
  }
  return best;
}

QPointF FrameView::widgetPositionOf(double x_px, double y_px) const {
  const QRectF target = imageRect();
  const double scale = target.width() / std::max(1, image_.width());
  return target.topLeft() + QPointF(x_px, y_px) * scale;
}

void FrameView::mousePressEvent(QMouseEvent* event) {
  if (draggable_ && event->button() == Qt::LeftButton) {
    dragging_ = markAt(event->position());
    if (dragging_) {
      setCursor(Qt::ClosedHandCursor);
      return;
    }
  }
  if (event->button() == Qt::RightButton) right_press_ = event->position();
  if (zoomable_ && (event->button() == Qt::MiddleButton || event->button() == Qt::RightButton)) {
    pan_from_ = event->position();
    setCursor(Qt::ClosedHandCursor);
    return;
  }
  event->ignore();
}

void FrameView::mouseMoveEvent(QMouseEvent* event) {
  if (dragging_) {
    if (auto at = framePixelAt(event->position())) {
      marks_[*dragging_].x = at->x();
      marks_[*dragging_].y = at->y();
      update();
    }
    return;
  }
  if (!pan_from_) {
    if (event->buttons() == Qt::NoButton) {
      hover_ = event->position();
      if (magnifier_) update();
      if (auto at = framePixelAt(event->position())) {
        emit hovered(markAt(event->position()), at->x(), at->y(),
                     event->globalPosition().toPoint());
      }
    }
    event->ignore();
    return;
  }
  const QRectF target = imageRect();
  const double scale = target.width() / std::max(1, image_.width());
  // Re-centre on the shown rectangle first, so clamping at an edge does not store a lag.
  centre_px_ = (QPointF(width() / 2.0, height() / 2.0) - target.topLeft()) / scale;
  centre_px_ -= (event->position() - *pan_from_) / scale;
  pan_from_ = event->position();
  update();
}

void FrameView::mouseReleaseEvent(QMouseEvent* event) {
  if (dragging_ && event->button() == Qt::LeftButton) {
    const std::size_t mark = *dragging_;
    dragging_.reset();
    unsetCursor();
    if (auto at = framePixelAt(event->position())) {
      emit markDragged(mark, at->x(), at->y(), event->modifiers());
    }
    return;
  }
  if (draggable_ && event->button() == Qt::RightButton) {
    const QPointF moved = event->position() - right_press_;
    if (std::hypot(moved.x(), moved.y()) < 4.0) {
      if (auto at = framePixelAt(event->position())) {
        emit contextMenuAt(markAt(event->position()), at->x(), at->y(),
                           event->globalPosition().toPoint());
      }
    }
  }
  if (!pan_from_) {
    event->ignore();
    return;
  }
  pan_from_.reset();
  unsetCursor();
}

void FrameView::wheelEvent(QWheelEvent* event) {
  if (!zoomable_ || image_.isNull()) {
    event->ignore();
    return;
  }
  const double steps = event->angleDelta().y() / 120.0;
  setZoom(zoom_ * std::pow(1.25, steps), event->position());
  event->accept();
}

void FrameView::keyPressEvent(QKeyEvent* event) {
  if (!zoomable_) {
    event->ignore();
    return;
  }
  switch (event->key()) {
    case Qt::Key_Plus:
    case Qt::Key_Equal:
      zoomIn();
      break;
    case Qt::Key_Minus:
      zoomOut();
      break;
    case Qt::Key_0:
      fitToView();
      break;
    default:
      QWidget::keyPressEvent(event);
  }
}

void FrameView::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  painter.fillRect(rect(), QColor(24, 26, 30));
  if (image_.isNull()) {
    painter.setPen(QColor(170, 170, 170));
    painter.drawText(rect().adjusted(12, 12, -12, -12), Qt::AlignCenter | Qt::TextWordWrap,
                     placeholder_);
    return;
  }
  const QRectF target = imageRect();
  painter.setRenderHint(QPainter::SmoothPixmapTransform, zoom_ < 3.0);
  painter.drawImage(target, image_);
  painter.setRenderHint(QPainter::Antialiasing);
  const double scale = target.width() / image_.width();
  QFont font = painter.font();
  font.setPointSizeF(std::max(7.0, font.pointSizeF() * 0.85));
  painter.setFont(font);
  const QFontMetricsF metrics(font);
  // Trails, then blobs, under the marks.
  for (const FrameTrail& trail : trails_) {
    for (std::size_t i = 0; i + 1 < trail.points.size(); ++i) {
      QPen pen(trail.colours[i + 1], i < trail.current ? 1.6 : 1.2);
      if (i >= trail.current) pen.setStyle(Qt::DashLine);
      painter.setPen(pen);
      painter.drawLine(target.topLeft() + trail.points[i] * scale,
                       target.topLeft() + trail.points[i + 1] * scale);
    }
    for (std::size_t i = 0; i < trail.points.size(); ++i) {
      painter.setPen(Qt::NoPen);
      painter.setBrush(trail.colours[i]);
      const double r = i == trail.current ? 2.5 : 1.6;
      painter.drawEllipse(target.topLeft() + trail.points[i] * scale, r, r);
    }
  }
  for (const FrameMark& blob : blobs_) {
    const QPointF centre = target.topLeft() + QPointF(blob.x, blob.y) * scale;
    const double r = std::max(2.5, blob.radius_px * scale);
    painter.setPen(QPen(blob.colour, 1.0, Qt::DotLine));
    painter.setBrush(Qt::NoBrush);
    painter.drawEllipse(centre, r, r);
  }
  // Marks; then each label at the first spot around its mark that overlaps no label placed
  // before it and no other mark (else the first spot).
  std::vector<QRectF> taken;
  std::vector<std::pair<QPointF, double>> circles;
  for (const FrameMark& mark : marks_) {
    const QPointF centre(target.left() + mark.x * scale, target.top() + mark.y * scale);
    const double r = std::max(5.0, mark.radius_px * scale);
    circles.emplace_back(centre, r);
    QPen pen(mark.colour, mark.dashed ? 2.0 : 1.5);
    if (mark.dashed) pen.setStyle(Qt::DashLine);
    painter.setPen(pen);
    painter.setBrush(Qt::NoBrush);
    painter.drawEllipse(centre, r, r);
  }
  for (std::size_t i = 0; i < marks_.size(); ++i) {
    const FrameMark& mark = marks_[i];
    if (mark.label.isEmpty()) continue;
    const auto [centre, r] = circles[i];
    const QSizeF size(metrics.horizontalAdvance(mark.label) + 2.0, metrics.height());
    const std::array<QPointF, 8> corners = {
        centre + QPointF(r + 2, -r - size.height()),
        centre + QPointF(r + 2, -size.height() / 2),
        centre + QPointF(r + 2, r),
        centre + QPointF(-r - 2 - size.width(), -r - size.height()),
        centre + QPointF(-r - 2 - size.width(), -size.height() / 2),
        centre + QPointF(-r - 2 - size.width(), r),
        centre + QPointF(-size.width() / 2, -r - 2 - size.height()),
        centre + QPointF(-size.width() / 2, r + 2)};
    QRectF chosen(corners[0], size);
    for (const QPointF& corner : corners) {
      const QRectF box(corner, size);
      const bool clear = std::none_of(taken.begin(), taken.end(),
                                      [&](const QRectF& t) { return t.intersects(box); }) &&
                         std::none_of(circles.begin(), circles.end(), [&](const auto& c) {
                           const QRectF around(c.first - QPointF(c.second, c.second),
                                               QSizeF(2 * c.second, 2 * c.second));
                           return around.intersects(box);
                         });
      if (clear) {
        chosen = box;
        break;
      }
    }
    taken.push_back(chosen);
    const QPointF baseline = chosen.bottomLeft() + QPointF(1.0, -metrics.descent());
    painter.setPen(QColor(0, 0, 0, 200));
    painter.drawText(baseline + QPointF(1, 1), mark.label);
    painter.setPen(mark.colour);
    painter.drawText(baseline, mark.label);
  }
  paintMagnifier(painter, target);
}

void FrameView::paintMagnifier(QPainter& painter, const QRectF& target) {
  const std::optional<QPointF> centre_px = magnifiedPixel();
  if (!centre_px) return;
  const double scale = target.width() / image_.width() * kMagnification;
  const double r = kMagnifierRadius;
  // Up and to the right of the mouse, kept inside the widget.
  QPointF centre = *hover_ + QPointF(r + 16.0, -r - 16.0);
  centre.setX(centre.x() + r > width() ? hover_->x() - r - 16.0 : centre.x());
  centre.setY(centre.y() - r < 0 ? hover_->y() + r + 16.0 : centre.y());
  QPainterPath circle;
  circle.addEllipse(centre, r, r);
  painter.save();
  painter.setClipPath(circle);
  painter.fillPath(circle, QColor(24, 26, 30));
  const QRectF source(centre_px->x() - r / scale, centre_px->y() - r / scale, 2 * r / scale,
                      2 * r / scale);
  painter.setRenderHint(QPainter::SmoothPixmapTransform, false);
  painter.drawImage(QRectF(centre - QPointF(r, r), QSizeF(2 * r, 2 * r)), image_, source);
  auto at = [&](double x, double y) { return centre + (QPointF(x, y) - *centre_px) * scale; };
  for (const FrameMark& blob : blobs_) {
    painter.setPen(QPen(blob.colour, 1.0, Qt::DotLine));
    painter.setBrush(Qt::NoBrush);
    const double br = std::max(3.0, blob.radius_px * scale);
    painter.drawEllipse(at(blob.x, blob.y), br, br);
  }
  for (const FrameMark& mark : marks_) {
    painter.setPen(QPen(mark.colour, 1.5));
    painter.setBrush(Qt::NoBrush);
    const QPointF p = at(mark.x, mark.y);
    painter.drawLine(p - QPointF(6, 0), p + QPointF(6, 0));
    painter.drawLine(p - QPointF(0, 6), p + QPointF(0, 6));
  }
  painter.restore();
  painter.setPen(QPen(QColor(230, 230, 230), 1.5));
  painter.setBrush(Qt::NoBrush);
  painter.drawEllipse(centre, r, r);
}

}  // namespace ilme::studio
