#include "ilme/export/gltf.hpp"

#include <QByteArray>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QString>
#include <algorithm>
#include <cstring>

#include "gltf_accessors.hpp"
#include "ilme/model/atomic_file.hpp"

namespace ilme::exporter {

namespace {

constexpr int kFloat = 5126, kUnsignedByte = 5121, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

QJsonArray jsonArray(std::initializer_list<double> values) {
  QJsonArray out;
  for (double v : values) out.append(v);
  return out;
}

// The binary chunk and the JSON objects that describe slices of it.
class GltfBuilder {
 public:
  QJsonArray buffer_views, accessors;

  // Appends `size` bytes as a new buffer view (4-byte aligned); returns its index.
  int view(const void* data, std::size_t size, int target = 0) {
    while (bin_.size() % 4 != 0) bin_.push_back(0);
    QJsonObject v;
    v["buffer"] = 0;
    v["byteOffset"] = static_cast<qint64>(bin_.size());
    v["byteLength"] = static_cast<qint64>(size);
    if (target != 0) v["target"] = target;
    const auto* p = static_cast<const std::uint8_t*>(data);
    bin_.insert(bin_.end(), p, p + size);
    buffer_views.append(v);
    return static_cast<int>(buffer_views.size() - 1);
  }

  // A float accessor of `count` elements of `components` floats; with min/max when asked.
  int floats(const std::vector<float>& data, int components, const char* type, int target,
             bool bounds) {
    const int v = view(data.data(), data.size() * sizeof(float), target);
    QJsonObject a;
    a["bufferView"] = v;
    a["componentType"] = kFloat;
    a["count"] = static_cast<qint64>(data.size() / components);
    a["type"] = type;
    if (bounds) setAccessorBounds(a, data, components);
    accessors.append(a);
    return static_cast<int>(accessors.size() - 1);
  }

  int integers(const void* data, std::size_t bytes, std::size_t count, int component_type,
               const char* type, int target) {
    const int v = view(data, bytes, target);
    QJsonObject a;
    a["bufferView"] = v;
    a["componentType"] = component_type;
    a["count"] = static_cast<qint64>(count);
    a["type"] = type;
    accessors.append(a);
    return static_cast<int>(accessors.size() - 1);
  }

  std::vector<std::uint8_t>& bin() { return bin_; }

 private:
  std::vector<std::uint8_t> bin_;
};

void appendChunk(std::vector<std::uint8_t>& out, std::uint32_t type, std::vector<std::uint8_t> data,
                 std::uint8_t pad) {
  while (data.size() % 4 != 0) data.push_back(pad);
  const auto length = static_cast<std::uint32_t>(data.size());
  const std::size_t at = out.size();
  out.resize(at + 8);
  std::memcpy(out.data() + at, &length, 4);
  std::memcpy(out.data() + at + 4, &type, 4);
  out.insert(out.end(), data.begin(), data.end());
}

glm::dquat canonical(glm::dquat q) {
  q = glm::normalize(q);
  return q;
}

}  // namespace

std::string GltfSummary::brief() const {
  return std::to_string(nodes) + " nodes, " + std::to_string(triangles) + " triangles, " +
         std::to_string(animations) + " animations, " + std::to_string(channels) + " channels, " +
         std::to_string(keyframes) + " keyframes, " + std::to_string(bytes) + " bytes";
}

std::vector<std::uint8_t> encodeGlb(const character::Character& character,
                                    const std::vector<TakeTracks>& takes,
                                    const GltfOptions& options, GltfSummary* summary_out) {
  const character::Skeleton& skeleton = character.skeleton;
  for (const TakeTracks& take : takes) requireCompatible(character, take, "glTF export");
  GltfSummary summary;
  GltfBuilder b;
  const int bone_count = static_cast<int>(skeleton.bones.size());

  // Nodes: bones first (node index = bone index), then the mesh node.
  QJsonArray nodes;
  for (int i = 0; i < bone_count; ++i) {
    const character::Bone& bone = skeleton.bones[i];
    QJsonObject node;
    node["name"] = QString::fromStdString(bone.name);
    const glm::dvec3& t = bone.rest_translation_m;
    if (t != glm::dvec3(0.0)) node["translation"] = jsonArray({t.x, t.y, t.z});
    const glm::dquat r = canonical(bone.rest_rotation);
    if (r != glm::dquat(1.0, 0.0, 0.0, 0.0)) node["rotation"] = jsonArray({r.x, r.y, r.z, r.w});
    QJsonArray children;
    for (int c = 0; c < bone_count; ++c) {
      if (skeleton.bones[c].parent == i) children.append(c);
    }
    if (!children.isEmpty()) node["children"] = children;
    nodes.append(node);
  }
  QJsonArray roots;
  QJsonObject gltf;
  if (!options.skeleton_only) {
    QJsonArray materials, images, textures;
    std::vector<bool> textured(character.materials.size(), false);
    for (std::size_t mi = 0; mi < character.materials.size(); ++mi) {
      const character::Material& m = character.materials[mi];
      QJsonObject pbr;
      pbr["baseColorFactor"] =
          jsonArray({m.base_color.r, m.base_color.g, m.base_color.b, m.base_color.a});
      pbr["metallicFactor"] = 0.0;
      pbr["roughnessFactor"] = m.roughness;
      if (!m.base_color_bytes.empty() &&
          (m.base_color_mime == "image/png" || m.base_color_mime == "image/jpeg")) {
        QJsonObject image;
        image["bufferView"] = b.view(m.base_color_bytes.data(), m.base_color_bytes.size());
        image["mimeType"] = QString::fromStdString(m.base_color_mime);
        images.append(image);
        textures.append(QJsonObject{{"source", static_cast<int>(images.size() - 1)}});
        pbr["baseColorTexture"] = QJsonObject{{"index", static_cast<int>(textures.size() - 1)}};
        textured[mi] = true;
      }
      QJsonObject material;
      material["name"] = QString::fromStdString(m.name);
      material["pbrMetallicRoughness"] = pbr;
      materials.append(material);
    }
    QJsonArray primitives;
    const std::vector<std::string> morph_names = character.morphNames();
    for (const character::Part& part : character.parts) {
      std::vector<float> positions, normals, weights;
      std::vector<std::uint8_t> joints;
      for (const character::Vertex& v : part.vertices) {
        positions.insert(positions.end(), {v.position_m.x, v.position_m.y, v.position_m.z});
        const glm::vec3 n = glm::normalize(v.normal);
        normals.insert(normals.end(), {n.x, n.y, n.z});
        for (int k = 0; k < 4; ++k) {
          // Unused slots: joint 0 with weight 0, as the spec asks.
          const bool used = v.weights[k] > 0.0f;
          joints.push_back(used ? static_cast<std::uint8_t>(v.joints[k]) : 0);
          weights.push_back(used ? v.weights[k] : 0.0f);
        }
      }
      std::vector<std::uint32_t> indices;
      for (const auto& t : part.triangles) indices.insert(indices.end(), t.begin(), t.end());
      QJsonObject attributes;
      attributes["POSITION"] = b.floats(positions, 3, "VEC3", kArrayBuffer, true);
      attributes["NORMAL"] = b.floats(normals, 3, "VEC3", kArrayBuffer, false);
      attributes["JOINTS_0"] = b.integers(joints.data(), joints.size(), part.vertices.size(),
                                          kUnsignedByte, "VEC4", kArrayBuffer);
      attributes["WEIGHTS_0"] = b.floats(weights, 4, "VEC4", kArrayBuffer, false);
      if (textured[static_cast<std::size_t>(part.material)]) {
        std::vector<float> uv;
        for (const character::Vertex& v : part.vertices) uv.insert(uv.end(), {v.uv.x, v.uv.y});
        attributes["TEXCOORD_0"] = b.floats(uv, 2, "VEC2", kArrayBuffer, false);
      }
      QJsonObject primitive;
      primitive["attributes"] = attributes;
      if (!morph_names.empty()) {
        // Every primitive of a mesh carries every target (glTF's rule), zeros where it has none.
        QJsonArray targets;
        for (const std::string& name : morph_names) {
          const character::MorphTarget* found = nullptr;
          for (const character::MorphTarget& m : part.morphs) {
            if (m.name == name) found = &m;
          }
          std::vector<float> deltas;
          if (found != nullptr) {
            for (const glm::vec3& d : found->position_deltas_m)
              deltas.insert(deltas.end(), {d.x, d.y, d.z});
          } else {
            deltas.assign(part.vertices.size() * 3, 0.0f);
          }
          targets.append(
              QJsonObject{{"POSITION", b.floats(deltas, 3, "VEC3", kArrayBuffer, true)}});
        }
        primitive["targets"] = targets;
      }
      primitive["indices"] = b.integers(indices.data(), indices.size() * 4, indices.size(),
                                        kUnsignedInt, "SCALAR", kElementArrayBuffer);
      primitive["material"] = part.material;
      primitive["mode"] = 4;
      primitives.append(primitive);
      summary.triangles += part.triangles.size();
    }
    QJsonObject mesh;
    mesh["name"] = QString::fromStdString(character.name);
    mesh["primitives"] = primitives;
    if (!morph_names.empty()) {
      QJsonArray names, zeros;
      for (const std::string& n : morph_names) {
        names.append(QString::fromStdString(n));
        zeros.append(0.0);
      }
      mesh["weights"] = zeros;
      mesh["extras"] = QJsonObject{{"targetNames", names}};
    }

    // Inverse bind matrices: inverse(model_from_bone at rest), column-major.
    std::vector<float> inverse_bind;
    for (const glm::dmat4& m : skeleton.restModelFromBone()) {
      const glm::dmat4 inv = glm::inverse(m);
      for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r) {
          // Exact zeros and ones stay exact (the validator checks the last row).
          inverse_bind.push_back(static_cast<float>(inv[c][r]));
        }
      }
    }
    QJsonArray joints;
    for (int i = 0; i < bone_count; ++i) joints.append(i);
    QJsonObject skin;
    skin["name"] = QString::fromStdString(character.name);
    skin["joints"] = joints;
    skin["inverseBindMatrices"] = b.floats(inverse_bind, 16, "MAT4", 0, false);
    for (int i = 0; i < bone_count; ++i) {
      if (skeleton.bones[i].parent < 0) skin["skeleton"] = i;
    }
    QJsonObject mesh_node;
    mesh_node["name"] = QString::fromStdString(character.name);
    mesh_node["mesh"] = 0;
    mesh_node["skin"] = 0;
    roots.append(static_cast<int>(nodes.size()));
    nodes.append(mesh_node);
    gltf["materials"] = materials;
    if (!images.isEmpty()) {
      gltf["images"] = images;
      gltf["textures"] = textures;
    }
    gltf["meshes"] = QJsonArray{mesh};
    gltf["skins"] = QJsonArray{skin};
  }
  for (int i = 0; i < bone_count; ++i) {
    if (skeleton.bones[i].parent < 0) roots.append(i);
  }

  // Animations: one per take, one sampler per channel, all on the take's own times.
  QJsonArray animations;
  const std::optional<int> head_bone = skeleton.find("head");
  for (const TakeTracks& take : takes) {
    std::vector<float> times;
    for (std::int64_t t : take.times_ms) times.push_back(static_cast<float>(t / 1000.0));
    const int input = b.floats(times, 1, "SCALAR", 0, true);
    QJsonArray samplers, channels;
    const auto add_channel = [&](int node, const char* path, const std::vector<float>& values,
                                 int components) {
      QJsonObject sampler;
      sampler["input"] = input;
      sampler["output"] = b.floats(values, components, components == 4 ? "VEC4" : "VEC3", 0, false);
      sampler["interpolation"] = "LINEAR";
      samplers.append(sampler);
      QJsonObject target;
      target["node"] = node;
      target["path"] = path;
      QJsonObject channel;
      channel["sampler"] = static_cast<int>(samplers.size() - 1);
      channel["target"] = target;
      channels.append(channel);
      summary.keyframes += take.sampleCount();
    };
    bool head_done = false;
    for (const BoneTrack& track : take.bones) {
      const int node = *skeleton.find(track.bone);
      const character::Bone& bone = skeleton.bones[node];
      const bool is_head = head_bone && node == *head_bone && foldsHeadSensor(take);
      if (!track.rotations.empty() || is_head) {
        std::vector<float> values;
        glm::dquat previous(1.0, 0.0, 0.0, 0.0);
        for (std::size_t s = 0; s < take.sampleCount(); ++s) {
          glm::dquat q = bone.rest_rotation;
          if (!track.rotations.empty()) q = q * glm::normalize(track.rotations[s]);
          if (is_head) q = q * glm::normalize(take.head_rotations[s]);
          appendContinuousRotation(values, glm::normalize(q), previous, s == 0);
        }
        add_channel(node, "rotation", values, 4);
        head_done = head_done || is_head;
      }
      if (!track.translations_m.empty()) {
        std::vector<float> values;
        for (const glm::dvec3& offset : track.translations_m) {
          const glm::dvec3 t = bone.rest_translation_m + offset;
          values.insert(values.end(), {static_cast<float>(t.x), static_cast<float>(t.y),
                                       static_cast<float>(t.z)});
        }
        add_channel(node, "translation", values, 3);
      }
    }
    if (head_bone && foldsHeadSensor(take) && !head_done) {
      std::vector<float> values;
      glm::dquat previous(1.0, 0.0, 0.0, 0.0);
      for (std::size_t s = 0; s < take.sampleCount(); ++s) {
        appendContinuousRotation(values,
                                 glm::normalize(skeleton.bones[*head_bone].rest_rotation *
                                                glm::normalize(take.head_rotations[s])),
                                 previous, s == 0);
      }
      add_channel(*head_bone, "rotation", values, 4);
    }
    if (!take.morphs.empty() && !options.skeleton_only) {
      // One weights channel on the mesh node: per key frame every target, in the mesh's order.
      const std::vector<std::string> morph_names = character.morphNames();
      std::vector<float> values;
      for (std::size_t s = 0; s < take.sampleCount(); ++s) {
        for (const std::string& name : morph_names) {
          float w = 0.0f;
          for (const MorphTrack& m : take.morphs) {
            if (m.morph == name) w = static_cast<float>(m.weights[s]);
          }
          values.push_back(w);
        }
      }
      QJsonObject sampler;
      sampler["input"] = input;
      sampler["output"] = b.floats(values, 1, "SCALAR", 0, false);
      sampler["interpolation"] = "LINEAR";
      samplers.append(sampler);
      QJsonObject target;
      target["node"] = bone_count;  // the mesh node
      target["path"] = "weights";
      QJsonObject channel;
      channel["sampler"] = static_cast<int>(samplers.size() - 1);
      channel["target"] = target;
      channels.append(channel);
      summary.keyframes += take.sampleCount();
    }
    if (channels.isEmpty()) continue;  // a take with no channels has nothing to animate
    QJsonObject animation;
    animation["name"] = QString::fromStdString(take.name);
    animation["samplers"] = samplers;
    animation["channels"] = channels;
    animations.append(animation);
    summary.channels += static_cast<std::size_t>(channels.size());
  }

  QJsonObject asset;
  asset["version"] = "2.0";
  asset["generator"] = QString::fromStdString(options.generator);
  gltf["asset"] = asset;
  QJsonObject scene;
  scene["name"] = QString::fromStdString(character.name);
  scene["nodes"] = roots;
  gltf["scene"] = 0;
  gltf["scenes"] = QJsonArray{scene};
  gltf["nodes"] = nodes;
  if (!animations.isEmpty()) gltf["animations"] = animations;
  if (!b.bin().empty()) {
    QJsonObject buffer;
    while (b.bin().size() % 4 != 0) b.bin().push_back(0);
    buffer["byteLength"] = static_cast<qint64>(b.bin().size());
    gltf["buffers"] = QJsonArray{buffer};
    gltf["bufferViews"] = b.buffer_views;
    gltf["accessors"] = b.accessors;
  }

  const QByteArray json = QJsonDocument(gltf).toJson(QJsonDocument::Compact);
  std::vector<std::uint8_t> out(12);
  appendChunk(out, 0x4E4F534Au, std::vector<std::uint8_t>(json.begin(), json.end()), 0x20);
  if (!b.bin().empty()) appendChunk(out, 0x004E4942u, b.bin(), 0);
  const std::uint32_t magic = 0x46546C67u, version = 2;
  const auto length = static_cast<std::uint32_t>(out.size());
  std::memcpy(out.data(), &magic, 4);
  std::memcpy(out.data() + 4, &version, 4);
  std::memcpy(out.data() + 8, &length, 4);

  summary.nodes = static_cast<std::size_t>(nodes.size());
  summary.animations = static_cast<std::size_t>(animations.size());
  summary.bytes = out.size();
  if (summary_out != nullptr) *summary_out = summary;
  return out;
}

GltfSummary writeGlb(const character::Character& character, const std::vector<TakeTracks>& takes,
                     const GltfOptions& options, const std::filesystem::path& path) {
  GltfSummary summary;
  const std::vector<std::uint8_t> bytes = encodeGlb(character, takes, options, &summary);
  writeFileAtomically(
      path,
      [&bytes](std::ostream& out) {
        out.write(reinterpret_cast<const char*>(bytes.data()),
                  static_cast<std::streamsize>(bytes.size()));
      },
      true);
  return summary;
}

}  // namespace ilme::exporter
