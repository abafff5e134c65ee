#include "ilme/character/b3d.hpp"

#include <bit>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>

#include "ilme/character/left_handed.hpp"
#include "ilme/model/atomic_file.hpp"

namespace ilme::character {

namespace {

static_assert(std::endian::native == std::endian::little, "the B3D writer assumes little endian");

class ChunkWriter {
 public:
  // Writes a chunk: its tag, a length patched in when `body` returns, and the body.
  void chunk(const char (&tag)[5], const std::function<void()>& body) {
    bytes_.insert(bytes_.end(), tag, tag + 4);
    const std::size_t length_at = bytes_.size();
    i32(0);
    body();
    const auto length = static_cast<std::int32_t>(bytes_.size() - length_at - 4);
    std::memcpy(bytes_.data() + length_at, &length, 4);
  }
  void i32(std::int32_t value) { raw(&value, 4); }
  void f32(float value) { raw(&value, 4); }
  void f32(double value) { f32(static_cast<float>(value)); }
  void str(const std::string& value) {
    bytes_.insert(bytes_.end(), value.begin(), value.end());
    bytes_.push_back(0);
  }
  std::vector<std::uint8_t> take() { return std::move(bytes_); }

 private:
  void raw(const void* data, std::size_t size) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + size);
  }
  std::vector<std::uint8_t> bytes_;
};

}  // namespace

std::vector<std::uint8_t> encodeB3d(const Character& character) {
  if (const Status status = character.validate(); !status) {
    throw std::invalid_argument("encodeB3d: " + status.message());
  }
  const Skeleton& skeleton = character.skeleton;
  // Every part's vertices follow one another in VRTS; part p starts at first_vertex[p].
  std::vector<std::int32_t> first_vertex;
  std::int32_t vertex_total = 0;
  for (const Part& part : character.parts) {
    first_vertex.push_back(vertex_total);
    vertex_total += static_cast<std::int32_t>(part.vertices.size());
  }
  // Per bone, its (global vertex, weight) pairs.
  std::vector<std::vector<std::pair<std::int32_t, float>>> bone_weights(skeleton.bones.size());
  for (std::size_t p = 0; p < character.parts.size(); ++p) {
    const Part& part = character.parts[p];
    for (std::size_t v = 0; v < part.vertices.size(); ++v) {
      for (int k = 0; k < 4; ++k) {
        const float weight = part.vertices[v].weights[k];
        if (weight <= 0.0f) continue;
        bone_weights[part.vertices[v].joints[k]].push_back(
            {first_vertex[p] + static_cast<std::int32_t>(v), weight});
      }
    }
  }

  ChunkWriter out;
  const std::function<void(std::size_t)> bone_node = [&](std::size_t b) {
    const Bone& bone = skeleton.bones[b];
    out.chunk("NODE", [&] {
      out.str(bone.name);
      const glm::dvec3 t = leftHandedFromHead(bone.rest_translation_m);
      const glm::dquat r = leftHandedFromHead(bone.rest_rotation);
      for (double c : {t.x, t.y, t.z, 1.0, 1.0, 1.0, r.w, r.x, r.y, r.z}) out.f32(c);
      out.chunk("BONE", [&] {
        for (const auto& [vertex, weight] : bone_weights[b]) {
          out.i32(vertex);
          out.f32(weight);
        }
      });
      for (std::size_t c = 0; c < skeleton.bones.size(); ++c) {
        if (skeleton.bones[c].parent == static_cast<int>(b)) bone_node(c);
      }
    });
  };

  out.chunk("BB3D", [&] {
    out.i32(1);
    out.chunk("BRUS", [&] {
      out.i32(0);  // no textures
      for (const Material& material : character.materials) {
        out.str(material.name);
        for (int c = 0; c < 4; ++c) out.f32(material.base_color[c]);
        out.f32(0.0);  // shininess
        out.i32(1);    // blend: alpha
        out.i32(0);    // fx: none
      }
    });
    out.chunk("NODE", [&] {
      out.str(character.name);
      for (double c : {0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0}) out.f32(c);
      out.chunk("MESH", [&] {
        out.i32(-1);  // the mesh's own brush: none, each TRIS names its own
        out.chunk("VRTS", [&] {
          out.i32(1);  // normals present, no colours
          out.i32(0);  // no texture coordinates
          out.i32(0);
          for (const Part& part : character.parts) {
            for (const Vertex& v : part.vertices) {
              const glm::vec3 p = leftHandedFromHead(v.position_m);
              const glm::vec3 n = leftHandedFromHead(v.normal);
              for (float c : {p.x, p.y, p.z, n.x, n.y, n.z}) out.f32(c);
            }
          }
        });
        for (std::size_t p = 0; p < character.parts.size(); ++p) {
          const Part& part = character.parts[p];
          out.chunk("TRIS", [&] {
            out.i32(part.material);
            // Reversed: Irrlicht's front faces are clockwise (left_handed.hpp).
            for (const auto& triangle : part.triangles) {
              for (int k : {0, 2, 1}) {
                out.i32(first_vertex[p] + static_cast<std::int32_t>(triangle[k]));
              }
            }
          });
        }
      });
      for (std::size_t b = 0; b < skeleton.bones.size(); ++b) {
        if (skeleton.bones[b].parent < 0) bone_node(b);
      }
    });
  });
  return out.take();
}

void writeB3d(const Character& character, const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = encodeB3d(character);
  writeFileAtomically(
      path,
      [&bytes](std::ostream& out) {
        out.write(reinterpret_cast<const char*>(bytes.data()),
                  static_cast<std::streamsize>(bytes.size()));
      },
      true);
}

}  // namespace ilme::character
