#include "ilme/studio/calibrate_pane.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QPushButton>
#include <QSpinBox>
#include <QToolButton>
#include <algorithm>
#include <cmath>
#include <memory>

#include "ilme/markers/calibrate_video.hpp"
#include "ilme/markers/detector.hpp"
#include "ilme/media/video_source.hpp"
#include "ilme/studio/background_job.hpp"
#include "ilme/studio/frame_view.hpp"
#include "ilme/studio/studio_document.hpp"
#include "pane_visibility.hpp"
#include "ui_calibrate_pane.h"

namespace ilme::studio {

namespace {

using markers::Expression;

markers::MarkerLayout layoutOf(const StudioDocument& document) {
  return document.calibration() ? document.calibration()->layout : markers::defaultMarkerLayout();
}

QString seconds(std::int64_t ms) {
  return QString::number(static_cast<double>(ms) / 1000.0, 'f', 3);
}

// How calibration identifies the minimum and maximum against the actor's neutral
// (markers/calibration.cpp): the overlay and the failure diagnosis use the same, so what the pane
// names is what calibration will find.
markers::IdentifyOptions againstNeutralOptions() {
  markers::IdentifyOptions o;
  o.method = markers::IdentifyMethod::similarity;
  o.mirror = markers::MirrorMode::no;
  o.outlier_fraction = 0.9;
  o.max_rotation_deg = 25.0;
  o.min_scale = 0.75;
  o.max_scale = 1.33;
  return o;
}

// Identification at each expression's frame as calibration does it (neutral against the layout's
// shape, min and max against the neutral found), with hand-given markers counting as found: every
// marker not found, with where the fitted face puts it. Calibration itself stops at the first
// expression that fails; this names them all at once.
MissingMarkers diagnoseMissing(const std::filesystem::path& video,
                               const markers::CalibrateVideoOptions& options) {
  MissingMarkers out;
  media::VideoSource source(video);
  markers::MarkerDetector detector(options.detector);
  const markers::MarkerLayout& layout = options.layout;
  std::vector<markers::Point2d> neutral = markers::nominalPositions(layout);
  bool against_neutral = false;
  for (Expression e : markers::kExpressions) {
    const media::VideoFrame frame = source.frameAt(options.times_ms[static_cast<std::size_t>(e)]);
    const std::vector<markers::Candidate> candidates = detector.detect(frame);
    const markers::IdentifyOptions identify =
        against_neutral ? againstNeutralOptions() : markers::IdentifyOptions{};
    std::vector<markers::Point2d> points = markers::centres(candidates);
    const auto hand = options.hand.find(e);
    std::vector<bool> by_hand(layout.size(), false);
    if (hand != options.hand.end()) {
      for (std::size_t m = 0; m < layout.size(); ++m) {
        const auto it = hand->second.find(layout.markers[m].id);
        if (it == hand->second.end()) continue;
        by_hand[m] = true;
        points.push_back({it->second.x, it->second.y});
      }
    }
    const markers::Identification id = markers::identifyPoints(layout, neutral, points, identify);
    std::vector<markers::Point2d> found(layout.size());
    for (std::size_t m = 0; m < layout.size(); ++m) {
      const bool ok =
          by_hand[m] || (m < id.candidate_of_marker.size() && id.candidate_of_marker[m]);
      const markers::Point2d expected = id.image_from_reference.apply(neutral[m]);
      if (!ok) {
        out.push_back({e, frame.time_ms, layout.markers[m].id, expected.x, expected.y});
        found[m] = expected;
      } else {
        found[m] = m < id.candidate_of_marker.size() && id.candidate_of_marker[m]
                       ? points[*id.candidate_of_marker[m]]
                       : expected;
      }
    }
    if (e == Expression::neutral) {
      neutral = found;  // min and max are identified against the actor's own neutral
      against_neutral = true;
    }
  }
  return out;
}

}  // namespace

CalibratePane::CalibratePane(QWidget* parent)
    : QWidget(parent), ui_(std::make_unique<Ui::CalibratePane>()), job_(new BackgroundJob(this)) {
  ui_->setupUi(this);
  setObjectName("calibratePane");
  view_ = ui_->frameView;
  view_->setPlaceholder(tr("Open a project or a video (File menu) to calibrate."));
  view_->setZoomable(true);
  connect(ui_->frameZoomIn, &QToolButton::clicked, view_, &FrameView::zoomIn);
  connect(ui_->frameZoomOut, &QToolButton::clicked, view_, &FrameView::zoomOut);
  connect(ui_->frameZoomFit, &QToolButton::clicked, view_, &FrameView::fitToView);
  mode_ = ui_->thresholdMode;
  mode_->addItems({tr("adaptive (local mean)"), tr("global")});
  offset_ = ui_->thresholdOffset;
  block_size_ = ui_->thresholdBlockSize;
  global_threshold_ = ui_->thresholdGlobal;
  min_area_ = ui_->thresholdMinArea;
  show_binary_ = ui_->showThresholdImage;
  detected_ = ui_->detectedCount;
  hand_marker_ = ui_->handMarker;
  calibrate_ = ui_->calibrateButton;
  result_ = ui_->calibrationResult;
  expression_labels_ = {ui_->timeNeutral, ui_->timeMinimum, ui_->timeMaximum};
  set_buttons_ = {ui_->setNeutral, ui_->setMinimum, ui_->setMaximum};
  go_buttons_ = {ui_->goNeutral, ui_->goMinimum, ui_->goMaximum};
  calibrate_->setEnabled(false);
}

CalibratePane::~CalibratePane() = default;

void CalibratePane::setDocument(StudioDocument* document) {
  document_ = document;
  for (Expression e : markers::kExpressions) {
    const auto i = static_cast<std::size_t>(e);
    connect(set_buttons_[i], &QPushButton::clicked, this,
            [this, e] { document_->setExpressionTimeMs(e, document_->timeMs()); });
    connect(go_buttons_[i], &QPushButton::clicked, this,
            [this, i] { document_->setTimeMs(document_->expressionTimesMs()[i]); });
  }
  connect(ui_->clearHand, &QPushButton::clicked, this, [this] {
    if (auto e = expressionAtCursor()) document_->clearHandMarkers(*e);
  });
  connect(view_, &FrameView::doubleClicked, this, &CalibratePane::placeByHand);
  connect(document_, &StudioDocument::handMarkersChanged, this, &CalibratePane::detect);
  for (auto* spin : {offset_, min_area_}) {
    connect(spin, &QDoubleSpinBox::valueChanged, this, &CalibratePane::applyThreshold);
  }
  for (auto* spin : {block_size_, global_threshold_}) {
    connect(spin, &QSpinBox::valueChanged, this, &CalibratePane::applyThreshold);
  }
  connect(mode_, &QComboBox::currentIndexChanged, this, &CalibratePane::applyThreshold);
  connect(calibrate_, &QPushButton::clicked, this, &CalibratePane::calibrate);
  connect(show_binary_, &QCheckBox::toggled, this, &CalibratePane::detect);
  connect(document_, &StudioDocument::timeChanged, this, &CalibratePane::detect);
  connect(document_, &StudioDocument::projectChanged, this, [this] {
    job_->cancel();  // a result for the previous project must not land in this one
    expected_.clear();
    result_->setStyleSheet({});
    result_->setText(document_->calibration()
                         ? tr("Calibrated: %1")
                               .arg(QString::fromStdString(document_->calibrationPath().string()))
                         : tr("Not calibrated yet."));
    fillHandMarkers();
    showDetectorOptions();
    showExpressionTimes();
    detect();
  });
  connect(document_, &StudioDocument::detectorOptionsChanged, this, [this] {
    showDetectorOptions();
    detect();
  });
  connect(document_, &StudioDocument::calibrationChanged, this, [this] {
    fillHandMarkers();
    detect();
  });
  connect(document_, &StudioDocument::expressionTimesChanged, this,
          &CalibratePane::showExpressionTimes);
  connect(job_, &BackgroundJob::finished, this,
          [this](BackgroundJob::Outcome outcome, const QString& text) {
            showExpressionTimes();  // enables Calibrate again
            if (outcome == BackgroundJob::Outcome::failed) {
              if (pending_missing_) expected_ = *pending_missing_;
              pending_missing_.reset();
              detect();  // draws the expected spots on an expression's frame
              result_->setStyleSheet("color: #e05050;");
              result_->setText(tr("Calibration failed: %1").arg(text));
              emit message(tr("Calibration failed; see the Calibrate pane for what to do"));
            } else if (outcome == BackgroundJob::Outcome::cancelled) {
              result_->setText(tr("Calibration cancelled."));
            }
          });
  fillHandMarkers();
  showDetectorOptions();
  showExpressionTimes();
}

QString missingMessage(const MissingMarkers& missing) {
  QStringList parts;
  for (Expression e : markers::kExpressions) {
    QStringList names;
    std::int64_t time_ms = 0;
    for (const MissingMarker& m : missing) {
      if (m.expression != e) continue;
      time_ms = m.time_ms;
      names << CalibratePane::tr("%1 (expected near %2, %3)")
                   .arg(QString::fromStdString(m.marker))
                   .arg(m.x_px, 0, 'f', 0)
                   .arg(m.y_px, 0, 'f', 0);
    }
    if (names.isEmpty()) continue;
    const char* expression = e == Expression::neutral ? QT_TR_NOOP("the neutral expression")
                             : e == Expression::min   ? QT_TR_NOOP("the minimum expression")
                                                      : QT_TR_NOOP("the maximum expression");
    parts << CalibratePane::tr("in %1 at %2 s: %3")
                 .arg(CalibratePane::tr(expression), seconds(time_ms), names.join(", "));
  }
  return CalibratePane::tr(
             "%n marker(s) not found. %1.\n\nThe dashed circles on each expression's frame show "
             "where they were expected. For each: press the expression's Go, pick the marker under "
             "By hand and double-click where it is; or choose a frame where the marker shows, or "
             "lower the threshold offset; then press Calibrate again.",
             nullptr, static_cast<int>(missing.size()))
      .arg(parts.join("; "));
}

void CalibratePane::fillHandMarkers() {
  const QString previous = hand_marker_->currentText();
  hand_marker_->clear();
  for (const markers::MarkerSpec& m : layoutOf(*document_).markers) {
    hand_marker_->addItem(QString::fromStdString(m.id));
  }
  if (const int keep = hand_marker_->findText(previous); keep >= 0) {
    hand_marker_->setCurrentIndex(keep);
  }
}

std::size_t CalibratePane::identifiedCount() const { return identification_.foundCount(); }

QString CalibratePane::resultText() const { return result_->text(); }

void CalibratePane::showDetectorOptions() {
  const markers::DetectorOptions& o = document_->detectorOptions();
  updating_controls_ = true;
  mode_->setCurrentIndex(o.threshold == markers::ThresholdMode::kGlobal ? 1 : 0);
  offset_->setValue(o.offset);
  block_size_->setValue(o.block_size_px);
  global_threshold_->setValue(o.global_threshold);
  min_area_->setValue(o.min_area_px2);
  const bool adaptive = o.threshold == markers::ThresholdMode::kAdaptiveMean;
  offset_->setEnabled(adaptive);
  block_size_->setEnabled(adaptive);
  global_threshold_->setEnabled(!adaptive);
  updating_controls_ = false;
}

void CalibratePane::applyThreshold() {
  if (updating_controls_) return;
  markers::DetectorOptions o = document_->detectorOptions();
  o.threshold = mode_->currentIndex() == 1 ? markers::ThresholdMode::kGlobal
                                           : markers::ThresholdMode::kAdaptiveMean;
  o.offset = offset_->value();
  o.block_size_px = block_size_->value() | 1;  // odd
  o.global_threshold = global_threshold_->value();
  o.min_area_px2 = min_area_->value();
  try {
    document_->setDetectorOptions(o);
  } catch (const std::exception& error) {
    detected_->setText(QString::fromStdString(error.what()));
  }
}

void CalibratePane::showExpressionTimes() {
  for (Expression e : markers::kExpressions) {
    const auto i = static_cast<std::size_t>(e);
    expression_labels_[i]->setText(seconds(document_->expressionTimesMs()[i]) + " s");
  }
  calibrate_->setEnabled(document_->hasProject() && !job_->isRunning());
}

void CalibratePane::detect() {
  stale_ = onHiddenTab(this);
  if (stale_) return;
  candidates_.clear();
  identification_ = {};
  if (!document_->hasProject()) {
    view_->setImage({});
    view_->setMarks({});
    detected_->clear();
    return;
  }
  const media::VideoFrame& frame = document_->currentFrame();
  if (show_binary_->isChecked() && !frame.luma.empty()) {
    const cv::Mat luma(frame.height, frame.width, CV_8UC1,
                       const_cast<std::uint8_t*>(frame.luma.data()));
    const cv::Mat binary = markers::thresholdImage(luma, document_->detectorOptions());
    view_->setImage(QImage(binary.data, binary.cols, binary.rows, static_cast<int>(binary.step),
                           QImage::Format_Grayscale8)
                        .copy());
  } else {
    view_->setImage(document_->currentImage());
  }
  markers::MarkerDetector detector(document_->detectorOptions());
  candidates_ = detector.detect(frame);
  const markers::MarkerLayout layout = layoutOf(*document_);
  if (const auto& calibration = document_->calibration()) {
    // Against the actor's own neutral (pixels): names hold at the extreme expressions too.
    identification_ =
        markers::identifyPoints(layout, calibration->positions(Expression::neutral),
                                markers::centres(candidates_), againstNeutralOptions());
  } else {
    // As calibration identifies the neutral: regions too dim at their brightest to be tape
    // (teeth, skin glints; CalibrateOptions::min_peak_ratio of the median peak) take no part, so
    // the overlay does not name a tooth that calibration will refuse.
    std::vector<double> peaks;
    for (const markers::Candidate& c : candidates_) {
      if (c.peak_luma > 0.0) peaks.push_back(c.peak_luma);
    }
    double min_peak = 0.0;
    if (!peaks.empty()) {
      std::nth_element(peaks.begin(), peaks.begin() + static_cast<std::ptrdiff_t>(peaks.size() / 2),
                       peaks.end());
      min_peak = markers::CalibrateOptions{}.min_peak_ratio * peaks[peaks.size() / 2];
    }
    std::vector<std::size_t> kept;
    std::vector<markers::Candidate> bright;
    for (std::size_t c = 0; c < candidates_.size(); ++c) {
      if (candidates_[c].peak_luma > 0.0 && candidates_[c].peak_luma < min_peak) continue;
      kept.push_back(c);
      bright.push_back(candidates_[c]);
    }
    identification_ = markers::identifyCandidates(layout, bright);
    for (auto& c : identification_.candidate_of_marker) {
      if (c) c = kept[*c];
    }
    for (std::size_t& c : identification_.extra_candidates) c = kept[c];
  }
  std::vector<FrameMark> marks;
  std::vector<QString> names(candidates_.size());
  for (std::size_t m = 0; m < identification_.candidate_of_marker.size(); ++m) {
    if (auto c = identification_.candidate_of_marker[m]) {
      names[*c] = QString::fromStdString(layout.markers[m].id);
    }
  }
  for (std::size_t c = 0; c < candidates_.size(); ++c) {
    FrameMark mark;
    mark.x = candidates_[c].x;
    mark.y = candidates_[c].y;
    mark.radius_px = std::max(3.0, std::sqrt(candidates_[c].area_px2 / M_PI) + 2.0);
    mark.colour = names[c].isEmpty() ? QColor(255, 210, 0) : QColor(80, 230, 120);
    mark.label = names[c];
    marks.push_back(mark);
  }
  if (auto e = expressionAtCursor()) {
    for (const MissingMarker& m : expected_) {
      if (m.expression != *e) continue;
      FrameMark mark{m.x_px, m.y_px, 9.0, QColor(255, 90, 90),
                     tr("%1 expected here").arg(QString::fromStdString(m.marker))};
      mark.dashed = true;
      marks.push_back(mark);
    }
    if (auto it = document_->handMarkers().find(*e); it != document_->handMarkers().end()) {
      for (const auto& [id, hand] : it->second) {
        marks.push_back(
            {hand.x, hand.y, 7.0, QColor(90, 200, 255), QString::fromStdString(id) + " (by hand)"});
      }
    }
  }
  view_->setMarks(std::move(marks));
  detected_->setText(tr("%1 bright regions, %2 of %3 markers identified")
                         .arg(candidates_.size())
                         .arg(identification_.foundCount())
                         .arg(layout.size()));
}

std::optional<markers::Expression> CalibratePane::expressionAtCursor() const {
  for (Expression e : markers::kExpressions) {
    if (document_->expressionTimesMs()[static_cast<std::size_t>(e)] == document_->timeMs()) {
      return e;
    }
  }
  return std::nullopt;
}

void CalibratePane::placeByHand(double x_px, double y_px) {
  const auto e = expressionAtCursor();
  if (!e || !document_->hasProject()) {
    result_->setStyleSheet("color: #e05050;");
    result_->setText(
        tr("Markers are placed by hand on an expression's frame: set the expression "
           "to the cursor (or press its Go) first."));
    return;
  }
  document_->setHandMarker(*e, hand_marker_->currentText().toStdString(), x_px, y_px);
  result_->setStyleSheet({});
  result_->setText(tr("%1 placed by hand at (%2, %3) in the %4 expression; press Calibrate.")
                       .arg(hand_marker_->currentText())
                       .arg(x_px, 0, 'f', 1)
                       .arg(y_px, 0, 'f', 1)
                       .arg(QString::fromStdString(std::string(toString(*e)))));
}

void CalibratePane::calibrate() {
  if (!document_->hasProject() || job_->isRunning()) return;
  const auto& t = document_->expressionTimesMs();
  if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
    result_->setStyleSheet("color: #e05050;");
    result_->setText(
        tr("Pick three different frames first: move the cursor to where the actor holds "
           "each expression and press its 'Set to cursor'."));
    return;
  }
  markers::CalibrateVideoOptions options;
  options.layout = layoutOf(*document_);
  options.detector = document_->detectorOptions();
  options.times_ms = document_->expressionTimesMs();
  options.hand = document_->handMarkers();
  const std::filesystem::path video = document_->project().sources.video;
  auto result = std::make_shared<markers::Calibration>();
  auto missing = std::make_shared<MissingMarkers>();
  result_->setStyleSheet({});
  result_->setText(tr("Calibrating…"));
  calibrate_->setEnabled(false);
  expected_.clear();
  detect();
  pending_missing_ = missing;
  job_->start(
      "calibrate",
      [video, options, result, missing](const Progress&) {
        try {
          *result = markers::calibrateVideo(video, options);
        } catch (const InputError& error) {
          const std::string original = error.what();
          try {
            *missing = diagnoseMissing(video, options);
          } catch (const std::exception&) {
            missing->clear();
          }
          if (missing->empty()) throw InputError(original);  // another problem: its own words
          throw InputError(missingMessage(*missing).toStdString());
        }
      },
      [this, result] {
        document_->setCalibration(*result);
        result_->setText(tr("Calibrated: %1 markers, face %2 px (control to chin); wrote %3")
                             .arg(result->layout.size())
                             .arg(result->faceScalePx(), 0, 'f', 0)
                             .arg(QString::fromStdString(document_->calibrationPath().string())));
        emit message(tr("Calibration stored in %1")
                         .arg(QString::fromStdString(document_->calibrationPath().string())));
      });
}

void CalibratePane::showEvent(QShowEvent* event) {
  QWidget::showEvent(event);
  if (stale_) detect();
}

}  // namespace ilme::studio
