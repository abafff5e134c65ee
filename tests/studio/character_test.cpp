// The animator's own character in the studio: File > Load character, the preview on it, the Map
// pane's bindings (rebind, undo), the project's `character` field, Export takes onto character.
#include <QTableView>
#include <QUndoStack>
#include <catch2/catch.hpp>
#include <filesystem>

#include "ilme/studio/map_pane.hpp"
#include "ilme/studio/preview_pane.hpp"
#include "studio_fixture.hpp"

using namespace ilme;

namespace {

std::filesystem::path robot() { return test::testData() / "characters" / "RobotExpressive.glb"; }

}  // namespace

TEST_CASE("loading RobotExpressive shows it in the preview and its bindings in the map pane") {
  test::TrackedStudio studio;
  studio::MainWindow& window = studio.window;
  const QImage head = window.previewPane()->image();
  REQUIRE(window.loadCharacter(robot()));
  REQUIRE(window.document()->character() != nullptr);
  const QImage on_robot = window.previewPane()->image();
  CHECK(on_robot != head);
  // The robot is orange: many more orange pixels than the default head shows.
  const auto orange = [](const QImage& image) {
    int n = 0;
    for (int y = 0; y < image.height(); y += 2) {
      for (int x = 0; x < image.width(); x += 2) {
        const QColor c = image.pixelColor(x, y);
        n += c.red() > 150 && c.green() > 60 && c.green() < 150 && c.blue() < 60;
      }
    }
    return n;
  };
  CHECK(orange(on_robot) > 10 * (orange(head) + 10));

  // Its Head and Neck follow the head sensors, bound automatically; no ARKit morph targets.
  studio::BindingsModel& bindings = *window.mapPane()->bindings();
  REQUIRE(bindings.rowOf("Head") >= 0);
  REQUIRE(bindings.rowOf("Neck") >= 0);
  CHECK(bindings.data(bindings.index(bindings.rowOf("Head"), studio::BindingsModel::kAuto))
            .toString() == "auto");
  // ... through the rig's bone that carries the head sensors (the default rig's neck).
  std::string head_sensor_bone;
  for (const rig::RigBone& b : window.document()->rig().bones) {
    if (b.isHead()) head_sensor_bone = b.bone;
  }
  REQUIRE_FALSE(head_sensor_bone.empty());
  CHECK(bindings.data(bindings.index(bindings.rowOf("Head"), studio::BindingsModel::kSource))
            .toString()
            .toStdString() == head_sensor_bone);
  CHECK(bindings.data(bindings.index(bindings.rowOf("Head"), studio::BindingsModel::kGain))
            .toDouble() == Approx(0.5));  // half on the Neck, half on the Head
  CHECK(bindings.rowOf("Surprised") < 0);
  // Add one: Surprised follows JawOpen; its weight bar is there.
  REQUIRE(window.mapPane()->addBinding("Surprised"));
  const int surprised = bindings.rowOf("Surprised");
  REQUIRE(surprised >= 0);
  CHECK(bindings.data(bindings.index(surprised, studio::BindingsModel::kSource)).toString() ==
        "arkit:JawOpen");
  CHECK(bindings.data(bindings.index(surprised, studio::BindingsModel::kWeight), Qt::UserRole)
            .isValid());

  // A file that is not a model: refused naming it; the robot stays.
  test::writeText(studio.capture.dir / "notes.glb", "not a model");
  CHECK_FALSE(window.loadCharacter(studio.capture.dir / "notes.glb"));
  CHECK(window.lastError().contains("notes.glb"));
  CHECK(window.document()->character()->path == robot());
}

TEST_CASE(
    "a morph binding's weight follows the cursor, rebinding it changes the preview, undo "
    "brings it back") {
  test::TrackedStudio studio;
  studio::MainWindow& window = studio.window;
  studio::StudioDocument& doc = *window.document();
  REQUIRE(window.loadCharacter("default"));  // the default head with its 52 ARKit morphs
  studio::BindingsModel& bindings = *window.mapPane()->bindings();
  const int jaw = bindings.rowOf("JawOpen");
  REQUIRE(jaw >= 0);
  CHECK(bindings.data(bindings.index(jaw, studio::BindingsModel::kAuto)).toString() == "auto");
  doc.setTimeMs(studio.capture.times_ms[0]);  // neutral
  const double neutral = bindings.weightAt(jaw);
  doc.setTimeMs(studio.capture.times_ms[2]);  // the widest mouth
  const double open = bindings.weightAt(jaw);
  CHECK(open > neutral + 0.2);
  // Framed on the head as posed now (Follow neck aims each frame where the last one was).
  window.previewPane()->frameHead();
  const QImage before = window.previewPane()->image();

  // Gain 0: the jaw stays shut at the same cursor, and the picture changes.
  const int steps = doc.undoStack()->count();
  REQUIRE(bindings.setData(bindings.index(jaw, studio::BindingsModel::kGain), "0"));
  CHECK(doc.undoStack()->count() == steps + 1);
  CHECK(bindings.weightAt(jaw) == Approx(0.0));
  CHECK(window.previewPane()->image() != before);
  CHECK(bindings.data(bindings.index(jaw, studio::BindingsModel::kAuto)).toString().isEmpty());
  REQUIRE_FALSE(doc.rig().targets.empty());  // the bindings are the rig's own now
  CHECK(doc.isModified());

  // A source that is no ARKit curve: refused, nothing changes.
  CHECK_FALSE(
      bindings.setData(bindings.index(jaw, studio::BindingsModel::kSource), "arkit:JawWideOpen"));
  CHECK(doc.undoStack()->count() == steps + 1);

  doc.undoStack()->undo();
  CHECK(bindings.weightAt(jaw) == Approx(open));
  window.previewPane()->frameHead();
  CHECK(window.previewPane()->image() == before);
  CHECK(doc.rig().targets.empty());
  doc.undoStack()->redo();
  CHECK(bindings.weightAt(jaw) == Approx(0.0));
}

TEST_CASE("the project saves its character and opens with it again") {
  test::TrackedStudio studio;
  REQUIRE(studio.window.loadCharacter(robot()));
  REQUIRE(studio.window.saveProjectAs(studio.capture.project));
  CHECK(test::readText(studio.capture.project).find("RobotExpressive.glb") != std::string::npos);
  studio::MainWindow reopened;
  REQUIRE(reopened.openProject(studio.capture.project));
  REQUIRE(reopened.document()->character() != nullptr);
  CHECK(reopened.document()->character()->path == robot());
  CHECK(reopened.mapPane()->bindings()->rowOf("Head") >= 0);
  // Undo of the load goes back to the default head.
  studio.window.document()->undoStack()->undo();
  CHECK(studio.window.document()->character() == nullptr);
  CHECK(studio.window.document()->project().character.empty());
}

TEST_CASE("Export takes onto character writes the processed takes onto the loaded character") {
  test::TrackedStudio studio;
  const std::filesystem::path out = studio.capture.dir / "robot-takes.glb";
  CHECK_FALSE(studio.window.exportTakesOntoCharacter(out));  // no character yet
  CHECK(studio.window.lastError().contains("Load character"));
  REQUIRE(studio.window.loadCharacter(robot()));
  REQUIRE(studio.window.saveProjectAs(studio.capture.project));
  studio.window.processAllTakes();
  studio.window.processJob()->wait();
  REQUIRE_FALSE(studio.window.animationFile().empty());
  REQUIRE(studio.window.exportTakesOntoCharacter(out));
  const std::string bytes = test::readText(out);
  CHECK(bytes.substr(0, 4) == "glTF");
  // The robot's own 14 animations are kept and the take "full" added.
  CHECK(bytes.find("\"full\"") != std::string::npos);
  CHECK(bytes.find("\"Dance\"") != std::string::npos);
  // The channel CSV of the same bindings: the robot's Head and Neck columns.
  const std::filesystem::path csv = studio.capture.dir / "robot-takes.csv";
  REQUIRE(studio.window.exportTakesOntoCharacter(csv, {}, exporter::CharacterOutput::channel_csv));
  const std::string header = test::readText(csv).substr(0, test::readText(csv).find('\n'));
  CHECK(header.find("Head.qw") != std::string::npos);
  CHECK(header.find("Neck.qw") != std::string::npos);
}
