// `ilme export` end to end on animation files written by the runtime.
#include <catch2/catch.hpp>
#include <cstring>

#include "export_support.hpp"
#include "ilme/runtime/animation.hpp"

using namespace ilme;

namespace {

runtime::Animation twoTakes() {
  runtime::Animation a;
  a.bones = {{"neck", runtime::kRotation},
             {"jaw", runtime::kRotation},
             {"mouth_left", runtime::kTranslation}};
  for (const char* name : {"line_001", "line_002"}) {
    runtime::Take t;
    t.name = name;
    t.start_ms = 1000;
    t.rotations.resize(3);
    t.translations.resize(3);
    for (int i = 0; i < 20; ++i) {
      t.times_ms.push_back(i * 40);
      t.rotations[0].push_back(glm::quat(1, 0, 0, 0));
      t.rotations[1].push_back(glm::quat(quatFromEuler({0, 15.0 * i / 19.0, 0})));
      t.translations[2].push_back(glm::vec3(0.0f, 0.004f * i / 19.0f, 0.0f));
    }
    a.takes.push_back(t);
  }
  return a;
}

std::string ilmeCommand(const std::string& arguments) {
  return std::string("'") + ILME_BINARY + "' " + arguments;
}

}  // namespace

TEST_CASE("ilme export writes every format from an animation file") {
  test::TempDir dir;
  REQUIRE(runtime::saveAnimation(twoTakes(), (dir / "a.ilmeanim").string()).ok());
  std::string out;
  for (const char* format : {"glb", "bvh", "csv", "livelink"}) {
    const std::string file = (dir / (std::string("out.") + format)).string();
    INFO(format);
    CHECK(test::run(ilmeCommand("export '" + (dir / "a.ilmeanim").string() + "' --format " +
                                format + " --take line_002 -o '" + file + "'"),
                    out, dir) == 0);
    INFO(out);
    CHECK(out.find("1 take, 20 samples") != std::string::npos);
    CHECK(std::filesystem::exists(file));
  }
  CHECK(test::run(ilmeCommand("export '" + (dir / "a.ilmeanim").string() +
                              "' --format glb --all -o '" + (dir / "all.glb").string() + "'"),
                  out, dir) == 0);
  std::string report;
  CHECK(test::validateGltf(dir / "all.glb", report, dir) == 0);
}

TEST_CASE("ilme export refuses bad animation files and unknown takes with exit 1 and no output") {
  test::TempDir dir;
  const std::filesystem::path good = dir / "a.ilmeanim";
  REQUIRE(runtime::saveAnimation(twoTakes(), good.string()).ok());
  std::string bytes = test::readText(good);
  // Another version: bytes 8..11 hold the format version.
  std::string other = bytes;
  const std::uint32_t version = 7;
  std::memcpy(other.data() + 8, &version, 4);
  test::writeText(dir / "v7.ilmeanim", other);
  test::writeText(dir / "cut.ilmeanim", bytes.substr(0, bytes.size() / 2));
  std::string out;
  const auto run_export = [&](const std::string& input, const std::string& extra) {
    return test::run(ilmeCommand("export '" + (dir / input).string() + "' --format glb -o '" +
                                 (dir / "out.glb").string() + "' " + extra),
                     out, dir);
  };
  CHECK(run_export("v7.ilmeanim", "--all") == 1);
  CHECK(out.find("v7.ilmeanim") != std::string::npos);
  CHECK(run_export("cut.ilmeanim", "--all") == 1);
  CHECK(out.find("cut.ilmeanim") != std::string::npos);
  CHECK(run_export("a.ilmeanim", "--take line_999") == 1);
  CHECK(out.find("line_001, line_002") != std::string::npos);
  CHECK(run_export("a.ilmeanim", "") == 1);  // two takes and neither --take nor --all
  CHECK(run_export("a.ilmeanim", "--format avi") == 2);
  CHECK_FALSE(std::filesystem::exists(dir / "out.glb"));
}
