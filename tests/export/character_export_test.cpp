// Export onto the animator's own character: RobotExpressive (a real third-party file) and a small
// generated character whose morph targets use each ARKit naming style.
#include "ilme/export/character_export.hpp"

#include <tiny_gltf.h>

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "export_support.hpp"
#include "ilme/character/default_head.hpp"
#include "ilme/export/gltf.hpp"
#include "ilme/rig/bindings.hpp"
#include "ilme/runtime/animation.hpp"

using namespace ilme;

namespace {

std::filesystem::path robot() { return test::testData() / "characters" / "RobotExpressive.glb"; }

rig::RigProfile defaultRig() {
  return rig::readRigProfile(test::assets() / "rigs" / "default.json");
}

// A face of a few quads: bones mixamorig:Neck -> mixamorig:Head -> Jaw, morph targets named in
// each ARKit style on part "Face", and one more style on part "Teeth".
character::Character styledCharacter() {
  using namespace character;
  Character c;
  c.name = "styled";
  c.skeleton.bones = {{"mixamorig:Neck", -1, {0.0, 1.4, 0.0}},
                      {"mixamorig:Head", 0, {0.0, 0.1, 0.0}},
                      {"Jaw", 1, {0.0, 0.0, 0.05}}};
  c.materials = {Material{"skin"}};
  const auto quad_part = [&](const std::string& name, double z, std::uint16_t bone,
                             const std::vector<std::string>& morphs) {
    Part p;
    p.name = name;
    for (int i = 0; i < 4; ++i) {
      Vertex v;
      v.position_m = {static_cast<float>(i % 2) * 0.1f - 0.05f,
                      1.5f + static_cast<float>(i / 2) * 0.1f, static_cast<float>(z)};
      v.joints = {bone, 0, 0, 0};
      p.vertices.push_back(v);
    }
    p.triangles = {{0, 1, 2}, {2, 1, 3}};
    for (std::size_t m = 0; m < morphs.size(); ++m) {
      MorphTarget t;
      t.name = morphs[m];
      t.position_deltas_m.assign(4, glm::vec3(0.0f, -0.01f * static_cast<float>(m + 1), 0.0f));
      p.morphs.push_back(t);
    }
    c.parts.push_back(p);
  };
  quad_part("Face", 0.1, 1,
            {"blendShape1.jawOpen", "MouthSmileLeft", "mouthSmile_R", "AK_44_BrowInnerUp",
             "browOuterUp.L", "Blink"});
  quad_part("Teeth", 0.08, 2, {"JawOpen"});
  return c;
}

// Per key frame of the take, what the exported file says (read back by tinygltf).
struct ReadBack {
  tinygltf::Model model;
  std::vector<float> floats(int accessor) const {
    const tinygltf::Accessor& a = model.accessors.at(static_cast<std::size_t>(accessor));
    const tinygltf::BufferView& v = model.bufferViews.at(static_cast<std::size_t>(a.bufferView));
    const auto n = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
    std::vector<float> out(a.count * static_cast<std::size_t>(n));
    std::memcpy(out.data(), model.buffers[0].data.data() + v.byteOffset + a.byteOffset,
                out.size() * 4);
    return out;
  }
  const tinygltf::Animation* animation(const std::string& name) const {
    for (const auto& a : model.animations) {
      if (a.name == name) return &a;
    }
    return nullptr;
  }
  int node(const std::string& name) const {
    for (std::size_t i = 0; i < model.nodes.size(); ++i) {
      if (model.nodes[i].name == name) return static_cast<int>(i);
    }
    return -1;
  }
  // The output of `animation`'s channel on `node` / `path`.
  std::vector<float> channel(const tinygltf::Animation& a, int node_index,
                             const std::string& path) const {
    for (const auto& c : a.channels) {
      if (c.target_node == node_index && c.target_path == path) {
        return floats(a.samplers.at(static_cast<std::size_t>(c.sampler)).output);
      }
    }
    return {};
  }
};

ReadBack readBack(const std::filesystem::path& file) {
  ReadBack r;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int,
                           const unsigned char*, int, void*) { return true; },
                        nullptr);
  std::string error, warning;
  REQUIRE(loader.LoadBinaryFromFile(&r.model, &error, &warning, file.string()));
  return r;
}

// The validator's messages (errors and warnings) as "CODE POINTER" lines.
std::set<std::string> problems(const std::filesystem::path& glb, const test::TempDir& dir) {
  std::string report;
  test::validateGltf(glb, report, dir);
  std::set<std::string> out;
  std::istringstream in(report);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("severity 0 ", 0) == 0 || line.rfind("severity 1 ", 0) == 0) {
      out.insert(line.substr(11, line.find(':') - 11));
    }
  }
  return out;
}

void writeBytes(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

double expectedJawOpen(const exporter::TakeTracks& take, std::size_t s) {
  // LiveLinkOptions' default: 25 degrees of jaw pitch is JawOpen = 1.
  const double pitch = eulerFromQuat(take.bones[1].rotations[s]).pitch_deg;
  return std::clamp(pitch / 25.0, 0.0, 1.0);
}

}  // namespace

TEST_CASE("ARKit names in every common style bind to their curves") {
  CHECK(rig::arkitNameOf("jawOpen") == "JawOpen");
  CHECK(rig::arkitNameOf("JawOpen") == "JawOpen");
  CHECK(rig::arkitNameOf("jaw_open") == "JawOpen");
  CHECK(rig::arkitNameOf("eyeBlink_L") == "EyeBlinkLeft");
  CHECK(rig::arkitNameOf("eyeBlinkRight") == "EyeBlinkRight");
  CHECK(rig::arkitNameOf("mouthSmile_R") == "MouthSmileRight");
  CHECK(rig::arkitNameOf("browOuterUp.L") == "BrowOuterUpLeft");
  CHECK(rig::arkitNameOf("AK_25_JawOpen") == "JawOpen");
  CHECK(rig::arkitNameOf("blendShape1.jawOpen") == "JawOpen");
  CHECK(rig::arkitNameOf("jawOpen_L") == "JawOpen");
  CHECK(rig::arkitNameOf("cheekSquint_L") == "CheekSquintLeft");
  CHECK(!rig::arkitNameOf("Blink"));
  CHECK(!rig::arkitNameOf("Surprised"));
  CHECK(rig::conventionalBone({"Armature", "mixamorig:Hips", "mixamorig:Head"}, "head") ==
        "mixamorig:Head");
  CHECK(rig::conventionalBone({"J_Bip_C_Neck", "J_Bip_C_Head"}, "neck") == "J_Bip_C_Neck");
  CHECK(rig::conventionalBone({"a", "b"}, "head", {{"head", "b"}}) == "b");
  CHECK(!rig::conventionalBone({"Headlight"}, "head"));
  CHECK(!rig::conventionalBone({"Head_end"}, "head"));
  CHECK(rig::conventionalBone({"RobotArmature_Neck"}, "neck") == "RobotArmature_Neck");
}

TEST_CASE("takes on RobotExpressive keep its 14 animations and drive its Head and Neck") {
  test::TempDir dir;
  const character::LoadedCharacter robot_character = character::loadCharacter(robot());
  const rig::RigProfile rig = defaultRig();
  const auto targets = rig::bindCharacter(rig, robot_character.boneNames(),
                                          robot_character.morphNames(), {}, "rig", "robot");
  const exporter::TakeTracks take = test::syntheticTake("line_001");
  const exporter::CharacterTake on_robot =
      exporter::evaluateTake(robot_character, targets, rig, take);
  exporter::CharacterExportSummary summary;
  writeBytes(dir / "robot.glb",
             exporter::encodeCharacterGlb(robot_character, {on_robot}, &summary));
  CHECK(summary.animations_kept == 14);
  const ReadBack out = readBack(dir / "robot.glb");
  const ReadBack in = readBack(robot());
  REQUIRE(out.model.animations.size() == 15);
  for (std::size_t i = 0; i < 14; ++i) {
    CHECK(out.model.animations[i].name == in.model.animations[i].name);
    CHECK(out.model.animations[i].channels.size() == in.model.animations[i].channels.size());
  }
  CHECK(out.model.meshes.size() == in.model.meshes.size());
  CHECK(out.model.materials.size() == in.model.materials.size());
  CHECK(out.model.nodes.size() == in.model.nodes.size());
  CHECK(out.model.skins.size() == in.model.skins.size());
  // The original data is byte for byte the same: the takes are appended after it.
  REQUIRE(out.model.buffers[0].data.size() > in.model.buffers[0].data.size());
  CHECK(std::equal(in.model.buffers[0].data.begin(), in.model.buffers[0].data.end(),
                   out.model.buffers[0].data.begin()));

  const tinygltf::Animation* line = out.animation("line_001");
  REQUIRE(line != nullptr);
  const int head = out.node("Head"), neck = out.node("Neck");
  const std::vector<float> head_q = out.channel(*line, head, "rotation");
  const std::vector<float> neck_q = out.channel(*line, neck, "rotation");
  REQUIRE(head_q.size() == take.sampleCount() * 4);
  REQUIRE(neck_q.size() == take.sampleCount() * 4);
  // Neck and head each turn half the take's neck yaw about the head frame's +Y: composed in the
  // model frame they give the take's rotation.
  const auto& skeleton = robot_character.character.skeleton;
  const auto rest = skeleton.restModelFromBone();
  for (std::size_t s : {0u, 6u, 13u, 19u}) {
    character::Pose pose;
    pose.bones.resize(skeleton.bones.size());
    const auto set = [&](const std::string& bone, const std::vector<float>& q) {
      const int b = *skeleton.find(bone);
      const glm::dquat local(q[s * 4 + 3], q[s * 4], q[s * 4 + 1], q[s * 4 + 2]);
      pose.bones[static_cast<std::size_t>(b)].rotation =
          glm::inverse(skeleton.bones[static_cast<std::size_t>(b)].rest_rotation) * local;
    };
    set("Head", head_q);
    set("Neck", neck_q);
    const auto posed = character::posedModelFromBone(skeleton, pose);
    const std::size_t h = static_cast<std::size_t>(*skeleton.find("Head"));
    const glm::dquat turned =
        glm::normalize(glm::quat_cast(glm::dmat3(posed[h]) * glm::inverse(glm::dmat3(rest[h]))));
    const glm::dquat want = glm::normalize(take.bones[0].rotations[s]);
    INFO("sample " << s);
    CHECK(std::abs(glm::dot(turned, want)) == Approx(1.0).margin(1e-6));
  }

  // The validator finds nothing the original did not already have.
  const std::set<std::string> before = problems(robot(), dir);
  const std::set<std::string> after = problems(dir / "robot.glb", dir);
  for (const std::string& p : after) {
    INFO(p);
    CHECK(before.count(p) == 1);
  }
}

TEST_CASE("a character's ARKit morph targets in every naming style follow the take's curves") {
  test::TempDir dir;
  exporter::writeGlb(styledCharacter(), {}, {}, dir / "styled.glb");
  const character::LoadedCharacter styled = character::loadCharacter(dir / "styled.glb");
  const rig::RigProfile rig = defaultRig();
  const rig::AutoBinding auto_bound =
      rig::autoBind(rig, styled.boneNames(), styled.morphNames(), styled.humanoid);
  CHECK(auto_bound.unbound_morphs == std::vector<std::string>{"Blink"});
  const auto targets =
      rig::bindCharacter(rig, styled.boneNames(), styled.morphNames(), {}, "rig", "styled");
  const exporter::TakeTracks take = test::syntheticTake("line_001", 26, 40, 20.0);
  const exporter::CharacterTake on_styled = exporter::evaluateTake(styled, targets, rig, take);
  writeBytes(dir / "out.glb", exporter::encodeCharacterGlb(styled, {on_styled}));
  std::string report;
  const int verdict = test::validateGltf(dir / "out.glb", report, dir);
  INFO(report);
  CHECK(verdict == 0);

  const ReadBack out = readBack(dir / "out.glb");
  const tinygltf::Animation* line = out.animation("line_001");
  REQUIRE(line != nullptr);
  // The one mesh node carries all seven targets per key: jawOpen (first, "blendShape1." style)
  // and JawOpen (last, on the teeth) follow JawOpen; the smile and brow styles follow theirs.
  const int mesh_node = out.node("styled");
  const std::vector<float> weights = out.channel(*line, mesh_node, "weights");
  REQUIRE(weights.size() == take.sampleCount() * 7);
  const auto live = exporter::liveLinkValues(take, {});
  const auto column = [](const char* name) {
    const auto& n = rig::arkitNames();
    return static_cast<std::size_t>(std::find(n.begin(), n.end(), name) - n.begin());
  };
  for (std::size_t s = 0; s < take.sampleCount(); ++s) {
    INFO("sample " << s);
    const float* w = &weights[s * 7];
    CHECK(w[0] == Approx(expectedJawOpen(take, s)).margin(1e-5));
    CHECK(w[6] == Approx(expectedJawOpen(take, s)).margin(1e-5));
    CHECK(w[1] == Approx(live[s][column("MouthSmileLeft")]).margin(1e-5));
    CHECK(w[2] == Approx(live[s][column("MouthSmileRight")]).margin(1e-5));
    CHECK(w[3] == Approx(live[s][column("BrowInnerUp")]).margin(1e-5));
    CHECK(w[4] == Approx(live[s][column("BrowOuterUpLeft")]).margin(1e-5));
    CHECK(w[5] == 0.0f);  // "Blink" binds to nothing
  }
  // The smile follows the left mouth corner up: it moves in this take.
  CHECK(weights[(take.sampleCount() - 1) * 7 + 1] > 0.3f);
  // The JawOpen morphs open the mouth, so the Jaw bone is not turned as well; the head is.
  CHECK(out.channel(*line, out.node("Jaw"), "rotation").empty());
  CHECK(out.channel(*line, out.node("mixamorig:Head"), "rotation").size() ==
        take.sampleCount() * 4);
  // Without morph targets the same bones take the jaw: the key is the take's jaw rotation.
  const rig::AutoBinding bones_only = rig::autoBind(rig, styled.boneNames(), {}, {});
  const auto jaw_target = std::find_if(bones_only.targets.begin(), bones_only.targets.end(),
                                       [](const auto& t) { return t.target == "Jaw"; });
  REQUIRE(jaw_target != bones_only.targets.end());
  CHECK(jaw_target->from == "jaw");
  const exporter::CharacterTake on_bones =
      exporter::evaluateTake(styled, bones_only.targets, rig, take);
  const auto jaw_channel =
      std::find_if(on_bones.bones.begin(), on_bones.bones.end(),
                   [&](const auto& b) { return b.bone == *styled.character.skeleton.find("Jaw"); });
  REQUIRE(jaw_channel != on_bones.bones.end());
  CHECK(
      std::abs(glm::dot(jaw_channel->rotations[13], glm::normalize(take.bones[1].rotations[13]))) ==
      Approx(1.0).margin(1e-6));

  // Blender: the take as an action with the shape keys animated, at 0.52 s (sample 13).
  int status = 0;
  std::string output;
  status =
      test::run("blender -b --factory-startup --python-exit-code 1 --python '" +
                    (test::sourceDir() / "tests" / "export" / "blender_shape_keys.py").string() +
                    "' -- '" + (dir / "out.glb").string() + "' 0.52",
                output, dir);
  INFO(output);
  REQUIRE(status == 0);
  const std::size_t at = output.find("RESULT ");
  REQUIRE(at != std::string::npos);
  const QJsonObject result = QJsonDocument::fromJson(QByteArray::fromStdString(output.substr(
                                                         at + 7, output.find('\n', at) - at - 7)))
                                 .object();
  bool found = false;
  const QJsonObject keys = result["keys"].toObject();
  for (auto it = keys.begin(); it != keys.end(); ++it) {
    const QJsonObject values = it.value().toObject();
    if (!it.key().startsWith("line_001") || !values.contains("blendShape1.jawOpen")) continue;
    found = true;
    CHECK(values["blendShape1.jawOpen"].toDouble() ==
          Approx(expectedJawOpen(take, 13)).margin(1e-3));
  }
  CHECK(found);
}

TEST_CASE("ilme export --character writes the takes onto a file or the ARKit default head") {
  test::TempDir dir;
  runtime::Animation a;
  a.bones = {{"neck", runtime::kRotation},
             {"jaw", runtime::kRotation},
             {"mouth_left", runtime::kTranslation}};
  runtime::Take t;
  t.name = "line_001";
  t.rotations.resize(3);
  t.translations.resize(3);
  for (int i = 0; i < 20; ++i) {
    t.times_ms.push_back(i * 40);
    t.rotations[0].push_back(glm::quat(quatFromEuler({10.0 * i / 19.0, 0, 0})));
    t.rotations[1].push_back(glm::quat(quatFromEuler({0, 20.0 * i / 19.0, 0})));
    t.translations[2].push_back(glm::vec3(0.0f, 0.004f * i / 19.0f, 0.0f));
  }
  a.takes.push_back(t);
  const std::string anim = (dir / "a.ilmeanim").string();
  REQUIRE(runtime::saveAnimation(a, anim).ok());
  const auto ilme = [&](const std::string& arguments, std::string& out) {
    return test::run(std::string("'") + ILME_BINARY + "' export '" + anim + "' " + arguments, out,
                     dir);
  };
  std::string out;
  CHECK(ilme("--character '" + robot().string() + "' -o '" + (dir / "robot.glb").string() + "'",
             out) == 0);
  INFO(out);
  CHECK(out.find("14 of the character's own animations kept") != std::string::npos);
  CHECK(readBack(dir / "robot.glb").model.animations.size() == 15);

  CHECK(ilme("--character default -o '" + (dir / "head.glb").string() + "'", out) == 0);
  std::string report;
  CHECK(test::validateGltf(dir / "head.glb", report, dir) == 0);
  INFO(report);
  const ReadBack head = readBack(dir / "head.glb");
  REQUIRE(head.model.meshes.size() == 1);
  REQUIRE(head.model.meshes[0].primitives[0].targets.size() == 52);
  const std::vector<float> weights =
      head.channel(head.model.animations.at(0), head.node("ilme_default_head"), "weights");
  REQUIRE(weights.size() == 20 * 52);
  // JawOpen follows the jaw: 20 degrees of 25 at the last key.
  const tinygltf::Value& names = head.model.meshes[0].extras.Get("targetNames");
  std::size_t jaw_open = 52;
  for (std::size_t i = 0; i < names.ArrayLen(); ++i) {
    if (names.Get(static_cast<int>(i)).Get<std::string>() == "JawOpen") jaw_open = i;
  }
  REQUIRE(jaw_open < 52);
  CHECK(weights[19 * 52 + jaw_open] == Approx(0.8).margin(1e-4));
  CHECK(weights[0 * 52 + jaw_open] == Approx(0.0).margin(1e-6));

  // Bad input: exit 1, the file named, nothing written.
  test::writeText(dir / "notes.glb", "not a model");
  CHECK(ilme("--character '" + (dir / "notes.glb").string() + "' -o '" +
                 (dir / "bad.glb").string() + "'",
             out) == 1);
  CHECK(out.find("notes.glb") != std::string::npos);
  const std::string rig_text = R"({"format": "ilme-rig-profile", "version": 2, "bones": [
      {"bone": "jaw", "source": "chin", "mode": "rotate", "axes": {"x": "+Y", "y": "-X"}}],
      "targets": [{"morph": "Smile", "source": "arkit:MouthSmileLeft"}]})";
  test::writeText(dir / "rig.json", rig_text);
  CHECK(ilme("--character '" + robot().string() + "' --rig '" + (dir / "rig.json").string() +
                 "' -o '" + (dir / "bad.glb").string() + "'",
             out) == 1);
  CHECK(out.find("'Smile'") != std::string::npos);
  CHECK(ilme("--character '" + robot().string() + "' -o '" + (dir / "bad.fbx").string() + "'",
             out) == 1);
  CHECK(!std::filesystem::exists(dir / "bad.glb"));
  CHECK(!std::filesystem::exists(dir / "bad.fbx"));
}

TEST_CASE("an animation file's own morph weights (format version 2) win over the estimated curve") {
  test::TempDir dir;
  runtime::Animation a;
  a.bones = {{"jaw", runtime::kRotation}};
  a.morphs = {"JawOpen"};
  runtime::Take t;
  t.name = "line_001";
  t.rotations.resize(1);
  t.translations.resize(1);
  t.morph_weights.resize(1);
  for (int i = 0; i < 10; ++i) {
    t.times_ms.push_back(i * 40);
    t.rotations[0].push_back(glm::quat(quatFromEuler({0, 20.0, 0})));  // estimates 0.8
    t.morph_weights[0].push_back(0.05f * static_cast<float>(i));
  }
  a.takes.push_back(t);
  const std::string anim = (dir / "m.ilmeanim").string();
  REQUIRE(runtime::saveAnimation(a, anim).ok());
  std::string out;
  REQUIRE(test::run(std::string("'") + ILME_BINARY + "' export '" + anim +
                        "' --character default -o '" + (dir / "head.glb").string() + "'",
                    out, dir) == 0);
  const ReadBack head = readBack(dir / "head.glb");
  const tinygltf::Value& names = head.model.meshes[0].extras.Get("targetNames");
  std::size_t jaw_open = 52;
  for (std::size_t i = 0; i < names.ArrayLen(); ++i) {
    if (names.Get(static_cast<int>(i)).Get<std::string>() == "JawOpen") jaw_open = i;
  }
  REQUIRE(jaw_open < 52);
  const std::vector<float> weights =
      head.channel(head.model.animations.at(0), head.node("ilme_default_head"), "weights");
  REQUIRE(weights.size() == 10 * 52);
  for (int i = 0; i < 10; ++i) CHECK(weights[i * 52 + jaw_open] == Approx(0.05 * i).margin(1e-6));
  // The plain glb export stays the bone-driven head (the morphs would open the jaw a second
  // time): no morph targets, the jaw's rotation channel.
  REQUIRE(test::run(std::string("'") + ILME_BINARY + "' export '" + anim + "' -o '" +
                        (dir / "plain.glb").string() + "'",
                    out, dir) == 0);
  const ReadBack plain = readBack(dir / "plain.glb");
  CHECK(plain.model.meshes[0].primitives[0].targets.empty());
  CHECK(plain.channel(plain.model.animations.at(0), plain.node("jaw"), "rotation").size() == 40);
}

TEST_CASE("the default head's 52 ARKit morph targets each move it and JawOpen opens the mouth") {
  const character::Character head = character::makeDefaultHead({36, true});
  CHECK(character::defaultHeadMorphNames() == rig::arkitNames());
  CHECK(head.morphNames().size() == 52);
  CHECK(head.validate().ok());
  // JawOpen matches the head's own jaw opened 25 degrees (LiveLinkOptions' full JawOpen).
  character::Pose pose;
  pose.bones.resize(head.skeleton.bones.size());
  pose.bones[static_cast<std::size_t>(*head.skeleton.find("jaw"))].rotation =
      quatFromEuler({0.0, 25.0, 0.0});
  for (std::size_t p = 0; p < head.parts.size(); ++p) {
    const auto posed = character::skinPositions(head, p, pose);
    const auto morphed = character::morphedPositions(head.parts[p], {{"JawOpen", 1.0f}});
    for (std::size_t i = 0; i < posed.size(); ++i) {
      CHECK(glm::length(posed[i] - morphed[i]) < 1e-6f);
    }
  }
  // Every shape moves some vertex by at least a millimetre.
  for (const std::string& name : rig::arkitNames()) {
    float most = 0.0f;
    for (const auto& part : head.parts) {
      for (const auto& m : part.morphs) {
        if (m.name != name) continue;
        for (const auto& d : m.position_deltas_m) most = std::max(most, glm::length(d));
      }
    }
    INFO(name);
    CHECK(most > 0.001f);
  }
}

namespace {

struct Bounds {
  glm::dvec3 lo{1e9}, hi{-1e9};
};
Bounds boundsOf(const character::Character& c) {
  Bounds b;
  for (const auto& part : c.parts) {
    for (const auto& v : part.vertices) {
      b.lo = glm::min(b.lo, glm::dvec3(v.position_m));
      b.hi = glm::max(b.hi, glm::dvec3(v.position_m));
    }
  }
  return b;
}

}  // namespace

TEST_CASE(
    "RobotExpressive as FBX and Collada (written by Blender) loads in metres, +Y up, and exports "
    "as glb") {
  test::TempDir dir;
  std::string output;
  const int status = test::run(
      "blender -b --factory-startup --python-exit-code 1 --python-expr \"import bpy, numpy; "
      "numpy.bool = bool; bpy.ops.wm.read_factory_settings(use_empty=True); "
      "bpy.ops.import_scene.gltf(filepath='" +
          robot().string() +
          "'); "
          "bpy.ops.export_scene.fbx(filepath='" +
          (dir / "robot.fbx").string() +
          "', add_leaf_bones=False); "
          "bpy.ops.wm.collada_export(filepath='" +
          (dir / "robot.dae").string() + "')\"",
      output, dir);
  INFO(output);
  REQUIRE(status == 0);
  const character::LoadedCharacter glb = character::loadCharacter(robot());
  const Bounds want = boundsOf(glb.character);
  const rig::RigProfile rig = defaultRig();
  for (const char* name : {"robot.fbx", "robot.dae"}) {
    INFO(name);
    const character::LoadedCharacter c = character::loadCharacter(dir / name);
    INFO(c.brief());
    for (const auto& n : c.notes) INFO(n);
    CHECK(c.skinned);
    CHECK(rig::conventionalBone(c.boneNames(), "head"));
    CHECK(rig::conventionalBone(c.boneNames(), "neck"));
    if (std::string(name) == "robot.fbx") {
      // The same size and place: metres, +Y up, facing +Z, within 2 % of the robot's 4.4 m
      // height (Blender's FBX writes its rest pose, the glb binds through inverse bind matrices).
      const Bounds got = boundsOf(c.character);
      for (int axis = 0; axis < 3; ++axis) {
        CHECK(got.lo[axis] == Approx(want.lo[axis]).margin(0.09));
        CHECK(got.hi[axis] == Approx(want.hi[axis]).margin(0.09));
      }
      const auto morphs = c.morphNames();
      CHECK(std::find(morphs.begin(), morphs.end(), "Surprised") != morphs.end());
    }
    const auto targets = rig::bindCharacter(rig, c.boneNames(), c.morphNames(), {}, "rig", name);
    const auto on = exporter::evaluateTake(c, targets, rig, test::syntheticTake("line_001"));
    writeBytes(dir / (std::string(name) + ".glb"), exporter::encodeCharacterGlb(c, {on}));
    std::string report;
    test::validateGltf(dir / (std::string(name) + ".glb"), report, dir);
    INFO(report);
    CHECK(report.find("errors 0 ") != std::string::npos);
  }
}

TEST_CASE("a rig's target that the character lacks is named, and so is a character nothing binds") {
  const character::LoadedCharacter robot_character = character::loadCharacter(robot());
  rig::RigProfile rig = defaultRig();
  rig::CharacterTarget smile;
  smile.kind = rig::TargetKind::morph;
  smile.target = "Smile";
  smile.terms = {{"arkit:MouthSmileLeft", 1.0}};
  rig.targets = {smile};
  CHECK_THROWS_WITH(
      rig::bindCharacter(rig, robot_character.boneNames(), robot_character.morphNames(), {},
                         "my_rig.json", "RobotExpressive.glb"),
      Catch::Contains("my_rig.json") && Catch::Contains("'Smile'") &&
          Catch::Contains("Angry, Surprised, Sad"));
  CHECK_THROWS_WITH(
      rig::bindCharacter(defaultRig(), {"Root", "Body"}, {"Blink"}, {}, "rig", "rock.glb"),
      Catch::Contains("rock.glb") && Catch::Contains("Root, Body") && Catch::Contains("Blink"));
}

TEST_CASE("a rig profile's version 2 targets survive a round trip and version 1 still loads") {
  const std::string v2 = R"({"format": "ilme-rig-profile", "version": 2, "name": "robot",
    "bones": [{"bone": "jaw", "source": "chin", "mode": "rotate", "axes": {"x": "+Y", "y": "-X"},
               "scale": [6, 18]}],
    "targets": [{"bone": "Head", "from": "jaw", "gain": 0.5},
                {"morph": "Surprised", "source": "arkit:JawOpen", "gain": 1.2, "dead_zone": 0.05},
                {"morph": "Sad", "source": [{"source": "-chin.y", "weight": 1}, {"source": "chin.x", "weight": 0.5}], "clamp": [0, 0.8]}]})";
  rig::RigProfile rig = rig::rigProfileFromJson(v2, "robot.json");
  REQUIRE(rig.targets.size() == 3);
  CHECK(rig.targets[0].kind == rig::TargetKind::bone);
  CHECK(rig.targets[0].from == "jaw");
  CHECK(rig.targets[1].dead_zone == 0.05);
  CHECK(rig.targets[2].terms.size() == 2);
  CHECK(rig.targets[2].clamp.max == 0.8);
  const rig::RigProfile again = rig::rigProfileFromJson(rig::rigProfileToJson(rig), "again");
  CHECK(again.targets.size() == 3);
  CHECK(again.targets[1].gain == 1.2);
  CHECK(again.targets[2].terms[1].source == "chin.x");
  CHECK(defaultRig().targets.empty());  // the shipped version 1 profile
  CHECK_THROWS_WITH(rig::rigProfileFromJson(
                        R"({"format": "ilme-rig-profile", "version": 2, "bones": [],
                            "targets": [{"morph": "Sad", "source": "arkit:Sadness"}]})",
                        "bad.json"),
                    Catch::Contains("bad.json") && Catch::Contains("arkit:Sadness"));
  CHECK_THROWS_WITH(rig::rigProfileFromJson(
                        R"({"format": "ilme-rig-profile", "version": 2, "bones": [],
                            "targets": [{"morph": "Sad", "source": "nose.y"}]})",
                        "bad.json"),
                    Catch::Contains("nose.y"));
}

TEST_CASE("marker sources with gain, dead zone and clamp shape a morph weight") {
  const character::LoadedCharacter robot_character = character::loadCharacter(robot());
  rig::RigProfile rig = defaultRig();
  // The take's left mouth corner moves 0..6 mm up; the default rig's scale y is 8 mm per unit.
  rig::CharacterTarget sad;
  sad.kind = rig::TargetKind::morph;
  sad.target = "Sad";
  sad.terms = {{"mouth_left.y", 1.0}};
  sad.gain = 2.0;
  sad.dead_zone = 0.1;
  sad.clamp = {0.0, 1.0};
  rig.targets = {sad};
  const exporter::TakeTracks take = test::syntheticTake("line_001");
  const exporter::CharacterTake on =
      exporter::evaluateTake(robot_character, rig.targets, rig, take);
  REQUIRE(on.morphs.size() == 1);
  for (std::size_t s = 0; s < take.sampleCount(); ++s) {
    const double stick_y = take.bones[2].translations_m[s].y / 0.008;
    const double v = 2.0 * stick_y;
    const double want = std::clamp(std::abs(v) <= 0.1 ? 0.0 : v - 0.1, 0.0, 1.0);
    CHECK(on.morphs[0].weights[s] == Approx(want).margin(1e-9));
  }
}

namespace {

// The cells of a CSV's header and of its last row.
std::pair<std::vector<std::string>, std::vector<std::string>> headerAndLastRow(
    const std::filesystem::path& path) {
  std::istringstream in(test::readText(path));
  std::string line, header, last;
  std::getline(in, header);
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  const auto split = [](const std::string& text) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream row(text);
    while (std::getline(row, cell, ',')) cells.push_back(cell);
    return cells;
  };
  return {split(header), split(last)};
}

double cell(const std::pair<std::vector<std::string>, std::vector<std::string>>& csv,
            const std::string& column) {
  const auto it = std::find(csv.first.begin(), csv.first.end(), column);
  REQUIRE(it != csv.first.end());
  return std::stod(csv.second.at(static_cast<std::size_t>(it - csv.first.begin())));
}

}  // namespace

TEST_CASE("the Live Link and channel CSVs onto a character follow its bindings") {
  test::TempDir dir;
  runtime::Animation a;
  a.bones = {{"neck", runtime::kRotation}, {"jaw", runtime::kRotation}};
  runtime::Take t;
  t.name = "line_001";
  t.start_ms = 1000;
  t.rotations.resize(2);
  t.translations.resize(2);
  for (int i = 0; i < 20; ++i) {
    t.times_ms.push_back(i * 40);
    t.rotations[0].push_back(glm::quat(quatFromEuler({10.0 * i / 19.0, 0, 0})));
    t.rotations[1].push_back(glm::quat(quatFromEuler({0, 20.0 * i / 19.0, 0})));  // JawOpen 0.8
  }
  a.takes.push_back(t);
  const std::string anim = (dir / "a.ilmeanim").string();
  REQUIRE(runtime::saveAnimation(a, anim).ok());
  // The animator halves JawOpen on the ARKit default head.
  test::writeText(dir / "rig.json", R"({"format": "ilme-rig-profile", "version": 2, "bones": [
      {"bone": "jaw", "source": "chin", "mode": "rotate", "axes": {"x": "+Y", "y": "-X"}}],
      "targets": [{"morph": "JawOpen", "source": "arkit:JawOpen", "gain": 0.5},
                  {"bone": "neck", "from": "head"}]})");
  const auto ilme = [&](const std::string& arguments, std::string& out) {
    return test::run(std::string("'") + ILME_BINARY + "' export '" + anim + "' " + arguments, out,
                     dir);
  };
  std::string out;
  REQUIRE(ilme("--format livelink -o '" + (dir / "plain.csv").string() + "'", out) == 0);
  REQUIRE(ilme("--format livelink --character default --rig '" + (dir / "rig.json").string() +
                   "' -o '" + (dir / "bound.csv").string() + "'",
               out) == 0);
  INFO(out);
  const auto plain = headerAndLastRow(dir / "plain.csv");
  const auto bound = headerAndLastRow(dir / "bound.csv");
  CHECK(cell(plain, "JawOpen") == Approx(0.8).margin(1e-4));
  CHECK(cell(bound, "JawOpen") == Approx(0.4).margin(1e-4));  // the binding's gain
  CHECK(cell(bound, "MouthClose") == Approx(cell(plain, "MouthClose")).margin(1e-9));
  CHECK(bound.second.at(0) == plain.second.at(0));  // the same timecode

  REQUIRE(ilme("--format csv --character default --rig '" + (dir / "rig.json").string() + "' -o '" +
                   (dir / "channels.csv").string() + "'",
               out) == 0);
  const auto channels = headerAndLastRow(dir / "channels.csv");
  CHECK(cell(channels, "JawOpen.weight") == Approx(0.4).margin(1e-4));
  CHECK(std::find(channels.first.begin(), channels.first.end(), "neck.qw") != channels.first.end());
  // Two takes for one Live Link file: refused, nothing written.
  a.takes.push_back(t);
  a.takes.back().name = "line_002";
  REQUIRE(runtime::saveAnimation(a, anim).ok());
  CHECK(ilme("--format livelink --character default -o '" + (dir / "two.csv").string() + "'",
             out) == 1);
  CHECK(out.find("--take") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "two.csv"));
}

TEST_CASE("takes onto a real VRM avatar drive its humanoid head and neck and keep its VRM data") {
  test::TempDir dir;
  const std::filesystem::path vrm = test::testData() / "characters" / "cryptovoxels.vrm";
  const character::LoadedCharacter avatar = character::loadCharacter(vrm);
  const rig::RigProfile rig = defaultRig();
  const auto targets = rig::bindCharacter(rig, avatar.boneNames(), avatar.morphNames(),
                                          avatar.humanoid, "rig", "cryptovoxels.vrm");
  std::set<std::string> driven;
  for (const rig::CharacterTarget& t : targets) driven.insert(t.target);
  CHECK(driven == std::set<std::string>{"Head", "Neck"});
  const exporter::TakeTracks take = test::syntheticTake("line_001");
  const exporter::CharacterTake on = exporter::evaluateTake(avatar, targets, rig, take);
  writeBytes(dir / "avatar.glb", exporter::encodeCharacterGlb(avatar, {on}));
  const ReadBack out = readBack(dir / "avatar.glb");
  const ReadBack in = readBack(vrm);
  CHECK(out.model.extensions.count("VRM") == 1);  // the humanoid and meta kept
  CHECK(out.model.nodes.size() == in.model.nodes.size());
  REQUIRE(out.model.animations.size() == 1);
  const std::vector<float> head_q =
      out.channel(out.model.animations[0], out.node("Head"), "rotation");
  const std::vector<float> neck_q =
      out.channel(out.model.animations[0], out.node("Neck"), "rotation");
  REQUIRE(head_q.size() == 4 * take.sampleCount());
  REQUIRE(neck_q.size() == 4 * take.sampleCount());
  // Posed by the written keys, the head turns in the head frame as the take's neck says, though
  // the file faces -Z (VRM 0.x): the half turn is undone, not mirrored.
  const auto& skeleton = avatar.character.skeleton;
  const auto rest = skeleton.restModelFromBone();
  for (std::size_t s : {0u, 6u, 13u, 19u}) {
    character::Pose pose;
    pose.bones.resize(skeleton.bones.size());
    const auto set = [&](const std::string& bone, const std::vector<float>& q) {
      const int b = *skeleton.find(bone);
      const glm::dquat local(q[s * 4 + 3], q[s * 4], q[s * 4 + 1], q[s * 4 + 2]);
      pose.bones[static_cast<std::size_t>(b)].rotation =
          glm::inverse(avatar.file_rest[static_cast<std::size_t>(b)].rotation) * local;
    };
    set("Head", head_q);
    set("Neck", neck_q);
    const auto posed = character::posedModelFromBone(skeleton, pose);
    const std::size_t h = static_cast<std::size_t>(*skeleton.find("Head"));
    const glm::dquat turned =
        glm::normalize(glm::quat_cast(glm::dmat3(posed[h]) * glm::inverse(glm::dmat3(rest[h]))));
    const glm::dquat want = glm::normalize(take.bones[0].rotations[s]);
    INFO("sample " << s);
    CHECK(std::abs(glm::dot(turned, want)) == Approx(1.0).margin(1e-6));
  }
  const std::set<std::string> before = problems(vrm, dir);
  for (const std::string& p : problems(dir / "avatar.glb", dir)) {
    INFO(p);
    CHECK(before.count(p) == 1);
  }
}
