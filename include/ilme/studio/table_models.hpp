// The Track pane's tables as Qt models (model/view): the per-marker state counts, and the
// project's tracker settings, editable, each change going to the document (which refuses a value
// out of range; the model then keeps showing the old one and says why through `message`).
#pragma once

#include <QAbstractTableModel>
#include <string>
#include <vector>

#include "ilme/model/track_states.hpp"

namespace ilme::studio {

class StudioDocument;

// One row per marker: marker, found, lost, filled in (frames), the tracker's mean confidence
// over its found frames and its confidence on the cursor's frame ("–" when unknown or lost).
class MarkerCountsModel : public QAbstractTableModel {
  Q_OBJECT
 public:
  using QAbstractTableModel::QAbstractTableModel;
  void setCounts(std::vector<std::string> markers, std::vector<MarkerStateCounts> counts);
  void setMeanConfidence(std::vector<double> mean);  // per marker; < 0 = unknown
  void setConfidenceNow(std::vector<double> now);    // per marker; < 0 = unknown
  int rowCount(const QModelIndex& parent = {}) const override;
  int columnCount(const QModelIndex& parent = {}) const override;
  QVariant data(const QModelIndex& index, int role = Qt::DisplayRole) const override;
  QVariant headerData(int section, Qt::Orientation orientation,
                      int role = Qt::DisplayRole) const override;

 private:
  std::vector<std::string> markers_;
  std::vector<MarkerStateCounts> counts_;
  std::vector<double> mean_confidence_;
  std::vector<double> confidence_now_;
};

// One row per tunable tracker setting (markers::TrackerOptions::tunableNames): the setting in the
// studio's words with its unit (its meaning, field name and default in the tooltip; the field
// name as Qt::UserRole) and the project's value (bold when it is not the default; the default in
// the tooltip). Column 1 edits.
class TrackerSettingsModel : public QAbstractTableModel {
  Q_OBJECT
 public:
  explicit TrackerSettingsModel(QObject* parent = nullptr);
  void setDocument(StudioDocument* document);
  int rowCount(const QModelIndex& parent = {}) const override;
  int columnCount(const QModelIndex& parent = {}) const override;
  QVariant data(const QModelIndex& index, int role = Qt::DisplayRole) const override;
  QVariant headerData(int section, Qt::Orientation orientation,
                      int role = Qt::DisplayRole) const override;
  Qt::ItemFlags flags(const QModelIndex& index) const override;
  bool setData(const QModelIndex& index, const QVariant& value, int role = Qt::EditRole) override;
  int rowOf(const std::string& name) const;  // -1 when there is no such setting
  // "Largest move per frame (px at 720p)" for max_move_px_at_720p; the name itself if unknown.
  static QString displayName(const std::string& name);

 signals:
  void message(const QString& text);

 private:
  StudioDocument* document_ = nullptr;
  std::vector<std::string> names_;
};

}  // namespace ilme::studio
