#include "ilme/rig/rig_profile.hpp"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <catch2/catch.hpp>

#include "test_support.hpp"

using namespace ilme;
using namespace ilme::rig;

namespace {

// The marker ids and sides of the bundled thesis-12 layout, read straight from its file.
std::map<std::string, std::string> thesisMarkerSides() {
  const std::string text = test::readText(test::assets() / "layouts" / "thesis-12.json");
  std::map<std::string, std::string> sides;
  for (const auto& m : QJsonDocument::fromJson(QByteArray::fromStdString(text))
                           .object()
                           .value("markers")
                           .toArray()) {
    sides[m.toObject().value("id").toString().toStdString()] =
        m.toObject().value("side").toString().toStdString();
  }
  return sides;
}

std::vector<std::string> keys(const std::map<std::string, std::string>& map) {
  std::vector<std::string> out;
  for (const auto& [k, v] : map) out.push_back(k);
  return out;
}

const char* kMinimal = R"({
  "format": "ilme-rig-profile", "version": 1, "name": "tiny", "layout": "thesis-12",
  "bones": [
    {"bone": "jaw", "source": "chin", "mode": "rotate", "axes": {"x": "+Y", "y": "-X"},
     "scale": [5, 20], "limits": {"x": [-2, 25]}},
    {"bone": "chin", "source": "chin", "mode": "translate", "scale": [0.01, 0.02],
     "parent": "jaw", "offset_from_parent_m": [0, -0.06, 0.08]}
  ]
})";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("the default rig maps every bone of the default head from the thesis-12 markers") {
  const RigProfile rig = readRigProfile(test::assets() / "rigs" / "default.json");
  const auto sides = thesisMarkerSides();
  REQUIRE(sides.size() == 12);
  CHECK_NOTHROW(rig.requireMarkers(keys(sides), "default.json"));
  // The default head's skeleton, less its unanimated "head" bone.
  const std::vector<std::string> skeleton = {"neck",
                                             "head",
                                             "brow_right_inner",
                                             "brow_right_outer",
                                             "brow_left_inner",
                                             "brow_left_outer",
                                             "cheek_left",
                                             "cheek_right",
                                             "lip_upper",
                                             "mouth_left",
                                             "mouth_right",
                                             "jaw",
                                             "lip_lower",
                                             "chin"};
  CHECK(rig.missingBones(skeleton).empty());
  CHECK(rig.bones.size() == skeleton.size() - 1);
  CHECK(rig.find("head") == nullptr);
  // The thesis's modes: the neck and the jaw rotate, every other bone translates.
  for (const auto& bone : rig.bones) {
    INFO(bone.bone);
    const bool rotates = bone.bone == "neck" || bone.bone == "jaw";
    CHECK((bone.mode == BoneMode::rotate) == rotates);
  }
  CHECK(rig.find("neck")->isHead());
  CHECK(rig.find("jaw")->source == "chin");
  CHECK(rig.find("lip_lower")->parent == "jaw");
  CHECK(rig.find("chin")->parent == "jaw");
  // No swapped sides: a bone on the actor's left follows a marker on the actor's left.
  for (const auto& bone : rig.bones) {
    if (bone.isHead()) continue;
    INFO(bone.bone << " <- " << bone.source);
    const std::string side = sides.at(bone.source);
    if (bone.bone.find("left") != std::string::npos) CHECK(side == "left");
    if (bone.bone.find("right") != std::string::npos) CHECK(side == "right");
    // Inner brow bones follow the marker nearer the nose (A), outer ones B.
    if (bone.bone.find("inner") != std::string::npos) CHECK(bone.source.back() == 'a');
    if (bone.bone.find("outer") != std::string::npos) CHECK(bone.source.back() == 'b');
  }
}

TEST_CASE("a rig naming a marker the layout does not have is refused with what to fix") {
  const RigProfile rig =
      rigProfileFromJson(replaced(kMinimal, "\"source\": \"chin\", \"mode\": \"rotate\"",
                                  "\"source\": \"chin_tip\", \"mode\": \"rotate\""),
                         "tiny.json");
  try {
    rig.requireMarkers({"control", "chin", "lip_lower"}, "tiny.json");
    FAIL("no error");
  } catch (const InputError& error) {
    CHECK_THAT(error.what(), Catch::Contains("tiny.json") && Catch::Contains("bone 'jaw'") &&
                                 Catch::Contains("marker 'chin_tip'") &&
                                 Catch::Contains("layout 'thesis-12'") &&
                                 Catch::Contains("it has: control, chin, lip_lower") &&
                                 Catch::Contains("change the bone's source"));
  }
}

TEST_CASE("rig profile errors name the file, the bone and the field") {
  auto message = [](const std::string& text) {
    try {
      rigProfileFromJson(text, "r.json");
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(message(replaced(kMinimal, "\"scale\": [5, 20],", "\"scale\": [5, 20]")),
             Catch::StartsWith("r.json:5: not valid JSON"));
  CHECK_THAT(message(replaced(kMinimal, "\"version\": 1", "\"version\": 3")),
             Catch::Contains("version") && Catch::Contains("reads rig profile versions 1 to 2"));
  // Version 1 is still read; version 2 (targets for the animator's own character) too.
  CHECK(message(replaced(kMinimal, "\"version\": 1", "\"version\": 2")) == "no error");
  CHECK_THAT(message(replaced(kMinimal, "ilme-rig-profile", "ilme-project")),
             Catch::Contains("is this a rig profile?"));
  CHECK_THAT(message(replaced(kMinimal, "\"-X\"", "\"down\"")),
             Catch::Contains("bone 'jaw'") && Catch::Contains("'axes.y'"));
  CHECK_THAT(message(replaced(kMinimal, "\"mode\": \"rotate\"", "\"mode\": \"spin\"")),
             Catch::Contains("'mode'") && Catch::Contains("\"rotate\" or \"translate\""));
  CHECK_THAT(message(replaced(kMinimal, "[-2, 25]", "[25, -2]")),
             Catch::Contains("bone 'jaw'") && Catch::Contains("limits.x"));
  CHECK_THAT(message(replaced(kMinimal, "\"bone\": \"chin\"", "\"bone\": \"jaw\"")),
             Catch::Contains("appears twice"));
  CHECK_THAT(message(replaced(kMinimal, "\"mode\": \"rotate\"", "\"mode\": \"translate\"")),
             Catch::Contains("parent 'jaw' must be a rotate bone"));
  CHECK_THAT(message(replaced(kMinimal, "\"axes\": {\"x\": \"+Y\", \"y\": \"-X\"}",
                              "\"axes\": {\"x\": \"+X\", \"y\": \"-X\"}")),
             Catch::Contains("two different bone axes"));
  CHECK_THAT(
      message(replaced(kMinimal,
                       "\"source\": \"chin\", \"mode\": \"translate\", \"scale\": [0.01, 0.02],",
                       "\"source\": \"head\", \"mode\": \"translate\",")),
      Catch::Contains("head source can only rotate"));
  CHECK_THAT(message(replaced(kMinimal, "[0.01, 0.02]", "[0.01]")),
             Catch::Contains("'scale' must be an array of 2 numbers"));
  CHECK_THROWS_WITH(readRigProfile("/nonexistent/rig.json"),
                    Catch::Contains("/nonexistent/rig.json"));
}

TEST_CASE("a rig profile written and read again is the same") {
  test::TempDir dir;
  RigProfile rig = rigProfileFromJson(kMinimal, "tiny.json");
  rig.bones[0].scale = {7.25, 19.5};  // as the studio's ControlStick would after an edit
  writeRigProfile(rig, dir / "tiny.json");
  const RigProfile back = readRigProfile(dir / "tiny.json");
  REQUIRE(back.bones.size() == 2);
  CHECK(back.name == "tiny");
  CHECK(back.layout == "thesis-12");
  CHECK(back.bones[0].scale == glm::dvec2(7.25, 19.5));
  CHECK(back.bones[0].stick_x.axis == 1);
  CHECK(back.bones[0].stick_y.axis == 0);
  CHECK(back.bones[0].stick_y.sign == -1.0);
  REQUIRE(back.bones[0].limits[0].has_value());
  CHECK(back.bones[0].limits[0]->max == 25.0);
  CHECK_FALSE(back.bones[0].limits[1].has_value());
  CHECK(back.bones[1].parent == "jaw");
  CHECK(back.bones[1].offset_from_parent_m == glm::dvec3(0, -0.06, 0.08));
  CHECK(rigProfileToJson(back) == rigProfileToJson(rig));
}
