#include "ilme/studio/map_pane.hpp"

#include <QGridLayout>
#include <QLabel>
#include <QPushButton>

#include "ilme/studio/control_stick_widget.hpp"
#include "ilme/studio/studio_document.hpp"
#include "ui_map_pane.h"

namespace ilme::studio {

namespace {

constexpr int kColumns = 4;

}  // namespace

MapPane::MapPane(QWidget* parent) : QWidget(parent), ui_(std::make_unique<Ui::MapPane>()) {
  ui_->setupUi(this);
  setObjectName("mapPane");
  grid_ = ui_->sticksGrid;
  info_ = ui_->mapInfo;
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
  buildSticks();
}

ControlStickWidget* MapPane::stick(const std::string& bone) const {
  for (ControlStickWidget* s : sticks_) {
    if (s->bone() == bone) return s;
  }
  return nullptr;
}

void MapPane::buildSticks() {
  for (ControlStickWidget* s : sticks_) delete s;
  sticks_.clear();
  const rig::RigProfile& rig = document_->rig();
  QStringList head_bones;
  for (const rig::RigBone& bone : rig.bones) {
    if (bone.isHead()) {
      head_bones << QString::fromStdString(bone.bone);
      continue;
    }
    auto* widget = new ControlStickWidget(bone);
    const int index = static_cast<int>(sticks_.size());
    grid_->addWidget(widget, index / kColumns, index % kColumns);
    sticks_.push_back(widget);
    connect(widget, &ControlStickWidget::scaleEdited, this,
            [this](const std::string& name, glm::dvec2 scale) {
              document_->setBoneScale(name, scale);
            });
  }
  QString text = tr("Rig '%1': %2 marker-driven bones")
                     .arg(QString::fromStdString(rig.name))
                     .arg(sticks_.size());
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
  for (ControlStickWidget* widget : sticks_) {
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
