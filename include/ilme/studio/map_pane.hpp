// MapPane (thesis §10): one ControlStickWidget per marker-driven bone of the rig profile, each
// showing its source marker's normalized position at the cursor (StudioDocument::face) and its
// bone scale, which the user edits live (StudioDocument::setBoneScale: the bones and the preview
// follow). "Save rig" writes the rig profile (rig/rig_profile.hpp) beside the project.
#pragma once

#include <QWidget>
#include <memory>
#include <string>
#include <vector>

class QLabel;
class QGridLayout;

namespace Ui {
class MapPane;
}

namespace ilme::studio {

class ControlStickWidget;
class StudioDocument;

class MapPane : public QWidget {
  Q_OBJECT
 public:
  // The layout is ui/map_pane.ui (the sticks are made per rig bone); setDocument (once) wires it.
  explicit MapPane(QWidget* parent = nullptr);
  ~MapPane() override;
  void setDocument(StudioDocument* document);

  const std::vector<ControlStickWidget*>& sticks() const { return sticks_; }
  ControlStickWidget* stick(const std::string& bone) const;
  void saveRig();  // what the button does; the outcome goes to `message`

 signals:
  void message(const QString& text);

 private:
  void buildSticks();
  void showValues();

  StudioDocument* document_ = nullptr;
  std::unique_ptr<Ui::MapPane> ui_;
  QGridLayout* grid_ = nullptr;
  QLabel* info_ = nullptr;
  std::vector<ControlStickWidget*> sticks_;
};

}  // namespace ilme::studio
