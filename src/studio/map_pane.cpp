#include "ilme/studio/map_pane.hpp"

#include <QApplication>
#include <QHeaderView>
#include <QInputDialog>
#include <QLabel>
#include <QPainter>
#include <QPushButton>
#include <QStyledItemDelegate>
#include <QTableView>
#include <algorithm>

#include "ilme/preview/character_take.hpp"
#include "ilme/rig/bindings.hpp"
#include "ilme/studio/control_stick_widget.hpp"
#include "ilme/studio/studio_document.hpp"
#include "ui_map_pane.h"

namespace ilme::studio {

namespace {

constexpr int kStickColumns = 4;

// The Weight column: the morph's weight at the cursor as a bar (0..1), its value written on it.
class WeightBarDelegate : public QStyledItemDelegate {
 public:
  using QStyledItemDelegate::QStyledItemDelegate;
  void paint(QPainter* painter, const QStyleOptionViewItem& option,
             const QModelIndex& index) const override {
    const QVariant value = index.data(Qt::UserRole);
    if (!value.isValid()) {
      QStyledItemDelegate::paint(painter, option, index);
      return;
    }
    QStyleOptionProgressBar bar;
    bar.rect = option.rect.adjusted(2, 2, -2, -2);
    bar.minimum = 0;
    bar.maximum = 1000;
    bar.progress = static_cast<int>(std::lround(std::clamp(value.toDouble(), 0.0, 1.0) * 1000.0));
    bar.text = QString::number(value.toDouble(), 'f', 2);
    bar.textVisible = true;
    QApplication::style()->drawControl(QStyle::CE_ProgressBar, &bar, painter);
  }
};

QString number(double v) { return QString::number(v, 'g', 4); }

bool sameBinding(const rig::CharacterTarget& a, const rig::CharacterTarget& b) {
  const auto same_terms = [](const std::vector<rig::SourceTerm>& x,
                             const std::vector<rig::SourceTerm>& y) {
    return std::equal(x.begin(), x.end(), y.begin(), y.end(),
                      [](const rig::SourceTerm& p, const rig::SourceTerm& q) {
                        return p.source == q.source && p.weight == q.weight;
                      });
  };
  return a.kind == b.kind && a.target == b.target && a.from == b.from &&
         same_terms(a.terms, b.terms) && a.gain == b.gain && a.dead_zone == b.dead_zone &&
         a.clamp.min == b.clamp.min && a.clamp.max == b.clamp.max;
}

}  // namespace

QString formatTerms(const rig::CharacterTarget& target) {
  if (target.kind == rig::TargetKind::bone) return QString::fromStdString(target.from);
  QStringList parts;
  for (const rig::SourceTerm& term : target.terms) {
    const QString source = QString::fromStdString(term.source);
    if (term.weight == 1.0) {
      parts << source;
    } else if (term.weight == -1.0) {
      parts << "-" + source;
    } else {
      parts << number(term.weight) + "*" + source;
    }
  }
  return parts.join(" + ");
}

void parseTerms(const QString& text, rig::CharacterTarget& target) {
  if (target.kind == rig::TargetKind::bone) {
    target.from = text.trimmed().toStdString();
    if (target.from.empty()) throw InputError("a bone binding needs a rig bone or head to follow");
    return;
  }
  std::vector<rig::SourceTerm> terms;
  for (QString part : text.split('+', Qt::SkipEmptyParts)) {
    part = part.trimmed();
    rig::SourceTerm term;
    if (part.startsWith('-')) {
      term.weight = -1.0;
      part = part.mid(1).trimmed();
    }
    if (const qsizetype star = part.indexOf('*'); star >= 0) {
      bool ok = false;
      term.weight *= part.left(star).trimmed().toDouble(&ok);
      if (!ok) {
        throw InputError("'" + part.toStdString() +
                         "': a term's weight must be a number, as in 0.5*arkit:MouthSmileLeft");
      }
      part = part.mid(star + 1).trimmed();
    }
    if (part.isEmpty()) throw InputError("'" + text.toStdString() + "' has an empty term");
    term.source = part.toStdString();
    terms.push_back(term);
  }
  if (terms.empty()) {
    throw InputError("a morph binding needs a source such as arkit:JawOpen or chin.y");
  }
  target.terms = std::move(terms);
}

BindingsModel::BindingsModel(QObject* parent) : QAbstractTableModel(parent) {}

void BindingsModel::setDocument(StudioDocument* document) {
  document_ = document;
  refresh();
}

int BindingsModel::rowCount(const QModelIndex& parent) const {
  if (parent.isValid() || document_ == nullptr) return 0;
  return static_cast<int>(document_->characterTargets().size());
}

int BindingsModel::columnCount(const QModelIndex& parent) const {
  return parent.isValid() ? 0 : BindingsModel::kColumns;
}

QVariant BindingsModel::headerData(int section, Qt::Orientation orientation, int role) const {
  if (orientation != Qt::Horizontal || role != Qt::DisplayRole) return {};
  switch (section) {
    case kTarget:
      return tr("Target");
    case kKind:
      return tr("Kind");
    case kSource:
      return tr("Source");
    case kGain:
      return tr("Gain");
    case kDeadZone:
      return tr("Dead zone");
    case kClamp:
      return tr("Clamp");
    case kAuto:
      return tr("Auto");
    case kWeight:
      return tr("Weight");
    default:
      return {};
  }
}

QVariant BindingsModel::data(const QModelIndex& index, int role) const {
  if (!index.isValid() || document_ == nullptr) return {};
  const auto& targets = document_->characterTargets();
  if (index.row() >= static_cast<int>(targets.size())) return {};
  const rig::CharacterTarget& t = targets[static_cast<std::size_t>(index.row())];
  const bool morph = t.kind == rig::TargetKind::morph;
  if (role == Qt::UserRole && index.column() == kWeight && morph) {
    return weightAt(index.row());
  }
  if (role == Qt::ToolTipRole && index.column() == kAuto && t.automatic) {
    return tr("Bound automatically by its name; any edit makes the bindings the rig's own");
  }
  if (role != Qt::DisplayRole && role != Qt::EditRole) return {};
  switch (index.column()) {
    case kTarget:
      return QString::fromStdString(t.target);
    case kKind:
      return morph ? tr("morph") : tr("bone");
    case kSource:
      return formatTerms(t);
    case kGain:
      return role == Qt::EditRole ? QVariant(t.gain) : QVariant(number(t.gain));
    case kDeadZone:
      return morph ? QVariant(number(t.dead_zone)) : QVariant();
    case kClamp:
      return morph ? QVariant(number(t.clamp.min) + ".." + number(t.clamp.max)) : QVariant();
    case kAuto:
      return t.automatic ? tr("auto") : QString();
    case kWeight:
      return morph && role == Qt::EditRole ? QVariant(weightAt(index.row())) : QVariant();
    default:
      return {};
  }
}

Qt::ItemFlags BindingsModel::flags(const QModelIndex& index) const {
  Qt::ItemFlags f = QAbstractTableModel::flags(index);
  if (!index.isValid() || document_ == nullptr) return f;
  const auto& targets = document_->characterTargets();
  if (index.row() >= static_cast<int>(targets.size())) return f;
  const bool morph = targets[static_cast<std::size_t>(index.row())].kind == rig::TargetKind::morph;
  if (index.column() == kSource || index.column() == kGain ||
      (morph && (index.column() == kDeadZone || index.column() == kClamp))) {
    f |= Qt::ItemIsEditable;
  }
  return f;
}

bool BindingsModel::setData(const QModelIndex& index, const QVariant& value, int role) {
  if (role != Qt::EditRole || !index.isValid() || document_ == nullptr) return false;
  std::vector<rig::CharacterTarget> targets = document_->characterTargets();
  if (index.row() >= static_cast<int>(targets.size())) return false;
  rig::CharacterTarget& t = targets[static_cast<std::size_t>(index.row())];
  const QString text = value.toString().trimmed();
  const auto number_of = [&text](const char* what) {
    bool ok = false;
    const double v = text.toDouble(&ok);
    if (!ok)
      throw InputError(std::string(what) + " must be a number, not '" + text.toStdString() + "'");
    return v;
  };
  try {
    switch (index.column()) {
      case kSource:
        parseTerms(text, t);
        break;
      case kGain:
        t.gain = number_of("the gain");
        break;
      case kDeadZone:
        t.dead_zone = number_of("the dead zone");
        break;
      case kClamp: {
        const QStringList ends = text.split("..");
        bool ok_min = false, ok_max = false;
        if (ends.size() == 2) {
          t.clamp.min = ends[0].trimmed().toDouble(&ok_min);
          t.clamp.max = ends[1].trimmed().toDouble(&ok_max);
        }
        if (!ok_min || !ok_max) throw InputError("the clamp is MIN..MAX, as in 0..1");
        break;
      }
      default:
        return false;
    }
    if (sameBinding(t, document_->characterTargets()[static_cast<std::size_t>(index.row())])) {
      return true;
    }
    t.automatic = false;
    document_->setCharacterTargets(targets, tr("Rebind %1").arg(QString::fromStdString(t.target)));
  } catch (const std::exception& error) {
    emit message(tr("Cannot rebind %1: %2")
                     .arg(QString::fromStdString(t.target), QString::fromUtf8(error.what())));
    return false;
  }
  return true;
}

int BindingsModel::rowOf(const std::string& target) const {
  if (document_ == nullptr) return -1;
  const auto& targets = document_->characterTargets();
  for (std::size_t i = 0; i < targets.size(); ++i) {
    if (targets[i].target == target) return static_cast<int>(i);
  }
  return -1;
}

double BindingsModel::weightAt(int row) const {
  return row >= 0 && static_cast<std::size_t>(row) < weights_.size()
             ? weights_[static_cast<std::size_t>(row)]
             : 0.0;
}

void BindingsModel::refresh() {
  beginResetModel();
  weights_.clear();
  endResetModel();
  refreshWeights();
}

void BindingsModel::refreshWeights() {
  if (document_ == nullptr) return;
  const auto& targets = document_->characterTargets();
  weights_.assign(targets.size(), 0.0);
  const exporter::CharacterTake* take = document_->characterTake();
  if (take != nullptr && document_->character() != nullptr && document_->animation() != nullptr) {
    const double t_ms =
        static_cast<double>(document_->timeMs() - document_->animation()->takes.front().start_ms);
    const preview::CharacterFrame frame =
        preview::characterFrameAt(document_->character()->character.skeleton, *take, t_ms);
    for (std::size_t i = 0; i < targets.size(); ++i) {
      for (const auto& [name, w] : frame.weights) {
        if (name == targets[i].target) weights_[i] = w;
      }
    }
  }
  if (!targets.empty()) {
    emit dataChanged(index(0, kWeight), index(static_cast<int>(targets.size()) - 1, kWeight));
  }
}

MapPane::MapPane(QWidget* parent) : QWidget(parent), ui_(std::make_unique<Ui::MapPane>()) {
  ui_->setupUi(this);
  setObjectName("mapPane");
  connect(ui_->sticks, &ControlStickBoard::scaleEdited, this,
          [this](const std::string& name, glm::dvec2 scale) {
            if (document_ != nullptr) document_->setBoneScale(name, scale);
          });
  info_ = ui_->mapInfo;
  bindings_ = new BindingsModel(this);
  ui_->bindingsTable->setModel(bindings_);
  ui_->bindingsTable->setItemDelegateForColumn(BindingsModel::kWeight,
                                               new WeightBarDelegate(ui_->bindingsTable));
  ui_->bindingsTable->horizontalHeader()->setStretchLastSection(true);
  ui_->bindingsTable->verticalHeader()->setVisible(false);
  connect(bindings_, &BindingsModel::message, this, &MapPane::message);
  connect(ui_->addBinding, &QPushButton::clicked, this, [this] {
    const character::LoadedCharacter* character = document_->character();
    if (character == nullptr) return;
    QStringList free;
    for (const std::vector<std::string>& names :
         {character->morphNames(), character->boneNames()}) {
      for (const std::string& name : names) {
        if (bindings_->rowOf(name) < 0) free << QString::fromStdString(name);
      }
    }
    if (free.isEmpty()) {
      emit message(tr("Every bone and morph target of the character is bound"));
      return;
    }
    bool chosen = false;
    const QString target = QInputDialog::getItem(
        this, tr("Add binding"), tr("Bone or morph target to drive:"), free, 0, false, &chosen);
    if (chosen) addBinding(target.toStdString());
  });
  connect(ui_->removeBinding, &QPushButton::clicked, this, [this] {
    const QModelIndex current = ui_->bindingsTable->currentIndex();
    if (!current.isValid()) return;
    removeBinding(bindings_->data(bindings_->index(current.row(), BindingsModel::kTarget))
                      .toString()
                      .toStdString());
  });
}

MapPane::~MapPane() = default;

void MapPane::setDocument(StudioDocument* document) {
  document_ = document;
  QPushButton* save = ui_->saveRig;
  connect(save, &QPushButton::clicked, this, &MapPane::saveRig);
  connect(document_, &StudioDocument::projectChanged, this, &MapPane::buildSticks);
  connect(document_, &StudioDocument::timeChanged, this, &MapPane::showValues);
  connect(document_, &StudioDocument::tracksChanged, this, &MapPane::showValues);
  connect(document_, &StudioDocument::calibrationChanged, this, &MapPane::showValues);
  connect(document_, &StudioDocument::filtersChanged, this, &MapPane::showValues);
  connect(document_, &StudioDocument::characterChanged, this, &MapPane::showBindings);
  connect(document_, &StudioDocument::timeChanged, bindings_, &BindingsModel::refreshWeights);
  for (auto signal : {&StudioDocument::tracksChanged, &StudioDocument::calibrationChanged,
                      &StudioDocument::filtersChanged, &StudioDocument::rigChanged,
                      &StudioDocument::headChanged}) {
    connect(document_, signal, bindings_, &BindingsModel::refreshWeights);
  }
  bindings_->setDocument(document_);
  buildSticks();
  showBindings();
}

ControlStickWidget* MapPane::stick(const std::string& bone) const {
  return ui_->sticks->stick(bone);
}

const std::vector<ControlStickWidget*>& MapPane::sticks() const { return ui_->sticks->sticks(); }

void MapPane::buildSticks() {
  const rig::RigProfile& rig = document_->rig();
  QStringList head_bones;
  std::vector<rig::RigBone> driven;
  for (const rig::RigBone& bone : rig.bones) {
    if (bone.isHead()) {
      head_bones << QString::fromStdString(bone.bone);
    } else {
      driven.push_back(bone);
    }
  }
  ui_->sticks->setBones(driven, kStickColumns);
  QString text = tr("Rig '%1': %2 marker-driven bones")
                     .arg(QString::fromStdString(rig.name))
                     .arg(sticks().size());
  if (!head_bones.isEmpty()) {
    text += (head_bones.size() == 1 ? tr("; %1 follows the head sensors")
                                    : tr("; %1 follow the head sensors"))
                .arg(head_bones.join(", "));
  }
  info_->setText(text);
  showValues();
}

void MapPane::showValues() {
  const Clip& face = document_->face();
  const std::optional<Frame> frame =
      face.empty() ? std::nullopt : face.valueAt(document_->timeMs());
  for (ControlStickWidget* widget : sticks()) {
    const rig::RigBone* bone = document_->rig().find(widget->bone());
    if (!frame || bone == nullptr) {
      widget->setValue({0.0, 0.0}, false);
      continue;
    }
    const auto x = face.channels().find(bone->source + ".x");
    const auto y = face.channels().find(bone->source + ".y");
    if (!x || !y) {
      widget->setValue({0.0, 0.0}, false);
      continue;
    }
    widget->setValue({frame->values[*x], frame->values[*y]},
                     frame->isReal(*x) && frame->isReal(*y));
  }
}

void MapPane::showBindings() {
  bindings_->refresh();
  const character::LoadedCharacter* character = document_->character();
  ui_->addBinding->setEnabled(character != nullptr);
  ui_->removeBinding->setEnabled(character != nullptr);
  if (character == nullptr) {
    ui_->bindingsInfo->setText(
        tr("No character: the default head follows the rig. File > Load character binds yours."));
    return;
  }
  const auto& targets = document_->characterTargets();
  const auto automatic = std::count_if(targets.begin(), targets.end(),
                                       [](const rig::CharacterTarget& t) { return t.automatic; });
  ui_->bindingsInfo->setText(tr("%1: %2 bindings (%3 automatic)")
                                 .arg(QString::fromStdString(character->brief()))
                                 .arg(targets.size())
                                 .arg(automatic));
}

bool MapPane::addBinding(const std::string& target) {
  const character::LoadedCharacter* character = document_->character();
  if (character == nullptr) return false;
  rig::CharacterTarget t;
  const auto morphs = character->morphNames();
  if (std::find(morphs.begin(), morphs.end(), target) != morphs.end()) {
    t.kind = rig::TargetKind::morph;
    t.terms = {
        {std::string(rig::kArkitSource) + rig::arkitNameOf(target).value_or("JawOpen"), 1.0}};
  } else {
    t.kind = rig::TargetKind::bone;
    t.from = rig::kHeadSource;
  }
  t.target = target;
  std::vector<rig::CharacterTarget> targets = document_->characterTargets();
  targets.push_back(t);
  try {
    document_->setCharacterTargets(targets, tr("Bind %1").arg(QString::fromStdString(target)));
  } catch (const std::exception& error) {
    emit message(tr("Cannot bind %1: %2").arg(QString::fromStdString(target), error.what()));
    return false;
  }
  return true;
}

bool MapPane::removeBinding(const std::string& target) {
  std::vector<rig::CharacterTarget> targets = document_->characterTargets();
  const auto it = std::find_if(targets.begin(), targets.end(),
                               [&](const rig::CharacterTarget& t) { return t.target == target; });
  if (it == targets.end()) return false;
  targets.erase(it);
  try {
    document_->setCharacterTargets(targets, tr("Unbind %1").arg(QString::fromStdString(target)));
  } catch (const std::exception& error) {
    emit message(tr("Cannot unbind %1: %2").arg(QString::fromStdString(target), error.what()));
    return false;
  }
  return true;
}

void MapPane::saveRig() {
  try {
    document_->saveRig();
    emit message(
        tr("Saved the rig to %1").arg(QString::fromStdString(document_->rigPath().string())));
  } catch (const std::exception& error) {
    emit message(
        tr("Cannot save the rig: %1; pick a writable folder for the project").arg(error.what()));
  }
}

}  // namespace ilme::studio
