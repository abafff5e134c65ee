// FrameView: a video frame scaled to fit (aspect kept) with marks drawn over it: detected regions,
// identified or tracked markers with their names. Marks are in the frame's pixel coordinates
// (origin top-left, pixel centres at +0.5, as the detector and the tracks CSV give them). Labels
// are placed around their mark where they overlap no other label.
//
// When zoomable: the wheel zooms at the mouse, a middle or right drag pans, + / - / 0 zoom in, out
// and fit. Otherwise (the preview) the mouse and wheel go to the parent.
#pragma once

#include <QColor>
#include <QImage>
#include <QPointF>
#include <QString>
#include <QWidget>
#include <optional>
#include <vector>

namespace ilme::studio {

struct FrameMark {
  double x = 0.0;  // frame pixels
  double y = 0.0;
  double radius_px = 4.0;  // frame pixels (drawn at least 3 screen pixels)
  QColor colour = Qt::green;
  QString label;        // drawn beside the mark; empty = none
  bool dashed = false;  // an expected place rather than a detected one
};

// A marker's path over nearby frames (the Track pane's trail): frame pixels, oldest first;
// `current` is the index of the frame shown. Past points are drawn solid, future ones dashed.
struct FrameTrail {
  std::vector<QPointF> points;
  std::vector<QColor> colours;  // one per point (the marker's state there)
  std::size_t current = 0;
};

class FrameView : public QWidget {
  Q_OBJECT
 public:
  explicit FrameView(QWidget* parent = nullptr);

  void setImage(const QImage& image);
  const QImage& image() const { return image_; }
  void setMarks(std::vector<FrameMark> marks);
  const std::vector<FrameMark>& marks() const { return marks_; }
  // Text shown when there is no image.
  void setPlaceholder(const QString& text);
  // Detected blobs drawn under the marks (small, thin; never dragged), and trails under those.
  void setBlobs(std::vector<FrameMark> blobs);
  const std::vector<FrameMark>& blobs() const { return blobs_; }
  void setTrails(std::vector<FrameTrail> trails);
  const std::vector<FrameTrail>& trails() const { return trails_; }
  // A magnifier (magnification x the view's scale, a circle of 2 x kMagnifierRadius screen px)
  // beside the mouse, centred on the mark under it, else on the pixel under it.
  void setMagnifier(bool on);
  bool magnifier() const { return magnifier_; }
  // The frame pixel the magnifier shows, nullopt when it is not drawn.
  std::optional<QPointF> magnifiedPixel() const;
  static constexpr double kMagnifierRadius = 80.0;
  static constexpr double kMagnification = 4.0;

  void setZoomable(bool zoomable) { zoomable_ = zoomable; }
  // When on, a left drag moves a mark (markDragged on release) and a right click without a drag
  // asks for a menu (contextMenuAt). The Track pane's correction editing.
  void setMarksDraggable(bool draggable) { draggable_ = draggable; }
  // The mark under a widget position (within its radius, at least 8 screen pixels), or nullopt.
  std::optional<std::size_t> markAt(const QPointF& widget_position) const;
  // Where a frame pixel is drawn, widget coordinates.
  QPointF widgetPositionOf(double x_px, double y_px) const;
  // 1 = the whole frame fits; up to 16.
  double zoom() const { return zoom_; }
  void setZoom(double zoom, std::optional<QPointF> anchor_widget = std::nullopt);
  void zoomIn() { setZoom(zoom_ * 1.25); }
  void zoomOut() { setZoom(zoom_ / 1.25); }
  void fitToView();

  QSize sizeHint() const override { return {640, 360}; }
  // The frame pixel under a widget position, or nullopt outside the image.
  std::optional<QPointF> framePixelAt(const QPointF& widget_position) const;

 signals:
  // A double-click on the image, in frame pixels (the calibration's "give a marker by hand").
  void doubleClicked(double x_px, double y_px);
  // A mark dragged to a new place (frame pixels); the modifiers held at the release.
  void markDragged(std::size_t mark, double x_px, double y_px, Qt::KeyboardModifiers modifiers);
  // A right click at this frame pixel, on `mark` (nullopt: on none); `global` for a QMenu.
  void contextMenuAt(std::optional<std::size_t> mark, double x_px, double y_px, QPoint global);
  // The mouse rests over this frame pixel (no button held), on `mark` (nullopt: on none).
  void hovered(std::optional<std::size_t> mark, double x_px, double y_px, QPoint global);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void keyPressEvent(QKeyEvent* event) override;
  void leaveEvent(QEvent* event) override;

 private:
  QRectF imageRect() const;  // where the image is drawn, widget coordinates
  void paintMagnifier(QPainter& painter, const QRectF& target);

  QImage image_;
  std::vector<FrameMark> marks_;
  std::vector<FrameMark> blobs_;
  std::vector<FrameTrail> trails_;
  bool magnifier_ = false;
  std::optional<QPointF> hover_;  // widget position of the resting mouse
  QString placeholder_;
  bool zoomable_ = false;
  double zoom_ = 1.0;
  QPointF centre_px_;  // the frame pixel at the view's centre when zoomed
  std::optional<QPointF> pan_from_;
  bool draggable_ = false;
  std::optional<std::size_t> dragging_;  // the mark a left drag moves
  QPointF right_press_;                  // where a right press began (a click, or a pan)
};

}  // namespace ilme::studio
