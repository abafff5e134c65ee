// The studio's main window: the pipeline's panes in the order an animator works through them
// (calibrate, track, filter, map), the preview beside them and the timeline below.
#pragma once

#include <QMainWindow>

class QTabWidget;

namespace ilme::studio {

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(QWidget* parent = nullptr);

  QTabWidget* panes() const { return panes_; }

 private:
  QTabWidget* panes_ = nullptr;
};

}  // namespace ilme::studio
