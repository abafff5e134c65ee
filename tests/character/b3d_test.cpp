#include "ilme/character/b3d.hpp"

#include <catch2/catch.hpp>
#include <cstring>
#include <map>

#include "ilme/character/default_head.hpp"
#include "test_support.hpp"

using namespace ilme::character;

namespace {

// A minimal, independent reader of the chunks the writer emits (the B3D layout: tag, length,
// body), collecting what the checks below need.
struct B3dSummary {
  std::vector<std::string> node_names;           // in file order
  std::map<std::string, std::string> parent_of;  // node -> parent node
  std::int32_t vertex_count = 0;
  std::vector<std::vector<std::int32_t>> tris;  // per TRIS chunk, the vertex ids
  std::vector<std::int32_t> tris_brush;
  std::map<std::int32_t, float> weight_sum;  // vertex -> sum of its BONE weights
  std::vector<std::string> brushes;
};

class Reader {
 public:
  explicit Reader(const std::vector<std::uint8_t>& bytes) : b_(bytes) {}
  std::int32_t i32() {
    std::int32_t v;
    std::memcpy(&v, &b_.at(pos_ + 3) - 3, 4);
    pos_ += 4;
    return v;
  }
  float f32() {
    float v;
    std::memcpy(&v, &b_.at(pos_ + 3) - 3, 4);
    pos_ += 4;
    return v;
  }
  std::string str() {
    std::string s;
    while (b_.at(pos_) != 0) s.push_back(static_cast<char>(b_[pos_++]));
    ++pos_;
    return s;
  }
  std::string tag() {
    std::string t(b_.begin() + pos_, b_.begin() + pos_ + 4);
    pos_ += 4;
    return t;
  }
  std::size_t pos() const { return pos_; }

  void chunk(B3dSummary& out, const std::string& parent) {
    const std::string t = tag();
    const std::size_t end = pos_ + 4 + static_cast<std::size_t>(i32());
    REQUIRE(end <= b_.size());
    if (t == "BB3D") {
      CHECK(i32() == 1);
      while (pos_ < end) chunk(out, parent);
    } else if (t == "BRUS") {
      CHECK(i32() == 0);
      while (pos_ < end) {
        out.brushes.push_back(str());
        for (int i = 0; i < 5; ++i) f32();
        i32();
        i32();
      }
    } else if (t == "NODE") {
      const std::string name = str();
      out.node_names.push_back(name);
      out.parent_of[name] = parent;
      for (int i = 0; i < 10; ++i) f32();
      while (pos_ < end) chunk(out, name);
    } else if (t == "MESH") {
      i32();
      while (pos_ < end) chunk(out, parent);
    } else if (t == "VRTS") {
      CHECK(i32() == 1);
      CHECK(i32() == 0);
      CHECK(i32() == 0);
      out.vertex_count = static_cast<std::int32_t>((end - pos_) / 24);
      pos_ = end;
    } else if (t == "TRIS") {
      out.tris_brush.push_back(i32());
      out.tris.emplace_back();
      while (pos_ < end) out.tris.back().push_back(i32());
    } else if (t == "BONE") {
      while (pos_ < end) {
        const std::int32_t v = i32();
        out.weight_sum[v] += f32();
      }
    } else {
      FAIL("unexpected chunk " << t);
    }
    REQUIRE(pos_ == end);
  }

 private:
  const std::vector<std::uint8_t>& b_;
  std::size_t pos_ = 0;
};

}  // namespace

TEST_CASE("the b3d file holds the default head's skeleton, triangles and complete weights") {
  const Character head = makeDefaultHead();
  const std::vector<std::uint8_t> bytes = encodeB3d(head);
  B3dSummary summary;
  Reader reader(bytes);
  reader.chunk(summary, "");
  CHECK(reader.pos() == bytes.size());

  REQUIRE(summary.node_names.size() == head.skeleton.bones.size() + 1);
  CHECK(summary.node_names[0] == head.name);
  for (const Bone& bone : head.skeleton.bones) {
    const std::string parent = bone.parent < 0 ? head.name : head.skeleton.bones[bone.parent].name;
    CHECK(summary.parent_of.at(bone.name) == parent);
  }
  CHECK(summary.vertex_count == static_cast<std::int32_t>(head.vertexCount()));
  REQUIRE(summary.tris.size() == head.parts.size());
  std::size_t triangles = 0;
  for (std::size_t p = 0; p < head.parts.size(); ++p) {
    triangles += summary.tris[p].size() / 3;
    CHECK(summary.tris_brush[p] == head.parts[p].material);
    for (std::int32_t v : summary.tris[p]) REQUIRE(v < summary.vertex_count);
  }
  CHECK(triangles == head.triangleCount());
  // Every vertex is bound, with weights summing to 1.
  CHECK(summary.weight_sum.size() == head.vertexCount());
  for (const auto& [vertex, sum] : summary.weight_sum) REQUIRE(sum == Approx(1.0f).margin(1e-5));
  CHECK(summary.brushes.size() == head.materials.size());
}

TEST_CASE("the b3d writer mirrors z into the left-handed frame and reverses the winding") {
  const Character head = makeDefaultHead();
  const std::vector<std::uint8_t> bytes = encodeB3d(head);
  // The first vertex of VRTS is the first vertex of the first part.
  const std::string marker = "VRTS";
  const auto at = std::search(bytes.begin(), bytes.end(), marker.begin(), marker.end());
  REQUIRE(at != bytes.end());
  float xyz[3];
  std::memcpy(xyz, &*(at + 8 + 12), 12);
  const glm::vec3 p = head.parts[0].vertices[0].position_m;
  CHECK(xyz[0] == p.x);
  CHECK(xyz[1] == p.y);
  CHECK(xyz[2] == -p.z);
  const std::string tris = "TRIS";
  const auto t = std::search(bytes.begin(), bytes.end(), tris.begin(), tris.end());
  std::int32_t ids[3];
  std::memcpy(ids, &*(t + 12), 12);
  const auto& first = head.parts[0].triangles[0];
  CHECK(ids[0] == static_cast<std::int32_t>(first[0]));
  CHECK(ids[1] == static_cast<std::int32_t>(first[2]));
  CHECK(ids[2] == static_cast<std::int32_t>(first[1]));
}

TEST_CASE("writing a b3d file is atomic and leaves the file whole") {
  ilme::test::TempDir dir;
  const Character head = makeDefaultHead();
  writeB3d(head, dir / "head.b3d");
  const std::string text = ilme::test::readText(dir / "head.b3d");
  CHECK(text.size() == encodeB3d(head).size());
  CHECK(text.substr(0, 4) == "BB3D");
  CHECK_THROWS_AS(writeB3d(head, dir / "no-such-dir" / "head.b3d"), ilme::InputError);
}

TEST_CASE("the build generates the default head's b3d from the code into its assets folder") {
  const auto path = ilme::test::assets() / "models" / "default_head.b3d";
  REQUIRE(std::filesystem::exists(path));
  const std::string text = ilme::test::readText(path);
  const std::vector<std::uint8_t> expected = encodeB3d(makeDefaultHead());
  CHECK(text == std::string(expected.begin(), expected.end()));
}
