#include "ilme/export/gltf.hpp"

#include <QByteArray>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <catch2/catch.hpp>
#include <cstring>

#include "export_support.hpp"
#include "ilme/character/default_head.hpp"

using namespace ilme;

namespace {

QJsonObject glbJson(const std::vector<std::uint8_t>& glb) {
  std::uint32_t magic = 0, version = 0, length = 0, json_length = 0, json_type = 0;
  std::memcpy(&magic, glb.data(), 4);
  std::memcpy(&version, glb.data() + 4, 4);
  std::memcpy(&length, glb.data() + 8, 4);
  std::memcpy(&json_length, glb.data() + 12, 4);
  std::memcpy(&json_type, glb.data() + 16, 4);
  REQUIRE(magic == 0x46546C67u);
  REQUIRE(version == 2);
  REQUIRE(length == glb.size());
  REQUIRE(json_type == 0x4E4F534Au);
  const QByteArray json(reinterpret_cast<const char*>(glb.data() + 20), int(json_length));
  return QJsonDocument::fromJson(json).object();
}

}  // namespace

TEST_CASE("the skinned default head exports as a glTF the Khronos validator passes cleanly") {
  test::TempDir dir;
  const character::Character head = character::makeDefaultHead();
  const auto summary =
      exporter::writeGlb(head, {test::syntheticTake("take_a")}, {}, dir / "head.glb");
  CHECK(summary.triangles == head.triangleCount());
  CHECK(summary.animations == 1);
  std::string report;
  INFO(report);
  const int verdict = test::validateGltf(dir / "head.glb", report, dir);
  INFO(report);
  CHECK(verdict == 0);
  CHECK(report.find("errors 0 warnings 0") != std::string::npos);
}

TEST_CASE("a skeleton-only glTF with two takes passes the validator and holds no mesh") {
  test::TempDir dir;
  const character::Character head = character::makeDefaultHead();
  exporter::GltfOptions options;
  options.skeleton_only = true;
  exporter::TakeTracks second = test::syntheticTake("take_b", 5, 33);
  second.head_rotations.assign(5, quatFromEuler({5.0, 10.0, -3.0}));
  exporter::writeGlb(head, {test::syntheticTake("take_a"), second}, options, dir / "skel.glb");
  std::string report;
  const int verdict = test::validateGltf(dir / "skel.glb", report, dir);
  INFO(report);
  CHECK(verdict == 0);
  const QJsonObject gltf =
      glbJson(exporter::encodeGlb(head, {test::syntheticTake("a"), second}, options));
  CHECK_FALSE(gltf.contains("meshes"));
  CHECK_FALSE(gltf.contains("skins"));
  CHECK(gltf["nodes"].toArray().size() == int(head.skeleton.bones.size()));
}

TEST_CASE("each take becomes an animation on its own sample times with rest-relative channels") {
  const character::Character head = character::makeDefaultHead();
  const exporter::TakeTracks take = test::syntheticTake("line_007", 26, 40, 20.0);
  const QJsonObject gltf = glbJson(exporter::encodeGlb(head, {take}, {}));
  const QJsonArray animations = gltf["animations"].toArray();
  REQUIRE(animations.size() == 1);
  const QJsonObject animation = animations[0].toObject();
  CHECK(animation["name"].toString() == "line_007");
  // neck and jaw rotate, mouth_left and lip_upper translate: four channels.
  const QJsonArray channels = animation["channels"].toArray();
  REQUIRE(channels.size() == 4);
  const QJsonArray accessors = gltf["accessors"].toArray();
  const QJsonArray nodes = gltf["nodes"].toArray();
  for (const auto& c : channels) {
    const QJsonObject channel = c.toObject();
    const QJsonObject sampler =
        animation["samplers"].toArray()[channel["sampler"].toInt()].toObject();
    CHECK(sampler["interpolation"].toString() == "LINEAR");
    const QJsonObject input = accessors[sampler["input"].toInt()].toObject();
    CHECK(input["count"].toInt() == 26);
    CHECK(input["min"].toArray()[0].toDouble() == 0.0);
    CHECK(input["max"].toArray()[0].toDouble() == Approx(1.0));  // 25 * 40 ms
    const QString node =
        nodes[channel["target"].toObject()["node"].toInt()].toObject()["name"].toString();
    const QString path = channel["target"].toObject()["path"].toString();
    CHECK(((node == "neck" || node == "jaw") ? path == "rotation" : path == "translation"));
  }
}

TEST_CASE("a take animating bones the character lacks is refused naming them, leaving no file") {
  test::TempDir dir;
  exporter::TakeTracks take = test::syntheticTake("take_a");
  take.bones.push_back({"tongue_tip", {}, std::vector<glm::dvec3>(take.sampleCount())});
  take.bones.push_back({"ear_left", {}, std::vector<glm::dvec3>(take.sampleCount())});
  try {
    exporter::writeGlb(character::makeDefaultHead(), {take}, {}, dir / "out.glb");
    FAIL("the export went through");
  } catch (const InputError& error) {
    CHECK(std::string(error.what()).find("tongue_tip, ear_left") != std::string::npos);
  }
  CHECK(std::filesystem::is_empty(dir.path()));
}

TEST_CASE("takes with times that do not increase or channels of the wrong length are refused") {
  exporter::TakeTracks take = test::syntheticTake("bad");
  take.times_ms[3] = take.times_ms[2];
  CHECK_THROWS_WITH(exporter::encodeGlb(character::makeDefaultHead(), {take}, {}),
                    Catch::Contains("take 'bad'") && Catch::Contains("sample 3"));
  exporter::TakeTracks shortened = test::syntheticTake("short");
  shortened.bones[1].rotations.pop_back();
  CHECK_THROWS_WITH(exporter::encodeGlb(character::makeDefaultHead(), {shortened}, {}),
                    Catch::Contains("'jaw'"));
}
