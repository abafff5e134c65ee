// glTF models whose indices point past their lists (found by fuzz/fuzz_character.cpp): refused
// with the file and the first bad index named, never an internal error.
#include <catch2/catch.hpp>
#include <fstream>

#include "ilme/character/import.hpp"
#include "ilme/model/status.hpp"
#include "test_support.hpp"

using namespace ilme;
namespace fs = std::filesystem;

namespace {

// A one-triangle mesh with a morph target (fuzz/corpus/character/morph_triangle.gltf) with
// `from` replaced by `to` in its JSON.
std::string triangle(const std::string& from = "", const std::string& to = "") {
  std::string text = R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
 "nodes": [{"name": "Head", "mesh": 0}],
 "meshes": [{"name": "face", "primitives": [{"attributes": {"POSITION": 0},
   "targets": [{"POSITION": 1}]}], "weights": [0], "extras": {"targetNames": ["jawOpen"]}}],
 "buffers": [{"byteLength": 72, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAAM3MzL0AAAAA"}],
 "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                 {"buffer": 0, "byteOffset": 36, "byteLength": 36}],
 "accessors": [
   {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]},
   {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,-0.1,0], "max": [0,0,0]}]})";
  if (!from.empty()) {
    const std::size_t at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
  }
  return text;
}

fs::path write(const test::TempDir& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir / name, std::ios::binary) << text;
  return dir / name;
}

}  // namespace

TEST_CASE("the fuzzer's model with a position accessor past the list is refused by name") {
  test::TempDir dir;
  const fs::path bad = dir / "found.gltf";
  fs::copy_file(fs::path(ILME_SOURCE_DIR) /
                    "fuzz/regressions/character/"
                    "position-accessor-out-of-range.gltf",
                bad);
  CHECK_THROWS_WITH(character::loadCharacter(bad),
                    Catch::Contains("found.gltf") &&
                        Catch::Contains("mesh 0 attribute POSITION names accessor 5") &&
                        Catch::Contains("the model has 2"));
}

TEST_CASE("a model naming a node, accessor, view or buffer it lacks is refused, not crashed") {
  test::TempDir dir;
  // The intact model loads: the check refuses only what is damaged.
  const auto fine = character::loadCharacter(write(dir, "fine.gltf", triangle()));
  CHECK(fine.morphNames() == std::vector<std::string>{"jawOpen"});
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"\"POSITION\": 1}", "accessor 7"},
      {"\"bufferView\": 1,", "buffer view 9"},
      {"\"buffer\": 0, \"byteOffset\": 36", "buffer 4"},
      {"\"mesh\": 0", "mesh 3"},
      {"\"nodes\": [0]", "node 2"},
  };
  const std::vector<std::string> replacements = {"\"POSITION\": 7}", "\"bufferView\": 9,",
                                                 "\"buffer\": 4, \"byteOffset\": 36", "\"mesh\": 3",
                                                 "\"nodes\": [2]"};
  for (std::size_t i = 0; i < cases.size(); ++i) {
    INFO(cases[i].first);
    const fs::path file =
        write(dir, "bad" + std::to_string(i) + ".gltf", triangle(cases[i].first, replacements[i]));
    CHECK_THROWS_AS(character::loadCharacter(file), InputError);
    CHECK_THROWS_WITH(character::loadCharacter(file), Catch::Contains(file.filename().string()) &&
                                                          Catch::Contains(cases[i].second));
  }
}

TEST_CASE("the fuzzer's model with an accessor of an undefined component type is refused") {
  // The size of an unknown component type is -1: as an offset it overflowed the pointer
  // (undefined behaviour the sanitized build aborts on). Now the accessor is refused.
  test::TempDir dir;
  const fs::path bad = dir / "found.glb";
  fs::copy_file(fs::path(ILME_SOURCE_DIR) / "fuzz/regressions/character/unknown-component-type.glb",
                bad);
  CHECK_THROWS_AS(character::loadCharacter(bad), InputError);
  CHECK_THROWS_WITH(character::loadCharacter(bad), Catch::Contains("component type"));
  // The same damage by hand: componentType 5127 is not one of glTF's.
  const fs::path file = write(dir, "type.gltf",
                              triangle("\"componentType\": 5126, \"count\": 3, \"type\": \"VEC3\", "
                                       "\"min\": [0,-0.1,0]",
                                       "\"componentType\": 5127, \"count\": 3, \"type\": \"VEC3\", "
                                       "\"min\": [0,-0.1,0]"));
  CHECK_THROWS_WITH(character::loadCharacter(file),
                    Catch::Contains("accessor 1 has component type 5127"));
}
