// ControlStickWidget (thesis §10): one rig bone's ControlStick drawn as a game pad's analogue
// stick: a box with the inner ring (radius 1, the calibration's extremes) and the outer ring
// (1.5, where values are clamped), and the knob at the bone's normalized source marker position at
// the cursor. Below it the bone's 2D scale (degrees or metres per normalized unit), editable; an
// edit emits scaleEdited. The stick's maths is rig::ControlStick's.
#pragma once

#include <QWidget>
#include <glm/vec2.hpp>
#include <string>
#include <vector>

#include "ilme/rig/control_stick.hpp"
#include "ilme/rig/rig_profile.hpp"

class QDoubleSpinBox;
class QLabel;

namespace ilme::studio {

class StickPad;

class ControlStickWidget : public QWidget {
  Q_OBJECT
 public:
  explicit ControlStickWidget(const rig::RigBone& bone, QWidget* parent = nullptr);

  const std::string& bone() const { return bone_; }
  const rig::ControlStick& stick() const { return stick_; }
  // The source marker's normalized value at the cursor (clamped onto the outer ring for the knob);
  // `real` false draws the knob hollow (lost or missing).
  void setValue(glm::dvec2 raw, bool real);
  void setScale(glm::dvec2 scale);  // does not emit scaleEdited
  QDoubleSpinBox* scaleX() const { return scale_x_; }
  QDoubleSpinBox* scaleY() const { return scale_y_; }

 signals:
  void scaleEdited(const std::string& bone, glm::dvec2 scale);

 private:
  void showBoneValue();

  std::string bone_;
  bool rotate_ = false;
  rig::ControlStick stick_;
  StickPad* pad_ = nullptr;
  QDoubleSpinBox* scale_x_ = nullptr;
  QDoubleSpinBox* scale_y_ = nullptr;
  QLabel* value_ = nullptr;
  bool updating_ = false;
};

// The board of a rig's ControlSticks, one per marker-driven bone in a grid of `columns`, made
// anew by setBones (the rig decides how many, so the form promotes the board, not each stick).
// A stick's scale edit comes out as scaleEdited.
class ControlStickBoard : public QWidget {
  Q_OBJECT
 public:
  explicit ControlStickBoard(QWidget* parent = nullptr);

  void setBones(const std::vector<rig::RigBone>& bones, int columns = 4);
  const std::vector<ControlStickWidget*>& sticks() const { return sticks_; }
  ControlStickWidget* stick(const std::string& bone) const;  // nullptr when it has none

 signals:
  void scaleEdited(const std::string& bone, glm::dvec2 scale);

 private:
  std::vector<ControlStickWidget*> sticks_;
};

}  // namespace ilme::studio
