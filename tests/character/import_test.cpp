#include "ilme/character/import.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstring>

#include "test_support.hpp"

using namespace ilme::character;
using ilme::test::TempDir;

namespace {

std::filesystem::path robot() {
  return ilme::test::testData() / "characters" / "RobotExpressive.glb";
}

bool has(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::string base64(const void* data, std::size_t size) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  for (std::size_t i = 0; i < size; i += 3) {
    const unsigned v =
        (p[i] << 16) | ((i + 1 < size ? p[i + 1] : 0) << 8) | (i + 2 < size ? p[i + 2] : 0);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < size ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < size ? kAlphabet[v & 63] : '=';
  }
  return out;
}

// A .gltf of one triangle (with an embedded buffer), its node named `node`, with `extra` JSON
// merged into the root object and `mesh_extra` into the mesh (e.g. morph targets).
std::string triangleGltf(const std::string& extra = "", const std::string& primitive_extra = "",
                         const std::string& mesh_extra = "") {
  // Three vertices (float VEC3) then three more for a morph target's offsets.
  const float data[18] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0.5f, 0, 0, 0.5f, 0, 0, 0.5f};
  const std::string uri = "data:application/octet-stream;base64," + base64(data, sizeof data);
  return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],)"
         R"("nodes":[{"name":"Body","mesh":0}],)"
         R"("buffers":[{"byteLength":72,"uri":")" +
         uri +
         R"("}],)"
         R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},)"
         R"({"buffer":0,"byteOffset":36,"byteLength":36}],)"
         R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",)"
         R"("min":[0,0,0],"max":[1,1,0]},{"bufferView":1,"componentType":5126,"count":3,)"
         R"("type":"VEC3","min":[0,0,0.5],"max":[0,0,0.5]}],)"
         R"("meshes":[{"name":"Body","primitives":[{"attributes":{"POSITION":0})" +
         primitive_extra + "}]" + mesh_extra + "}]" + extra + "}";
}

const std::string kMorph = R"(,"targets":[{"POSITION":1}])";
const std::string kMorphNames = R"(,"extras":{"targetNames":["jawOpen"]})";

}  // namespace

TEST_CASE("RobotExpressive loads with its joints, morph targets and animations") {
  const LoadedCharacter robot_character = loadCharacter(robot());
  CHECK(robot_character.format == CharacterFormat::gltf);
  CHECK(robot_character.skinned);
  CHECK(robot_character.animations == 14);
  const std::vector<std::string> bones = robot_character.boneNames();
  CHECK(has(bones, "Head"));
  CHECK(has(bones, "Neck"));
  const std::vector<std::string> morphs = robot_character.morphNames();
  CHECK(morphs == std::vector<std::string>{"Angry", "Surprised", "Sad"});
  REQUIRE(robot_character.morph_meshes.size() == 1);
  CHECK(robot_character.morph_meshes[0].targets.size() == 3);
  CHECK(robot_character.character.triangleCount() == 3237);
  CHECK(robot_character.notes.empty());
  CHECK(robot_character.character.validate().ok());
  // At rest the head sits above the neck and both above the feet (glTF is +Y up, Ilme's frame).
  const auto rest = robot_character.character.skeleton.restModelFromBone();
  const auto& skeleton = robot_character.character.skeleton;
  const double head_y = rest[static_cast<std::size_t>(*skeleton.find("Head"))][3].y;
  const double neck_y = rest[static_cast<std::size_t>(*skeleton.find("Neck"))][3].y;
  CHECK(head_y > neck_y);
  float min_y = 1e9f, max_y = -1e9f;
  for (const Part& p : robot_character.character.parts) {
    for (const Vertex& v : p.vertices) {
      min_y = std::min(min_y, v.position_m.y);
      max_y = std::max(max_y, v.position_m.y);
    }
  }
  CHECK(neck_y > min_y + 0.5 * (max_y - min_y));
  CHECK(head_y < max_y);
}

TEST_CASE("a morph target's name and offsets come from the mesh's targetNames") {
  TempDir dir;
  const auto file = dir.path() / "face.gltf";
  ilme::test::writeText(file, triangleGltf("", kMorph, kMorphNames));
  const LoadedCharacter c = loadCharacter(file);
  CHECK(c.morphNames() == std::vector<std::string>{"jawOpen"});
  REQUIRE(c.character.parts.size() == 1);
  const Part& part = c.character.parts[0];
  REQUIRE(part.morphs.size() == 1);
  CHECK(part.morphs[0].position_deltas_m[2].z == Approx(0.5f));
  const auto moved = morphedPositions(part, {{"jawOpen", 0.5f}});
  CHECK(moved[1].x == Approx(1.0f));
  CHECK(moved[1].z == Approx(0.25f));
}

TEST_CASE("an unknown extension and a missing texture are named and the character still loads") {
  TempDir dir;
  const auto file = dir.path() / "face.gltf";
  ilme::test::writeText(
      file, triangleGltf(R"(,"extensionsUsed":["EXT_made_up"],"images":[{"uri":"skin.png"}],)"
                         R"("textures":[{"source":0}],"materials":[{"name":"Skin",)"
                         R"("pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}])",
                         kMorph + R"(,"material":0)", kMorphNames));
  const LoadedCharacter c = loadCharacter(file);
  REQUIRE(c.notes.size() == 2);
  const std::string all = c.notes[0] + " | " + c.notes[1];
  CHECK(all.find("EXT_made_up") != std::string::npos);
  CHECK(all.find("skin.png") != std::string::npos);
  CHECK(all.find("missing") != std::string::npos);
  CHECK(c.character.materials.at(0).base_color_bytes.empty());
}

TEST_CASE("bad character files are refused with what they are and what they have") {
  TempDir dir;
  SECTION("not a model") {
    const auto file = dir.path() / "notes.glb";
    ilme::test::writeText(file, "these are my notes, not a model\n");
    CHECK_THROWS_WITH(loadCharacter(file),
                      Catch::Contains("notes.glb") && Catch::Contains("not a readable glTF model"));
  }
  SECTION("a glb cut short") {
    const auto file = dir.path() / "cut.glb";
    const std::string bytes = ilme::test::readText(robot());
    ilme::test::writeText(file, bytes.substr(0, 2000));
    CHECK_THROWS_WITH(loadCharacter(file), Catch::Contains("cut.glb"));
  }
  SECTION("no mesh") {
    const auto file = dir.path() / "empty.gltf";
    ilme::test::writeText(file, R"({"asset":{"version":"2.0"},"nodes":[{"name":"Head"}]})");
    CHECK_THROWS_WITH(loadCharacter(file),
                      Catch::Contains("empty.gltf") && Catch::Contains("no mesh"));
  }
  SECTION("neither a skeleton nor morph targets") {
    const auto file = dir.path() / "rock.gltf";
    ilme::test::writeText(file, triangleGltf());
    CHECK_THROWS_WITH(loadCharacter(file), Catch::Contains("rock.gltf") &&
                                               Catch::Contains("neither a skeleton") &&
                                               Catch::Contains("Body"));
  }
  SECTION("an unknown format") {
    const auto file = dir.path() / "face.txt";
    ilme::test::writeText(file, "x");
    CHECK_THROWS_WITH(loadCharacter(file), Catch::Contains("not a character format"));
  }
  SECTION("a missing file") {
    CHECK_THROWS_WITH(loadCharacter(dir.path() / "nothing.glb"), Catch::Contains("nothing.glb"));
  }
}

TEST_CASE("a real VRM 0.x avatar loads facing +Z with its humanoid bones, left on +X") {
  const LoadedCharacter avatar =
      loadCharacter(ilme::test::testData() / "characters" / "cryptovoxels.vrm");
  CHECK(avatar.format == CharacterFormat::vrm0);
  CHECK(avatar.skinned);
  CHECK(avatar.character.validate().ok());
  // VRM 0.x faces -Z: half a turn about +Y into the head frame.
  CHECK(std::abs(avatar.head_from_model.w) < 1e-9);
  CHECK(std::abs(std::abs(avatar.head_from_model.y) - 1.0) < 1e-9);
  REQUIRE(avatar.humanoid.count("head") == 1);
  CHECK(avatar.humanoid.at("head") == "Head");
  CHECK(avatar.humanoid.at("leftFoot") == "Left ankle");
  // The feet point forward (+Z), the avatar's left leg is on +X (the actor's left), the head is
  // above the hips: read from the file's own humanoid map, after the conversion.
  const auto rest = avatar.character.skeleton.restModelFromBone();
  const auto at = [&](const std::string& role) {
    return rest[static_cast<std::size_t>(*avatar.character.skeleton.find(avatar.humanoid.at(role)))]
               [3];
  };
  CHECK(at("leftToes").z > at("leftFoot").z + 0.02);
  CHECK(at("rightToes").z > at("rightFoot").z + 0.02);
  CHECK(at("leftUpperLeg").x > at("rightUpperLeg").x + 0.05);
  CHECK(at("leftHand").x > at("rightHand").x + 0.2);
  CHECK(at("head").y > at("hips").y + 0.3);
  // The KHR extensions it uses are known or named; no morph targets here.
  CHECK(avatar.morphNames().empty());
}
