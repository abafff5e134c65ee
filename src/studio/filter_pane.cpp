#include "ilme/studio/filter_pane.hpp"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QSpinBox>
#include <algorithm>

#include "ilme/model/clip_csv.hpp"
#include "ilme/model/track_states.hpp"
#include "ilme/studio/plot_widget.hpp"
#include "ilme/studio/studio_document.hpp"
#include "ui_filter_pane.h"

namespace ilme::studio {

namespace {

PlotSeries seriesOf(const Clip& clip, const std::string& channel, const QString& name,
                    const QColor& colour) {
  PlotSeries s;
  s.name = name;
  s.colour = colour;
  const auto c = clip.channels().find(channel);
  if (!c) return s;
  for (const Frame& frame : clip.frames()) {
    s.time_ms.push_back(frame.time_ms);
    s.values.push_back(frame.values[*c]);
    s.real.push_back(frame.isReal(*c));
  }
  return s;
}

// The smoothing choices in the order of the pane's menu.
constexpr pipeline::Smoothing kSmoothing[] = {
    pipeline::Smoothing::one_euro, pipeline::Smoothing::moving_average, pipeline::Smoothing::none};

}  // namespace

FilterPane::FilterPane(QWidget* parent) : QWidget(parent), ui_(std::make_unique<Ui::FilterPane>()) {
  ui_->setupUi(this);
  setObjectName("filterPane");
  plot_ = ui_->plot;
  plot_->setPlaceholder(
      tr("Track the markers first: the plot shows a marker's track raw and smoothed."));
  marker_ = ui_->filterMarker;
  axis_ = ui_->filterAxis;
  axis_->addItems({"x", "y"});
  axis_->setCurrentIndex(1);
  view_span_ = ui_->filterViewSpan;
  view_span_->addItems(
      {tr("whole take"), tr("2 s around the cursor"), tr("0.5 s around the cursor")});
  smoothing_ = ui_->filterSmoothing;
  smoothing_->addItems({tr("One Euro"), tr("moving average"), tr("none")});
  window_ = ui_->filterWindow;
  min_cutoff_ = ui_->filterMinCutoff;
  beta_ = ui_->filterBeta;
  value_ = ui_->filterValue;
}

FilterPane::~FilterPane() = default;

void FilterPane::setDocument(StudioDocument* document) {
  document_ = document;
  connect(marker_, &QComboBox::currentIndexChanged, this, &FilterPane::replot);
  connect(axis_, &QComboBox::currentIndexChanged, this, &FilterPane::replot);
  connect(view_span_, &QComboBox::currentIndexChanged, this, [this](int index) {
    const std::int64_t half_windows_ms[] = {0, 1000, 250};
    plot_->setHalfWindowMs(half_windows_ms[std::clamp(index, 0, 2)]);
  });
  connect(smoothing_, &QComboBox::currentIndexChanged, this, &FilterPane::applySettings);
  connect(window_, &QSpinBox::valueChanged, this, &FilterPane::applySettings);
  connect(min_cutoff_, &QDoubleSpinBox::valueChanged, this, &FilterPane::applySettings);
  connect(beta_, &QDoubleSpinBox::valueChanged, this, &FilterPane::applySettings);
  connect(document_, &StudioDocument::projectChanged, this, [this] {
    showSettings();
    fillMarkers();
  });
  connect(document_, &StudioDocument::tracksChanged, this, &FilterPane::fillMarkers);
  connect(document_, &StudioDocument::filtersChanged, this, [this] {
    showSettings();
    replot();
  });
  connect(document_, &StudioDocument::timeChanged, this, [this](qint64 time_ms) {
    plot_->setCursorMs(time_ms);
    showValueAtCursor();
  });
  showSettings();
}

QString FilterPane::channel() const { return marker_->currentText() + "." + axis_->currentText(); }

void FilterPane::setChannel(const QString& marker, const QString& axis) {
  axis_->setCurrentText(axis);
  marker_->setCurrentText(marker);
}

void FilterPane::fillMarkers() {
  const QString previous = marker_->currentText();
  updating_controls_ = true;
  marker_->clear();
  if (document_->hasTracks()) {
    for (const std::string& m : trackMarkers(document_->tracks().channels())) {
      marker_->addItem(QString::fromStdString(m));
    }
  }
  const int keep = marker_->findText(previous.isEmpty() ? "lip_lower" : previous);
  if (keep >= 0) marker_->setCurrentIndex(keep);
  updating_controls_ = false;
  replot();
}

void FilterPane::showSettings() {
  const pipeline::MarkerFilterSettings& s = document_->filterSettings();
  updating_controls_ = true;
  int index = 2;
  for (int i = 0; i < 3; ++i) {
    if (s.smoothing == kSmoothing[i]) index = i;
  }
  smoothing_->setCurrentIndex(index);
  window_->setValue(s.moving_average_window);
  min_cutoff_->setValue(s.one_euro_min_cutoff_hz);
  beta_->setValue(s.one_euro_beta);
  window_->setEnabled(index == 1);
  min_cutoff_->setEnabled(index == 0);
  beta_->setEnabled(index == 0);
  updating_controls_ = false;
}

void FilterPane::applySettings() {
  if (updating_controls_) return;
  pipeline::MarkerFilterSettings s = document_->filterSettings();
  s.smoothing = kSmoothing[std::clamp(smoothing_->currentIndex(), 0, 2)];
  s.moving_average_window = window_->value();
  s.one_euro_min_cutoff_hz = min_cutoff_->value();
  s.one_euro_beta = beta_->value();
  document_->setFilterSettings(s);
}

void FilterPane::replot() {
  if (updating_controls_) return;
  if (!document_->hasTracks() || marker_->currentText().isEmpty()) {
    plot_->setSeries({}, {});
    value_->clear();
    return;
  }
  const std::string name = channel().toStdString();
  std::vector<PlotSeries> series;
  series.push_back(seriesOf(document_->tracks(), name, tr("raw"), QColor(150, 150, 160, 150)));
  series.push_back(seriesOf(document_->smoothedTracks(), name,
                            tr("filtered (%1)").arg(smoothing_->currentText()),
                            QColor(90, 200, 255)));
  plot_->setSeries(std::move(series), "px");
  // The marker's lost and filled frames, shaded.
  std::vector<PlotShade> shades;
  const std::vector<std::string> markers = trackMarkers(document_->tracks().channels());
  const auto marker =
      std::find(markers.begin(), markers.end(), marker_->currentText().toStdString());
  if (marker != markers.end()) {
    const auto m = static_cast<std::size_t>(marker - markers.begin());
    for (const StateSpan& span : markerStateSpans(document_->tracks(), m)) {
      shades.push_back({span.start_ms, span.end_ms,
                        span.state == ValueState::interpolated ? QColor(240, 160, 40, 60)
                                                               : QColor(220, 60, 60, 60)});
    }
  }
  plot_->setShades(std::move(shades));
  plot_->setCursorMs(document_->timeMs());
  showValueAtCursor();
}

void FilterPane::showValueAtCursor() {
  if (!document_->hasTracks() || marker_->currentText().isEmpty()) return;
  const std::string name = channel().toStdString();
  const auto raw = document_->tracks().valueAt(document_->timeMs());
  const auto filtered = document_->smoothedTracks().valueAt(document_->timeMs());
  if (!raw || !filtered) return;
  const std::size_t c = document_->tracks().channels().index(name);
  QString text = tr("At the cursor: raw %1 px, filtered %2 px")
                     .arg(raw->values[c], 0, 'f', 2)
                     .arg(filtered->values[c], 0, 'f', 2);
  const Clip& face = document_->face();
  if (!face.empty()) {
    if (auto f = face.valueAt(document_->timeMs())) {
      text += tr("; normalized %1").arg(f->values[face.channels().index(name)], 0, 'f', 3);
    }
  }
  value_->setText(text);
}

}  // namespace ilme::studio
