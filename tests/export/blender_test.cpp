#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <catch2/catch.hpp>

#include "export_support.hpp"
#include "ilme/character/default_head.hpp"
#include "ilme/export/gltf.hpp"
#include "ilme/export/text_formats.hpp"

using namespace ilme;

namespace {

QJsonObject parse(const std::string& json) {
  return QJsonDocument::fromJson(QByteArray::fromStdString(json)).object();
}

// The jaw's rotation in the take at sample `key`, in Blender's axes: glTF and BVH here share
// Ilme's head frame (x, y, z), which Blender's importers turn Z-up as (x, -z, y).
glm::dquat expectedInBlender(const exporter::TakeTracks& take, const std::string& bone, int key) {
  for (const auto& track : take.bones) {
    if (track.bone != bone) continue;
    const glm::dquat q = glm::normalize(track.rotations[static_cast<std::size_t>(key)]);
    return {q.w, q.x, -q.z, q.y};
  }
  FAIL("no bone " << bone);
  return {};
}

void checkRotation(const QJsonObject& result, const glm::dquat& expected) {
  const QJsonArray d = result["delta"].toArray();
  REQUIRE(d.size() == 4);
  glm::dquat got(d[0].toDouble(), d[1].toDouble(), d[2].toDouble(), d[3].toDouble());
  if (glm::dot(got, expected) < 0.0) got = -got;
  CHECK(got.w == Approx(expected.w).margin(1e-4));
  CHECK(got.x == Approx(expected.x).margin(1e-4));
  CHECK(got.y == Approx(expected.y).margin(1e-4));
  CHECK(got.z == Approx(expected.z).margin(1e-4));
}

}  // namespace

TEST_CASE("Blender imports the glb with each take's keyframes and the jaw's rotation") {
  test::TempDir dir;
  const exporter::TakeTracks take = test::syntheticTake("take_a", 26, 40, 20.0);
  exporter::writeGlb(character::makeDefaultHead(), {take}, {}, dir / "head.glb");
  int status = 0;
  const std::string json = test::blenderCheck("glb", dir / "head.glb", "jaw", 10, dir, status);
  INFO(json);
  REQUIRE(status == 0);
  const QJsonObject result = parse(json);
  // One action for the take, 26 rotation keys on the neck and the jaw.
  const QJsonObject actions = result["actions"].toObject();
  REQUIRE(actions.size() == 1);
  CHECK(actions.begin().key().startsWith("take_a"));
  CHECK(actions.begin().value().toObject()["jaw"].toInt() == 26);
  CHECK(actions.begin().value().toObject()["neck"].toInt() == 26);
  // Keys at the take's own times: 40 ms apart at Blender's 24 fps.
  const QJsonArray frames = result["frames"].toArray();
  const double fps = result["fps"].toDouble();
  CHECK(frames[1].toDouble() - frames[0].toDouble() == Approx(0.040 * fps).margin(1e-4));
  checkRotation(result, expectedInBlender(take, "jaw", 10));
}

TEST_CASE("Blender imports the bvh with one keyframe per frame and the jaw's rotation") {
  test::TempDir dir;
  const exporter::TakeTracks take = test::syntheticTake("take_a", 26, 40, 20.0);
  exporter::writeBvh(character::makeDefaultHead(), take, {}, dir / "head.bvh");
  int status = 0;
  const std::string json = test::blenderCheck("bvh", dir / "head.bvh", "jaw", 10, dir, status);
  INFO(json);
  REQUIRE(status == 0);
  const QJsonObject result = parse(json);
  const QJsonObject actions = result["actions"].toObject();
  REQUIRE(actions.size() == 1);
  const QJsonObject keys = actions.begin().value().toObject();
  for (const char* bone : {"neck", "head", "jaw", "lip_upper", "mouth_left"}) {
    CHECK(keys[bone].toInt() == 26);
  }
  CHECK(result["fps"].toDouble() == Approx(25.0));  // the 40 ms frame time
  checkRotation(result, expectedInBlender(take, "jaw", 10));
}
