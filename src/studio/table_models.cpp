#include "ilme/studio/table_models.hpp"

#include <QCoreApplication>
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

void MarkerCountsModel::setMeanConfidence(std::vector<double> mean) {
  mean_confidence_ = std::move(mean);
  if (rowCount() > 0) emit dataChanged(index(0, 4), index(rowCount() - 1, 4));
}

void MarkerCountsModel::setConfidenceNow(std::vector<double> now) {
  if (now == confidence_now_) return;
  confidence_now_ = std::move(now);
  if (rowCount() > 0) emit dataChanged(index(0, 5), index(rowCount() - 1, 5));
}

int MarkerCountsModel::rowCount(const QModelIndex& parent) const {
  return parent.isValid() ? 0 : static_cast<int>(markers_.size());
}

int MarkerCountsModel::columnCount(const QModelIndex& parent) const {
  return parent.isValid() ? 0 : 6;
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
    case 3:
      return QVariant::fromValue(counts_[row].interpolated);
    default: {
      const std::vector<double>& values = index.column() == 4 ? mean_confidence_ : confidence_now_;
      if (row >= values.size() || values[row] < 0.0) return QStringLiteral("–");
      return QString::number(values[row], 'f', 2);
    }
  }
}

QVariant MarkerCountsModel::headerData(int section, Qt::Orientation orientation, int role) const {
  if (orientation != Qt::Horizontal) return {};
  if (role == Qt::ToolTipRole) {
    if (section == 4) return tr("The tracker's mean confidence (0 to 1) over the found frames");
    if (section == 5) return tr("The tracker's confidence on the frame shown");
    return {};
  }
  if (role != Qt::DisplayRole) return {};
  const QString names[] = {tr("marker"), tr("found"), tr("lost"),
                           tr("filled"), tr("conf."), tr("now")};
  return names[std::clamp(section, 0, 5)];
}

namespace {

// A tracker setting in the studio's words (with its unit) and what it means.
struct SettingWords {
  const char* name;
  const char* words;
  const char* meaning;
};

constexpr SettingWords kSettingWords[] = {
    {"max_move_px_at_720p",
     QT_TRANSLATE_NOOP("TrackerSettings", "Largest move per frame (px at 720p)"),
     QT_TRANSLATE_NOOP("TrackerSettings",
                       "How far a marker may move between two frames, in pixels of a 720p "
                       "picture (scaled with the video's height). Raise it for very fast motion "
                       "at low frame rates.")},
    {"velocity_gain",
     QT_TRANSLATE_NOOP("TrackerSettings", "Motion prediction (share of last move)"),
     QT_TRANSLATE_NOOP("TrackerSettings",
                       "How much of the last frame's move is expected again; 0 expects the "
                       "marker where it was.")},
    {"move_sigma_face", QT_TRANSLATE_NOOP("TrackerSettings", "Prediction tolerance (face units)"),
     QT_TRANSLATE_NOOP("TrackerSettings",
                       "How far from its prediction a marker may be found before that costs as "
                       "much as one unit; 1 face unit is the control-to-chin distance. Smaller "
                       "is stricter.")},
    {"envelope_sigma_face",
     QT_TRANSLATE_NOOP("TrackerSettings", "Calibration path tolerance (face units)"),
     QT_TRANSLATE_NOOP("TrackerSettings",
                       "How far from the path calibration saw (neutral to min and max) a marker "
                       "may be found at half a unit of cost. Smaller is stricter.")},
    {"area_sigma_log", QT_TRANSLATE_NOOP("TrackerSettings", "Size tolerance (log of area ratio)"),
     QT_TRANSLATE_NOOP("TrackerSettings",
                       "How much a blob's size may differ from the marker's (natural log of the "
                       "ratio) at one unit of cost.")},
    {"lost_cost", QT_TRANSLATE_NOOP("TrackerSettings", "Cost of calling a marker lost"),
     QT_TRANSLATE_NOOP("TrackerSettings",
                       "Lower it to have the tracker say lost rather than take a doubtful blob.")},
    {"max_area_ratio", QT_TRANSLATE_NOOP("TrackerSettings", "Largest blob (x the marker's size)"),
     QT_TRANSLATE_NOOP("TrackerSettings",
                       "A blob larger than this many times the marker's largest calibrated size "
                       "is never taken for it (blooming brows, teeth).")},
    {"min_area_ratio", QT_TRANSLATE_NOOP("TrackerSettings", "Smallest blob (x the marker's size)"),
     QT_TRANSLATE_NOOP("TrackerSettings",
                       "A blob smaller than this share of the marker's smallest calibrated size "
                       "is never taken for it (lips shrink a lot).")},
    {"min_luma_ratio",
     QT_TRANSLATE_NOOP("TrackerSettings", "Least brightness (share of the marker's)"),
     QT_TRANSLATE_NOOP("TrackerSettings",
                       "A blob dimmer on average than this share of the marker's calibrated "
                       "brightness is never taken for it (teeth, skin glints); 0 = off.")},
    {"min_peak_ratio",
     QT_TRANSLATE_NOOP("TrackerSettings", "Least peak brightness (share of the marker's)"),
     QT_TRANSLATE_NOOP("TrackerSettings",
                       "A blob whose brightest pixel is under this share of the marker's is never "
                       "taken for it (tape saturates, teeth do not); 0 = off.")},
    {"max_elongation", QT_TRANSLATE_NOOP("TrackerSettings", "Longest shape (length / width)"),
     QT_TRANSLATE_NOOP("TrackerSettings",
                       "A blob more elongated than this (or 1.5 x the marker's own) is never "
                       "taken for it.")},
    {"envelope_margin_face",
     QT_TRANSLATE_NOOP("TrackerSettings", "Reach beyond calibration (face units)"),
     QT_TRANSLATE_NOOP("TrackerSettings",
                       "How far beyond the calibration's expressions a marker may go. Raise it "
                       "for actors who exceed their calibration poses.")},
    {"lost_growth",
     QT_TRANSLATE_NOOP("TrackerSettings", "Search growth when lost (moves per frame)"),
     QT_TRANSLATE_NOOP("TrackerSettings",
                       "How fast a lost marker's search area grows, in largest moves per frame "
                       "lost.")},
    {"swap_gain_face_sq", QT_TRANSLATE_NOOP("TrackerSettings", "Swap fix threshold (face units²)"),
     QT_TRANSLATE_NOOP("TrackerSettings",
                       "Two markers are swapped back when that fits calibration better by more "
                       "than this.")},
    {"teeth_row_face", QT_TRANSLATE_NOOP("TrackerSettings", "Teeth row gap (face units)"),
     QT_TRANSLATE_NOOP("TrackerSettings",
                       "Blobs in a row across the face closer than this are taken for teeth and "
                       "never for a marker; 0 = off.")},
    {"articulation_face", QT_TRANSLATE_NOOP("TrackerSettings", "Jaw follow tolerance (face units)"),
     QT_TRANSLATE_NOOP("TrackerSettings",
                       "How far a marker riding on the jaw (lower lip, chin) may stray from "
                       "where the jaw puts it; 0 = off.")},
    {"min_confidence", QT_TRANSLATE_NOOP("TrackerSettings", "Least confidence (0 to 1)"),
     QT_TRANSLATE_NOOP("TrackerSettings",
                       "A marker found with less confidence than this is reported lost; 0 = "
                       "off.")},
    {"merged_doubt", QT_TRANSLATE_NOOP("TrackerSettings", "Merged blob trust (0 to 1)"),
     QT_TRANSLATE_NOOP("TrackerSettings",
                       "How much a blob of tape merged with something dimmer (a tooth) is "
                       "trusted; 1 = as much as clean tape.")},
};

const SettingWords* wordsOf(const std::string& name) {
  for (const SettingWords& w : kSettingWords) {
    if (name == w.name) return &w;
  }
  return nullptr;
}

}  // namespace

QString TrackerSettingsModel::displayName(const std::string& name) {
  const SettingWords* words = wordsOf(name);
  return words ? QCoreApplication::translate("TrackerSettings", words->words)
               : QString::fromStdString(name);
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
  const double fallback = markers::TrackerOptions{}.get(name).value_or(0.0);
  if (index.column() == 0) {
    const SettingWords* words = wordsOf(name);
    switch (role) {
      case Qt::DisplayRole:
        return displayName(name);
      case Qt::UserRole:
        return QString::fromStdString(name);
      case Qt::ToolTipRole:
        return tr("%1\n(%2 in the project file and for ilme track --tune; default %3)")
            .arg(words ? QCoreApplication::translate("TrackerSettings", words->meaning) : QString(),
                 QString::fromStdString(name))
            .arg(fallback);
      default:
        return {};
    }
  }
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
    emit message(tr("Tracker setting %1: %2").arg(displayName(name), error.what()));
    emit dataChanged(index, index);
    return false;
  }
  emit message(
      tr("Tracker setting %1 = %2; track again to use it").arg(displayName(name)).arg(number));
  return true;
}

}  // namespace ilme::studio
