#include "ilme/studio/table_models.hpp"

#include <QFont>
#include <algorithm>

#include "ilme/markers/tracker.hpp"
#include "ilme/model/status.hpp"
#include "ilme/studio/studio_document.hpp"

namespace ilme::studio {

void MarkerCountsModel::setCounts(std::vector<std::string> markers,
                                  std::vector<MarkerStateCounts> counts) {
  beginResetModel();
  markers_ = std::move(markers);
  counts_ = std::move(counts);
  counts_.resize(markers_.size());
  endResetModel();
}

int MarkerCountsModel::rowCount(const QModelIndex& parent) const {
  return parent.isValid() ? 0 : static_cast<int>(markers_.size());
}

int MarkerCountsModel::columnCount(const QModelIndex& parent) const {
  return parent.isValid() ? 0 : 4;
}

QVariant MarkerCountsModel::data(const QModelIndex& index, int role) const {
  if (!index.isValid() || index.row() >= rowCount()) return {};
  const auto row = static_cast<std::size_t>(index.row());
  if (role == Qt::TextAlignmentRole && index.column() > 0) {
    return QVariant::fromValue(Qt::AlignRight | Qt::AlignVCenter);
  }
  if (role != Qt::DisplayRole) return {};
  switch (index.column()) {
    case 0:
      return QString::fromStdString(markers_[row]);
    case 1:
      return QVariant::fromValue(counts_[row].found);
    case 2:
      return QVariant::fromValue(counts_[row].lost);
    default:
      return QVariant::fromValue(counts_[row].interpolated);
  }
}

QVariant MarkerCountsModel::headerData(int section, Qt::Orientation orientation, int role) const {
  if (role != Qt::DisplayRole || orientation != Qt::Horizontal) return {};
  const QString names[] = {tr("marker"), tr("found"), tr("lost"), tr("filled in")};
  return names[std::clamp(section, 0, 3)];
}

TrackerSettingsModel::TrackerSettingsModel(QObject* parent)
    : QAbstractTableModel(parent), names_(markers::TrackerOptions::tunableNames()) {}

void TrackerSettingsModel::setDocument(StudioDocument* document) {
  document_ = document;
  connect(document_, &StudioDocument::trackingSettingsChanged, this,
          [this] { emit dataChanged(index(0, 1), index(rowCount() - 1, 1)); });
  connect(document_, &StudioDocument::projectChanged, this, [this] {
    beginResetModel();
    endResetModel();
  });
}

int TrackerSettingsModel::rowCount(const QModelIndex& parent) const {
  return parent.isValid() ? 0 : static_cast<int>(names_.size());
}

int TrackerSettingsModel::columnCount(const QModelIndex& parent) const {
  return parent.isValid() ? 0 : 2;
}

int TrackerSettingsModel::rowOf(const std::string& name) const {
  const auto it = std::find(names_.begin(), names_.end(), name);
  return it == names_.end() ? -1 : static_cast<int>(it - names_.begin());
}

QVariant TrackerSettingsModel::data(const QModelIndex& index, int role) const {
  if (!index.isValid() || index.row() >= rowCount() || document_ == nullptr) return {};
  const std::string& name = names_[static_cast<std::size_t>(index.row())];
  if (index.column() == 0)
    return role == Qt::DisplayRole ? QString::fromStdString(name) : QVariant();
  const double fallback = markers::TrackerOptions{}.get(name).value_or(0.0);
  const auto set = document_->trackingSettings().find(name);
  const bool changed = set != document_->trackingSettings().end();
  switch (role) {
    case Qt::DisplayRole:
    case Qt::EditRole:
      return QString::number(changed ? set->second : fallback);
    case Qt::ToolTipRole:
      return tr("default %1").arg(fallback);
    case Qt::FontRole: {
      if (!changed) return {};
      QFont bold;
      bold.setBold(true);
      return bold;
    }
    default:
      return {};
  }
}

QVariant TrackerSettingsModel::headerData(int section, Qt::Orientation orientation,
                                          int role) const {
  if (role != Qt::DisplayRole || orientation != Qt::Horizontal) return {};
  return section == 0 ? tr("tracker setting") : tr("value");
}

Qt::ItemFlags TrackerSettingsModel::flags(const QModelIndex& index) const {
  if (!index.isValid()) return Qt::NoItemFlags;
  Qt::ItemFlags f = Qt::ItemIsEnabled | Qt::ItemIsSelectable;
  if (index.column() == 1) f |= Qt::ItemIsEditable;
  return f;
}

// A value equal to the default removes the setting (the project keeps only what differs).
bool TrackerSettingsModel::setData(const QModelIndex& index, const QVariant& value, int role) {
  if (!index.isValid() || index.column() != 1 || role != Qt::EditRole || document_ == nullptr) {
    return false;
  }
  const std::string& name = names_[static_cast<std::size_t>(index.row())];
  bool ok = false;
  const double number = value.toString().trimmed().toDouble(&ok);
  pipeline::TrackingSettings settings = document_->trackingSettings();
  try {
    if (!ok) throw InputError("'" + value.toString().toStdString() + "' is not a number");
    if (number == markers::TrackerOptions{}.get(name).value_or(number + 1.0)) {
      settings.erase(name);
    } else {
      settings[name] = number;
    }
    document_->setTrackingSettings(settings);
  } catch (const std::exception& error) {
    emit message(tr("Tracker setting %1: %2").arg(QString::fromStdString(name), error.what()));
    emit dataChanged(index, index);
    return false;
  }
  emit message(tr("Tracker setting %1 = %2; track again to use it")
                   .arg(QString::fromStdString(name))
                   .arg(number));
  return true;
}

}  // namespace ilme::studio
