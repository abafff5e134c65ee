// MapPane (thesis §10): one ControlStickWidget per marker-driven bone of the rig profile, each
// showing its source marker's normalized position at the cursor (StudioDocument::face) and its
// bone scale, which the user edits live (StudioDocument::setBoneScale: the bones and the preview
// follow). "Save rig" writes the rig profile (rig/rig_profile.hpp) beside the project.
//
// Below, the bindings onto the project's character (StudioDocument::characterTargets, rig
// profile version 2 targets): one row per bone or morph target with its source, gain, dead zone,
// clamp, whether it was bound automatically, and for a morph its weight at the cursor as a bar.
// Editing a cell rebinds (StudioDocument::setCharacterTargets: undoable, the preview follows);
// Add binding and Remove binding add or drop a row the same way.
#pragma once

#include <QAbstractTableModel>
#include <QWidget>
#include <memory>
#include <string>
#include <vector>

class QLabel;

namespace Ui {
class MapPane;
}

namespace ilme::rig {
struct CharacterTarget;
}

namespace ilme::studio {

class ControlStickWidget;
class StudioDocument;

// A morph source as the table shows and takes it: "arkit:JawOpen", "-mouth_left.y", or weighted
// terms "0.5*arkit:MouthSmileLeft + 0.5*arkit:MouthSmileRight". parseTerms throws InputError for
// text it cannot read (the rig's validation then checks the sources exist).
QString formatTerms(const rig::CharacterTarget& target);
void parseTerms(const QString& text, rig::CharacterTarget& target);

// The bindings table: Target, Kind, Source, Gain, Dead zone, Clamp, Auto, Weight (a bar).
class BindingsModel : public QAbstractTableModel {
  Q_OBJECT
 public:
  enum Column { kTarget, kKind, kSource, kGain, kDeadZone, kClamp, kAuto, kWeight, kColumns };
  explicit BindingsModel(QObject* parent = nullptr);
  void setDocument(StudioDocument* document);
  int rowCount(const QModelIndex& parent = {}) const override;
  int columnCount(const QModelIndex& parent = {}) const override;
  QVariant data(const QModelIndex& index, int role = Qt::DisplayRole) const override;
  QVariant headerData(int section, Qt::Orientation orientation,
                      int role = Qt::DisplayRole) const override;
  Qt::ItemFlags flags(const QModelIndex& index) const override;
  // Rebinds through the document (undoable); false, with `message`, when it refuses.
  bool setData(const QModelIndex& index, const QVariant& value, int role = Qt::EditRole) override;
  int rowOf(const std::string& target) const;  // -1 when nothing binds it
  // A morph binding's weight at the cursor (0 for bones and undriven morphs).
  double weightAt(int row) const;
  void refresh();         // the document's bindings changed
  void refreshWeights();  // the cursor or the take moved

 signals:
  void message(const QString& text);

 private:
  StudioDocument* document_ = nullptr;
  std::vector<double> weights_;  // per row
};

class MapPane : public QWidget {
  Q_OBJECT
 public:
  // The layout is ui/map_pane.ui (the sticks are made per rig bone); setDocument (once) wires it.
  explicit MapPane(QWidget* parent = nullptr);
  ~MapPane() override;
  void setDocument(StudioDocument* document);

  const std::vector<ControlStickWidget*>& sticks() const;
  ControlStickWidget* stick(const std::string& bone) const;
  void saveRig();  // what the button does; the outcome goes to `message`
  BindingsModel* bindings() const { return bindings_; }
  // What Add binding and Remove binding do, without their dialogs: bind a bone or morph target of
  // the character (a morph to its ARKit curve by name, else to arkit:JawOpen; a bone to the head
  // sensors) or unbind one. False, with `message`, when the document refuses.
  bool addBinding(const std::string& target);
  bool removeBinding(const std::string& target);

 signals:
  void message(const QString& text);

 private:
  void buildSticks();
  void showValues();
  void showBindings();

  StudioDocument* document_ = nullptr;
  std::unique_ptr<Ui::MapPane> ui_;
  QLabel* info_ = nullptr;
  BindingsModel* bindings_ = nullptr;
};

}  // namespace ilme::studio
