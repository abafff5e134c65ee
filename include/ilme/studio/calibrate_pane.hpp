// CalibratePane (thesis §4): the frame at the cursor with the detector's bright regions drawn over
// it, named after identification; the threshold controls (changing one detects again at once);
// buttons that set the neutral, minimum and maximum expression times to the cursor; markers the
// detector misses placed by hand (double-click on an expression's frame); and
// "Calibrate", which runs markers::calibrateVideo on a worker thread and stores the calibration in
// the project (StudioDocument::setCalibration).
#pragma once

#include <QString>
#include <QWidget>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ilme/markers/calibration.hpp"
#include "ilme/markers/candidate.hpp"
#include "ilme/markers/identify.hpp"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QSpinBox;

namespace Ui {
class CalibratePane;
}

namespace ilme::studio {

class BackgroundJob;
class FrameView;
class StudioDocument;

// A marker calibration could not find in an expression, and where the fitted face expects it.
struct MissingMarker {
  markers::Expression expression = markers::Expression::neutral;
  std::int64_t time_ms = 0;
  std::string marker;
  double x_px = 0.0;  // frame pixels
  double y_px = 0.0;
};
using MissingMarkers = std::vector<MissingMarker>;

// The studio's message for them: every missing marker of every expression and what to do.
QString missingMessage(const MissingMarkers& missing);

class CalibratePane : public QWidget {
  Q_OBJECT
 public:
  // The layout is ui/calibrate_pane.ui; setDocument (once) wires it to the document.
  explicit CalibratePane(QWidget* parent = nullptr);
  ~CalibratePane() override;
  void setDocument(StudioDocument* document);

  // What the pane shows now (for tests and the status bar).
  const std::vector<markers::Candidate>& candidates() const { return candidates_; }
  std::size_t identifiedCount() const;
  FrameView* frameView() const { return view_; }
  BackgroundJob* job() const { return job_; }
  // The last calibration outcome shown under the button (empty before the first).
  QString resultText() const;
  // After a failed calibration: every marker not found, drawn on its expression's frame.
  const MissingMarkers& expectedMarkers() const { return expected_; }

  // Runs calibrateVideo with the document's times, threshold and hand markers (the button).
  void calibrate();
  // A double-click on the frame: the chosen marker by hand in the expression at the cursor.
  void placeByHand(double x_px, double y_px);

 signals:
  void message(const QString& text);  // for the status bar

 protected:
  void showEvent(QShowEvent* event) override;

 private:
  std::optional<markers::Expression> expressionAtCursor() const;
  void detect();
  void fillHandMarkers();  // the layout's marker ids
  void showDetectorOptions();
  void applyThreshold();
  void showExpressionTimes();

  StudioDocument* document_ = nullptr;
  std::unique_ptr<Ui::CalibratePane> ui_;
  FrameView* view_ = nullptr;
  QComboBox* mode_ = nullptr;
  QDoubleSpinBox* offset_ = nullptr;
  QSpinBox* block_size_ = nullptr;
  QSpinBox* global_threshold_ = nullptr;
  QDoubleSpinBox* min_area_ = nullptr;
  QCheckBox* show_binary_ = nullptr;
  QComboBox* hand_marker_ = nullptr;
  QLabel* detected_ = nullptr;
  std::array<QLabel*, 3> expression_labels_{};
  std::array<QPushButton*, 3> set_buttons_{};
  std::array<QPushButton*, 3> go_buttons_{};
  QPushButton* calibrate_ = nullptr;
  QLabel* result_ = nullptr;
  BackgroundJob* job_ = nullptr;
  bool stale_ = false;  // the cursor moved while the pane's tab was hidden
  std::vector<markers::Candidate> candidates_;
  markers::Identification identification_;
  bool updating_controls_ = false;
  MissingMarkers expected_;
  std::shared_ptr<MissingMarkers> pending_missing_;  // filled by the running calibration
};

}  // namespace ilme::studio
