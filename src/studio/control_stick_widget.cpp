#include "ilme/studio/control_stick_widget.hpp"

#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QLabel>
#include <QPainter>
#include <QVBoxLayout>
#include <algorithm>

namespace ilme::studio {

// The stick's drawing: rings, axes and the knob.
class StickPad : public QWidget {
 public:
  explicit StickPad(const ControlStickWidget* owner) : owner_(owner) {
    setMinimumSize(120, 120);
    setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
  }
  bool real = false;

 protected:
  void paintEvent(QPaintEvent*) override {
    QPainter painter(this);
    painter.setRenderHint(QPainter::Antialiasing);
    const double side = std::min(width(), height()) - 4.0;
    const QPointF centre(width() / 2.0, height() / 2.0);
    const double unit = side / 2.0 / rig::ControlStick::kOuterRadius;  // px per normalized unit
    painter.fillRect(QRectF(centre.x() - side / 2, centre.y() - side / 2, side, side),
                     QColor(30, 33, 38));
    painter.setPen(QColor(70, 74, 82));
    painter.drawLine(QPointF(centre.x() - side / 2, centre.y()),
                     QPointF(centre.x() + side / 2, centre.y()));
    painter.drawLine(QPointF(centre.x(), centre.y() - side / 2),
                     QPointF(centre.x(), centre.y() + side / 2));
    painter.setPen(QPen(QColor(110, 170, 230), 1.5));
    painter.drawEllipse(centre, unit * rig::ControlStick::kInnerRadius,
                        unit * rig::ControlStick::kInnerRadius);
    painter.setPen(QPen(QColor(200, 90, 90), 1.0, Qt::DashLine));
    painter.drawEllipse(centre, unit * rig::ControlStick::kOuterRadius - 1,
                        unit * rig::ControlStick::kOuterRadius - 1);
    const glm::dvec2 v = owner_->stick().value();
    const QPointF knob(centre.x() + v.x * unit, centre.y() - v.y * unit);  // +y up
    const QColor colour = owner_->stick().clamped() ? QColor(230, 80, 80) : QColor(80, 230, 120);
    painter.setPen(QPen(colour, 2));
    painter.setBrush(real ? colour : Qt::NoBrush);
    painter.drawEllipse(knob, 6, 6);
  }

 private:
  const ControlStickWidget* owner_;
};

ControlStickWidget::ControlStickWidget(const rig::RigBone& bone, QWidget* parent)
    : QWidget(parent), bone_(bone.bone), rotate_(bone.mode == rig::BoneMode::rotate) {
  setObjectName(QString::fromStdString("stick_" + bone.bone));
  stick_.setScale(bone.scale);
  pad_ = new StickPad(this);
  auto* title =
      new QLabel(QString("<b>%1</b><br><small>%2, %3</small>")
                     .arg(QString::fromStdString(bone.bone), QString::fromStdString(bone.source),
                          rotate_ ? "rotate" : "translate"));
  auto makeSpin = [this](const char* axis) {
    auto* spin = new QDoubleSpinBox;
    spin->setObjectName(QString::fromStdString(bone_) + "_scale_" + axis);
    spin->setRange(-1000.0, 1000.0);
    spin->setDecimals(rotate_ ? 2 : 4);
    spin->setSingleStep(rotate_ ? 0.5 : 0.001);
    spin->setSuffix(rotate_ ? " °" : " m");
    spin->setToolTip(QString("Bone value per normalized unit of the stick's %1").arg(axis));
    spin->setMaximumWidth(120);
    return spin;
  };
  scale_x_ = makeSpin("x");
  scale_y_ = makeSpin("y");
  value_ = new QLabel;
  value_->setObjectName(QString::fromStdString(bone_) + "_value");
  auto* form = new QFormLayout;
  form->addRow("scale x", scale_x_);
  form->addRow("scale y", scale_y_);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(4, 4, 4, 4);
  layout->addWidget(title);
  layout->addWidget(pad_, 1);
  layout->addLayout(form);
  layout->addWidget(value_);
  setScale(bone.scale);
  auto edited = [this] {
    if (updating_) return;
    stick_.setScale({scale_x_->value(), scale_y_->value()});
    showBoneValue();
    emit scaleEdited(bone_, stick_.scale());
  };
  connect(scale_x_, &QDoubleSpinBox::valueChanged, this, edited);
  connect(scale_y_, &QDoubleSpinBox::valueChanged, this, edited);
}

void ControlStickWidget::setValue(glm::dvec2 raw, bool real) {
  stick_.setValue(raw);
  pad_->real = real;
  pad_->update();
  showBoneValue();
}

void ControlStickWidget::setScale(glm::dvec2 scale) {
  updating_ = true;
  stick_.setScale(scale);
  scale_x_->setValue(scale.x);
  scale_y_->setValue(scale.y);
  updating_ = false;
  showBoneValue();
}

void ControlStickWidget::showBoneValue() {
  const glm::dvec2 b = stick_.boneValue();
  value_->setText(
      rotate_
          ? QString("bone %1°, %2°").arg(b.x, 0, 'f', 1).arg(b.y, 0, 'f', 1)
          : QString("bone %1 mm, %2 mm").arg(b.x * 1000.0, 0, 'f', 1).arg(b.y * 1000.0, 0, 'f', 1));
}

ControlStickBoard::ControlStickBoard(QWidget* parent) : QWidget(parent) {
  auto* grid = new QGridLayout(this);
  grid->setSpacing(6);
}

void ControlStickBoard::setBones(const std::vector<rig::RigBone>& bones, int columns) {
  for (ControlStickWidget* s : sticks_) delete s;
  sticks_.clear();
  auto* grid = static_cast<QGridLayout*>(layout());
  columns = std::max(1, columns);
  for (const rig::RigBone& bone : bones) {
    auto* widget = new ControlStickWidget(bone, this);
    const int index = static_cast<int>(sticks_.size());
    grid->addWidget(widget, index / columns, index % columns);
    sticks_.push_back(widget);
    connect(widget, &ControlStickWidget::scaleEdited, this, &ControlStickBoard::scaleEdited);
  }
}

ControlStickWidget* ControlStickBoard::stick(const std::string& bone) const {
  for (ControlStickWidget* s : sticks_) {
    if (s->bone() == bone) return s;
  }
  return nullptr;
}

}  // namespace ilme::studio
