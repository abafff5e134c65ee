// FilterPane (thesis §3.5, §9): one marker channel raw (the tracks) against filtered (the
// project's marker smoothing, pipeline::markerSmoothingFilter, as `ilme process` runs it), with
// the smoothing and its parameters (the project's MarkerFilterSettings) editable live, and the
// normalized face value the rig will see.
#pragma once

#include <QWidget>
#include <memory>

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QSpinBox;

namespace Ui {
class FilterPane;
}

namespace ilme::studio {

class PlotWidget;
class StudioDocument;

class FilterPane : public QWidget {
  Q_OBJECT
 public:
  // The layout is ui/filter_pane.ui; setDocument (once) wires it to the document.
  explicit FilterPane(QWidget* parent = nullptr);
  ~FilterPane() override;
  void setDocument(StudioDocument* document);

  PlotWidget* plot() const { return plot_; }
  // The channel plotted, e.g. "lip_lower.y".
  QString channel() const;
  void setChannel(const QString& marker, const QString& axis);

 private:
  void fillMarkers();
  void showSettings();
  void applySettings();
  void replot();
  void showValueAtCursor();

  StudioDocument* document_ = nullptr;
  std::unique_ptr<Ui::FilterPane> ui_;
  PlotWidget* plot_ = nullptr;
  QComboBox* marker_ = nullptr;
  QComboBox* axis_ = nullptr;
  QComboBox* view_span_ = nullptr;
  QComboBox* smoothing_ = nullptr;
  QSpinBox* window_ = nullptr;
  QDoubleSpinBox* min_cutoff_ = nullptr;
  QDoubleSpinBox* beta_ = nullptr;
  QLabel* value_ = nullptr;
  bool updating_controls_ = false;
};

}  // namespace ilme::studio
