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

  void setZoomable(bool zoomable) { zoomable_ = zoomable; }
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

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mouseDoubleClickEvent(QMouseEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  void keyPressEvent(QKeyEvent* event) override;

 private:
  QRectF imageRect() const;  // where the image is drawn, widget coordinates

  QImage image_;
  std::vector<FrameMark> marks_;
  QString placeholder_;
  bool zoomable_ = false;
  double zoom_ = 1.0;
  QPointF centre_px_;  // the frame pixel at the view's centre when zoomed
  std::optional<QPointF> pan_from_;
};

}  // namespace ilme::studio
