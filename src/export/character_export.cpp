#include "ilme/export/character_export.hpp"

#include <QByteArray>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QString>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>

#include "gltf_accessors.hpp"
#include "ilme/character/default_head.hpp"
#include "ilme/export/gltf.hpp"
#include "ilme/model/assets.hpp"
#include "ilme/model/atomic_file.hpp"
#include "ilme/model/rotation.hpp"
#include "ilme/rig/bindings.hpp"
#include "ilme/runtime/animation.hpp"

namespace ilme::exporter {

namespace {

constexpr int kFloat = 5126;

const BoneTrack* findTrack(const TakeTracks& take, const std::string& bone) {
  for (const BoneTrack& t : take.bones) {
    if (t.bone == bone) return &t;
  }
  return nullptr;
}

glm::dquat rotationOf(const glm::dmat4& m) {
  return glm::normalize(
      glm::quat_cast(glm::dmat3(glm::normalize(glm::dvec3(m[0])), glm::normalize(glm::dvec3(m[1])),
                                glm::normalize(glm::dvec3(m[2])))));
}

// A marker's normalized axis per sample, read back from the rig bone that follows it.
std::vector<double> markerAxis(const rig::RigProfile& rig, const TakeTracks& take,
                               const std::string& source, const std::string& where) {
  const std::string marker = source.substr(0, source.size() - 2);
  const bool y = source.back() == 'y';
  const rig::RigBone* best = nullptr;
  for (const rig::RigBone& b : rig.bones) {
    if (b.isHead() || b.source != marker) continue;
    if (best == nullptr || (!best->parent.empty() && b.parent.empty())) best = &b;
  }
  std::vector<double> out(take.sampleCount(), 0.0);
  if (best == nullptr) {
    throw InputError(where + ": source '" + source + "' names a marker no bone of the rig follows");
  }
  const BoneTrack* track = findTrack(take, best->bone);
  if (track == nullptr) return out;
  const rig::AxisTarget& axis = y ? best->stick_y : best->stick_x;
  const double scale = y ? best->scale.y : best->scale.x;
  if (scale == 0.0) return out;
  for (std::size_t s = 0; s < out.size(); ++s) {
    double c[3] = {0.0, 0.0, 0.0};
    if (best->mode == rig::BoneMode::rotate && !track->rotations.empty()) {
      const EulerDeg e = eulerFromQuat(glm::normalize(track->rotations[s]));
      c[0] = e.pitch_deg;
      c[1] = e.yaw_deg;
      c[2] = e.roll_deg;
    } else if (!track->translations_m.empty()) {
      const glm::dvec3& t = track->translations_m[s];
      c[0] = t.x;
      c[1] = t.y;
      c[2] = t.z;
    }
    out[s] = c[axis.axis] * axis.sign / scale;
  }
  return out;
}

}  // namespace

const CharacterTake::MorphChannel* CharacterTake::findMorph(const std::string& target) const {
  for (const MorphChannel& m : morphs) {
    if (m.target == target) return &m;
  }
  return nullptr;
}

std::string CharacterExportSummary::brief() const {
  std::string out =
      std::to_string(takes) + (takes == 1 ? " take" : " takes") + " onto " +
      std::to_string(bone_targets) + " bones and " + std::to_string(morph_targets) +
      " morph targets; " +
      (glb ? std::to_string(animations_kept) + " of the character's own animations kept; "
           : std::string()) +
      std::to_string(bytes) + " bytes";
  for (const std::string& n : notes) out += "\n  note: " + n;
  return out;
}

CharacterTake evaluateTake(const character::LoadedCharacter& loaded,
                           const std::vector<rig::CharacterTarget>& targets,
                           const rig::RigProfile& rig, const TakeTracks& take,
                           const LiveLinkOptions& arkit) {
  throwIfInvalid(take.validate(), "export onto the character");
  const std::string where = loaded.path.filename().string();
  const character::Skeleton& skeleton = loaded.character.skeleton;
  const std::vector<glm::dmat4> rest_model = skeleton.restModelFromBone();
  const std::size_t samples = take.sampleCount();
  CharacterTake out;
  out.name = take.name;
  out.times_ms = take.times_ms;

  std::vector<std::vector<double>> curves;  // lazily: Live Link rows
  const auto& arkit_names = rig::arkitNames();
  std::map<std::string, std::vector<double>> axes;
  for (const rig::CharacterTarget& t : targets) {
    if (t.kind == rig::TargetKind::bone) {
      const std::optional<int> bone = skeleton.find(t.target);
      if (!bone) {
        throw InputError(where + ": the rig's target bone '" + t.target +
                         "' is not in the character");
      }
      CharacterTake::BoneChannel channel;
      channel.bone = *bone;
      const BoneTrack* source = t.from == rig::kHeadSource ? nullptr : findTrack(take, t.from);
      // The node's rest orientation in the head frame: deltas about the head frame's axes are
      // conjugated into the node's own frame.
      const glm::dquat w = rotationOf(rest_model[static_cast<std::size_t>(*bone)]);
      const int parent = skeleton.bones[static_cast<std::size_t>(*bone)].parent;
      const glm::dmat3 parent_from_head =
          parent < 0 ? glm::dmat3(1.0)
                     : glm::inverse(glm::dmat3(rest_model[static_cast<std::size_t>(parent)]));
      const character::NodeRest& file = loaded.file_rest[static_cast<std::size_t>(*bone)];
      const bool translates = source != nullptr && !source->translations_m.empty();
      glm::dquat previous(1.0, 0.0, 0.0, 0.0);
      for (std::size_t s = 0; s < samples; ++s) {
        glm::dquat q(1.0, 0.0, 0.0, 0.0);
        if (t.from == rig::kHeadSource) {
          if (!take.head_rotations.empty()) q = glm::normalize(take.head_rotations[s]);
        } else if (source != nullptr && !source->rotations.empty()) {
          q = glm::normalize(source->rotations[s]);
        }
        if (t.gain != 1.0) q = slerpShortest(glm::dquat(1.0, 0.0, 0.0, 0.0), q, t.gain);
        const glm::dquat delta = glm::normalize(glm::inverse(w) * q * w);
        glm::dquat local = glm::normalize(file.rotation * delta);
        if (s > 0 && glm::dot(local, previous) < 0.0) local = -local;
        previous = local;
        channel.deltas.push_back(delta);
        channel.rotations.push_back(local);
        if (translates) {
          const glm::dvec3 offset = parent_from_head * (source->translations_m[s] * t.gain);
          channel.offsets.push_back(offset);
          channel.translations.push_back(file.translation + offset);
        }
      }
      out.bones.push_back(std::move(channel));
      continue;
    }
    CharacterTake::MorphChannel channel;
    channel.target = t.target;
    channel.weights.assign(samples, 0.0);
    for (const rig::SourceTerm& term : t.terms) {
      std::vector<double> values(samples, 0.0);
      if (term.source.rfind(rig::kArkitSource, 0) == 0) {
        if (curves.empty()) curves = liveLinkValues(take, arkit);  // (cheap next to the export)
        const std::string name = term.source.substr(std::string(rig::kArkitSource).size());
        const auto it = std::find(arkit_names.begin(), arkit_names.end(), name);
        if (it == arkit_names.end()) {
          throw InputError(where + ": morph '" + t.target + "' follows '" + term.source +
                           "', which is not an ARKit curve");
        }
        const auto column = static_cast<std::size_t>(it - arkit_names.begin());
        // The take's own weights for that curve (an animation file with morph weights) win.
        const auto own = std::find_if(take.morphs.begin(), take.morphs.end(),
                                      [&](const MorphTrack& m) { return m.morph == name; });
        for (std::size_t s = 0; s < samples; ++s) {
          values[s] = own != take.morphs.end() ? own->weights[s] : curves[s][column];
        }
      } else {
        auto& cached = axes[term.source];
        if (cached.empty()) cached = markerAxis(rig, take, term.source, where);
        values = cached;
      }
      for (std::size_t s = 0; s < samples; ++s) channel.weights[s] += term.weight * values[s];
    }
    for (double& w : channel.weights) {
      double v = t.gain * w;
      v = std::abs(v) <= t.dead_zone ? 0.0 : v - std::copysign(t.dead_zone, v);
      w = std::clamp(v, t.clamp.min, t.clamp.max);
    }
    out.morphs.push_back(std::move(channel));
  }
  return out;
}

namespace {

struct Glb {
  QJsonObject json;
  std::vector<std::uint8_t> bin;
};

std::vector<std::uint8_t> readBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open; check the path");
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

QJsonObject parseJson(const QByteArray& text, const std::string& where) {
  QJsonParseError error;
  const QJsonDocument doc = QJsonDocument::fromJson(text, &error);
  if (error.error != QJsonParseError::NoError || !doc.isObject()) {
    throw InputError(where + ": its glTF JSON does not parse (" +
                     error.errorString().toStdString() + ")");
  }
  return doc.object();
}

Glb parseGlb(const std::vector<std::uint8_t>& bytes, const std::string& where) {
  const auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    if (at + 4 > bytes.size()) throw InputError(where + ": the .glb is cut short");
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  if (bytes.size() < 20 || std::memcmp(bytes.data(), "glTF", 4) != 0 || u32(4) != 2) {
    throw InputError(where + ": not a glTF 2.0 binary");
  }
  Glb glb;
  std::size_t at = 12;
  bool have_json = false;
  while (at + 8 <= bytes.size()) {
    const std::uint32_t length = u32(at), type = u32(at + 4);
    if (at + 8 + length > bytes.size()) throw InputError(where + ": a .glb chunk is cut short");
    const auto* data = bytes.data() + at + 8;
    if (type == 0x4E4F534Au && !have_json) {
      glb.json = parseJson(
          QByteArray(reinterpret_cast<const char*>(data), static_cast<int>(length)), where);
      have_json = true;
    } else if (type == 0x004E4942u && glb.bin.empty()) {
      glb.bin.assign(data, data + length);
    }
    at += 8 + length;
  }
  if (!have_json) throw InputError(where + ": the .glb has no JSON chunk");
  return glb;
}

Glb readGlb(const std::filesystem::path& path) { return parseGlb(readBytes(path), path.string()); }

// A .gltf with its buffers and images embedded into one binary chunk.
Glb embedGltf(const std::filesystem::path& path, std::vector<std::string>& notes) {
  const std::vector<std::uint8_t> text = readBytes(path);
  Glb glb;
  glb.json = parseJson(
      QByteArray(reinterpret_cast<const char*>(text.data()), static_cast<int>(text.size())),
      path.string());
  const auto load_uri = [&](const QString& uri) -> std::vector<std::uint8_t> {
    if (uri.startsWith("data:")) {
      const QByteArray decoded = QByteArray::fromBase64(uri.mid(uri.indexOf(',') + 1).toLatin1());
      return std::vector<std::uint8_t>(decoded.begin(), decoded.end());
    }
    const std::filesystem::path file =
        path.parent_path() / QByteArray::fromPercentEncoding(uri.toUtf8()).toStdString();
    std::ifstream in(file, std::ios::binary);
    if (!in) return {};
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
  };
  QJsonArray buffers = glb.json.value("buffers").toArray();
  std::vector<std::size_t> base;
  for (int i = 0; i < buffers.size(); ++i) {
    const QJsonObject b = buffers[i].toObject();
    std::vector<std::uint8_t> data = load_uri(b.value("uri").toString());
    if (data.empty() && b.value("byteLength").toDouble() > 0) {
      throw InputError(path.string() + ": its buffer '" + b.value("uri").toString().toStdString() +
                       "' is missing beside the file; the meshes cannot load without it");
    }
    while (glb.bin.size() % 8 != 0) glb.bin.push_back(0);
    base.push_back(glb.bin.size());
    glb.bin.insert(glb.bin.end(), data.begin(), data.end());
  }
  QJsonArray views = glb.json.value("bufferViews").toArray();
  for (int i = 0; i < views.size(); ++i) {
    QJsonObject v = views[i].toObject();
    const auto buffer = static_cast<std::size_t>(v.value("buffer").toInt());
    v["byteOffset"] = static_cast<qint64>(
        base.at(buffer) + static_cast<std::size_t>(v.value("byteOffset").toDouble()));
    v["buffer"] = 0;
    views[i] = v;
  }
  QJsonArray images = glb.json.value("images").toArray();
  for (int i = 0; i < images.size(); ++i) {
    QJsonObject image = images[i].toObject();
    if (!image.contains("uri")) continue;
    const QString uri = image.value("uri").toString();
    const std::vector<std::uint8_t> data = load_uri(uri);
    if (data.empty()) {
      notes.push_back("the image '" + uri.toStdString() +
                      "' is missing beside the file; the export keeps its name only");
      continue;
    }
    while (glb.bin.size() % 4 != 0) glb.bin.push_back(0);
    QJsonObject view{{"buffer", 0},
                     {"byteOffset", static_cast<qint64>(glb.bin.size())},
                     {"byteLength", static_cast<qint64>(data.size())}};
    glb.bin.insert(glb.bin.end(), data.begin(), data.end());
    views.append(view);
    image.remove("uri");
    image["bufferView"] = static_cast<int>(views.size() - 1);
    if (!image.contains("mimeType")) {
      image["mimeType"] =
          uri.endsWith(".jpg", Qt::CaseInsensitive) || uri.endsWith(".jpeg", Qt::CaseInsensitive)
              ? "image/jpeg"
              : "image/png";
    }
    images[i] = image;
  }
  if (!images.isEmpty()) glb.json["images"] = images;
  if (!views.isEmpty()) glb.json["bufferViews"] = views;
  if (!buffers.isEmpty() || !glb.bin.empty()) glb.json["buffers"] = QJsonArray{QJsonObject{}};
  return glb;
}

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

std::vector<std::uint8_t> writeGlbBytes(Glb& glb) {
  if (!glb.bin.empty()) {
    while (glb.bin.size() % 4 != 0) glb.bin.push_back(0);
    QJsonArray buffers = glb.json.value("buffers").toArray();
    QJsonObject first = buffers.isEmpty() ? QJsonObject{} : buffers[0].toObject();
    first["byteLength"] = static_cast<qint64>(glb.bin.size());
    if (buffers.isEmpty()) {
      buffers.append(first);
    } else {
      buffers[0] = first;
    }
    glb.json["buffers"] = buffers;
  }
  const QByteArray json = QJsonDocument(glb.json).toJson(QJsonDocument::Compact);
  std::vector<std::uint8_t> out(12);
  appendChunk(out, 0x4E4F534Au, std::vector<std::uint8_t>(json.begin(), json.end()), 0x20);
  if (!glb.bin.empty()) appendChunk(out, 0x004E4942u, glb.bin, 0);
  const std::uint32_t magic = 0x46546C67u, version = 2;
  const auto length = static_cast<std::uint32_t>(out.size());
  std::memcpy(out.data(), &magic, 4);
  std::memcpy(out.data() + 4, &version, 4);
  std::memcpy(out.data() + 8, &length, 4);
  return out;
}

// Appends float data as a buffer view and accessor; returns the accessor's index.
int appendFloats(Glb& glb, QJsonArray& views, QJsonArray& accessors, const std::vector<float>& data,
                 int components, const char* type, bool bounds) {
  while (glb.bin.size() % 4 != 0) glb.bin.push_back(0);
  QJsonObject view{{"buffer", 0},
                   {"byteOffset", static_cast<qint64>(glb.bin.size())},
                   {"byteLength", static_cast<qint64>(data.size() * sizeof(float))}};
  const auto* p = reinterpret_cast<const std::uint8_t*>(data.data());
  glb.bin.insert(glb.bin.end(), p, p + data.size() * sizeof(float));
  views.append(view);
  QJsonObject a{{"bufferView", static_cast<int>(views.size() - 1)},
                {"componentType", kFloat},
                {"count", static_cast<qint64>(data.size() / static_cast<std::size_t>(components))},
                {"type", type}};
  if (bounds) setAccessorBounds(a, data, components);
  accessors.append(a);
  return static_cast<int>(accessors.size() - 1);
}

// An assimp file's own animations (FileAnimation) as glTF animations on the nodes encodeGlb wrote
// (node index = bone index), each channel LINEAR on its own key times; a name the takes also use
// gets " (file)" so the takes keep theirs.
void appendFileAnimations(Glb& glb, const std::vector<character::FileAnimation>& file_animations) {
  QJsonArray views = glb.json.value("bufferViews").toArray();
  QJsonArray accessors = glb.json.value("accessors").toArray();
  QJsonArray animations = glb.json.value("animations").toArray();
  std::vector<QString> names;
  for (const auto& a : animations) names.push_back(a.toObject().value("name").toString());
  for (const character::FileAnimation& animation : file_animations) {
    QJsonArray samplers, channels;
    const auto add = [&](int node, const char* path, const std::vector<double>& times_s,
                         const std::vector<float>& values, int components, const char* type) {
      std::vector<float> times(times_s.begin(), times_s.end());
      const QJsonObject sampler{
          {"input", appendFloats(glb, views, accessors, times, 1, "SCALAR", true)},
          {"output", appendFloats(glb, views, accessors, values, components, type, false)},
          {"interpolation", "LINEAR"}};
      samplers.append(sampler);
      channels.append(QJsonObject{{"sampler", static_cast<int>(samplers.size() - 1)},
                                  {"target", QJsonObject{{"node", node}, {"path", path}}}});
    };
    for (const character::FileAnimation::Channel& channel : animation.channels) {
      if (!channel.translations.empty()) {
        std::vector<float> values;
        for (const glm::dvec3& t : channel.translations) {
          values.insert(values.end(), {static_cast<float>(t.x), static_cast<float>(t.y),
                                       static_cast<float>(t.z)});
        }
        add(channel.bone, "translation", channel.translation_times_s, values, 3, "VEC3");
      }
      if (!channel.rotations.empty()) {
        std::vector<float> values;
        glm::dquat previous(1.0, 0.0, 0.0, 0.0);
        for (std::size_t k = 0; k < channel.rotations.size(); ++k) {
          appendContinuousRotation(values, channel.rotations[k], previous, k == 0);
        }
        add(channel.bone, "rotation", channel.rotation_times_s, values, 4, "VEC4");
      }
    }
    QString name = QString::fromStdString(animation.name);
    while (std::find(names.begin(), names.end(), name) != names.end()) name += " (file)";
    names.push_back(name);
    animations.append(QJsonObject{{"name", name}, {"samplers", samplers}, {"channels", channels}});
  }
  glb.json["bufferViews"] = views;
  glb.json["accessors"] = accessors;
  glb.json["animations"] = animations;
}

}  // namespace

std::vector<std::uint8_t> encodeCharacterGlb(const character::LoadedCharacter& loaded,
                                             const std::vector<CharacterTake>& takes,
                                             CharacterExportSummary* summary_out) {
  CharacterExportSummary summary;
  summary.notes = loaded.notes;
  const std::string ext = [&] {
    std::string e = loaded.path.extension().string();
    std::transform(e.begin(), e.end(), e.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return e;
  }();
  Glb glb;
  if (ext == ".glb" || ext == ".vrm") {
    glb = readGlb(loaded.path);
  } else if (ext == ".gltf") {
    glb = embedGltf(loaded.path, summary.notes);
  } else {
    // assimp formats: written from the loaded Character, the takes' bone channels on its bones.
    std::vector<TakeTracks> tracks;
    GltfOptions options;
    options.generator = "Ilme (from " + loaded.path.filename().string() + ")";
    for (const CharacterTake& take : takes) tracks.push_back(tracksOnCharacter(loaded, take));
    GltfSummary gltf;
    std::vector<std::uint8_t> bytes = encodeGlb(loaded.character, tracks, options, &gltf);
    if (!loaded.file_animations.empty()) {
      Glb with_animations = parseGlb(bytes, loaded.path.string());
      appendFileAnimations(with_animations, loaded.file_animations);
      bytes = writeGlbBytes(with_animations);
      summary.animations_kept = loaded.file_animations.size();
    }
    summary.takes = takes.size();
    summary.bytes = bytes.size();
    if (!takes.empty()) {
      summary.bone_targets = takes[0].bones.size();
      summary.morph_targets = takes[0].morphs.size();
    }
    if (summary_out != nullptr) *summary_out = summary;
    return bytes;
  }
  if (glb.json.value("buffers").toArray().size() > 0 &&
      glb.json.value("buffers").toArray()[0].toObject().contains("uri")) {
    throw InputError(loaded.path.string() +
                     ": its first buffer is an external file; Ilme writes .glb files whose first "
                     "buffer is the binary chunk");
  }
  QJsonArray views = glb.json.value("bufferViews").toArray();
  QJsonArray accessors = glb.json.value("accessors").toArray();
  QJsonArray animations = glb.json.value("animations").toArray();
  summary.animations_kept = static_cast<std::size_t>(animations.size());
  std::vector<std::string> names;
  for (const auto& a : animations)
    names.push_back(a.toObject().value("name").toString().toStdString());
  for (const CharacterTake& take : takes) {
    std::vector<float> times;
    for (std::int64_t t : take.times_ms) times.push_back(static_cast<float>(t / 1000.0));
    const int input = appendFloats(glb, views, accessors, times, 1, "SCALAR", true);
    QJsonArray samplers, channels;
    const auto add = [&](int node, const char* path, const std::vector<float>& values,
                         int components, const char* type) {
      QJsonObject sampler{
          {"input", input},
          {"output", appendFloats(glb, views, accessors, values, components, type, false)},
          {"interpolation", "LINEAR"}};
      samplers.append(sampler);
      channels.append(QJsonObject{{"sampler", static_cast<int>(samplers.size() - 1)},
                                  {"target", QJsonObject{{"node", node}, {"path", path}}}});
    };
    for (const auto& b : take.bones) {
      const int node = loaded.bone_node.at(static_cast<std::size_t>(b.bone));
      std::vector<float> values;
      for (const glm::dquat& q : b.rotations) {
        values.insert(values.end(), {static_cast<float>(q.x), static_cast<float>(q.y),
                                     static_cast<float>(q.z), static_cast<float>(q.w)});
      }
      add(node, "rotation", values, 4, "VEC4");
      if (!b.translations.empty()) {
        values.clear();
        for (const glm::dvec3& t : b.translations) {
          values.insert(values.end(), {static_cast<float>(t.x), static_cast<float>(t.y),
                                       static_cast<float>(t.z)});
        }
        add(node, "translation", values, 3, "VEC3");
      }
    }
    for (const character::MorphMesh& mesh : loaded.morph_meshes) {
      bool driven = false;
      for (const std::string& target : mesh.targets) driven = driven || take.findMorph(target);
      if (!driven) continue;
      // Output: per key frame all the mesh's targets, in its order (glTF's weights layout).
      std::vector<float> values;
      values.reserve(take.times_ms.size() * mesh.targets.size());
      for (std::size_t s = 0; s < take.times_ms.size(); ++s) {
        for (std::size_t k = 0; k < mesh.targets.size(); ++k) {
          const CharacterTake::MorphChannel* m = take.findMorph(mesh.targets[k]);
          values.push_back(m != nullptr ? static_cast<float>(m->weights[s])
                                        : mesh.default_weights[k]);
        }
      }
      for (int bone : mesh.bones) {
        add(loaded.bone_node.at(static_cast<std::size_t>(bone)), "weights", values, 1, "SCALAR");
      }
    }
    if (channels.isEmpty()) continue;
    std::string name = take.name;
    while (std::find(names.begin(), names.end(), name) != names.end()) name += " (Ilme)";
    names.push_back(name);
    animations.append(QJsonObject{
        {"name", QString::fromStdString(name)}, {"samplers", samplers}, {"channels", channels}});
    ++summary.takes;
    summary.bone_targets = take.bones.size();
    summary.morph_targets = take.morphs.size();
  }
  glb.json["bufferViews"] = views;
  glb.json["accessors"] = accessors;
  if (!animations.isEmpty()) glb.json["animations"] = animations;
  std::vector<std::uint8_t> bytes = writeGlbBytes(glb);
  summary.bytes = bytes.size();
  if (summary_out != nullptr) *summary_out = summary;
  return bytes;
}

TakeTracks tracksOnCharacter(const character::LoadedCharacter& loaded, const CharacterTake& take) {
  TakeTracks t;
  t.name = take.name;
  t.times_ms = take.times_ms;
  for (const auto& b : take.bones) {
    BoneTrack track;
    track.bone = loaded.character.skeleton.bones[static_cast<std::size_t>(b.bone)].name;
    track.rotations = b.deltas;
    track.translations_m = b.offsets;
    t.bones.push_back(std::move(track));
  }
  for (const auto& m : take.morphs) t.morphs.push_back({m.target, m.weights});
  return t;
}

CharacterExportSummary exportOntoCharacter(const CharacterExportRequest& request) {
  std::string ext = request.output.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (request.format == CharacterOutput::glb && ext != ".glb") {
    throw InputError(request.output.string() +
                     ": the export onto a character writes .glb; name the output FILE.glb");
  }
  runtime::Animation animation;
  const runtime::Result loaded_animation =
      runtime::loadAnimation(request.animation.string(), animation);
  if (!loaded_animation) throw InputError(loaded_animation.message);
  const character::LoadedCharacter character =
      request.character == "default"
          ? character::fromCharacter(character::makeDefaultHead({36, true}), "default")
          : character::loadCharacter(request.character);
  const std::filesystem::path rig_path =
      request.rig.empty() ? assetPath("rigs/default.json") : request.rig;
  const rig::RigProfile rig = rig::readRigProfile(rig_path);
  const std::vector<rig::CharacterTarget> targets =
      rig::bindCharacter(rig, character.boneNames(), character.morphNames(), character.humanoid,
                         rig_path.string(), request.character.string());
  return exportTakesOntoCharacter(character, targets, rig, animation, request);
}

CharacterExportSummary exportTakesOntoCharacter(const character::LoadedCharacter& character,
                                                const std::vector<rig::CharacterTarget>& targets,
                                                const rig::RigProfile& rig,
                                                const runtime::Animation& animation,
                                                const CharacterExportRequest& request) {
  std::string ext = request.output.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (request.format == CharacterOutput::glb && ext != ".glb") {
    throw InputError(request.output.string() +
                     ": the export onto a character writes .glb; name the output FILE.glb");
  }
  if (request.format == CharacterOutput::livelink && request.take.empty() &&
      animation.takes.size() != 1) {
    throw InputError(request.animation.string() + " has " + std::to_string(animation.takes.size()) +
                     " takes; a Live Link file holds one, pick it with --take NAME");
  }
  std::vector<CharacterTake> takes;
  std::vector<TakeTracks> sources;
  std::int64_t first_start_ms = 0;
  for (const runtime::Take& take : animation.takes) {
    if (!request.take.empty() && take.name != request.take) continue;
    if (sources.empty()) first_start_ms = take.start_ms;
    sources.push_back(tracksFromAnimation(animation, take));
    takes.push_back(evaluateTake(character, targets, rig, sources.back()));
  }
  if (takes.empty()) {
    std::string names;
    for (const runtime::Take& t : animation.takes) names += (names.empty() ? "" : ", ") + t.name;
    throw InputError(request.animation.string() + ": no take '" + request.take +
                     "'; the file has " + (names.empty() ? "no takes" : names));
  }
  CharacterExportSummary summary;
  if (request.format != CharacterOutput::glb) {
    summary.glb = false;
    summary.takes = takes.size();
    summary.bone_targets = takes[0].bones.size();
    summary.morph_targets = takes[0].morphs.size();
    summary.notes = character.notes;
    if (request.format == CharacterOutput::channel_csv) {
      std::vector<TakeTracks> on_character;
      for (const CharacterTake& take : takes)
        on_character.push_back(tracksOnCharacter(character, take));
      writeChannelCsv(character.character, on_character, request.output);
    } else {
      std::vector<std::vector<double>> rows = liveLinkValues(sources[0], {});
      const auto& names = rig::arkitNames();
      std::vector<bool> taken(names.size(), false);
      for (const CharacterTake::MorphChannel& m : takes[0].morphs) {
        const std::optional<std::string> arkit = rig::arkitNameOf(m.target);
        const auto it = arkit ? std::find(names.begin(), names.end(), *arkit) : names.end();
        if (it == names.end()) continue;
        const auto column = static_cast<std::size_t>(it - names.begin());
        if (taken[column]) continue;  // jawOpen_L and jawOpen_R: the first speaks for both
        taken[column] = true;
        for (std::size_t s = 0; s < rows.size(); ++s) rows[s][column] = m.weights[s];
      }
      writeLiveLinkRows(sources[0].times_ms, rows, first_start_ms, {}, request.output);
    }
    summary.bytes = std::filesystem::file_size(request.output);
    return summary;
  }
  const std::vector<std::uint8_t> bytes = encodeCharacterGlb(character, takes, &summary);
  writeFileAtomically(
      request.output,
      [&bytes](std::ostream& out) {
        out.write(reinterpret_cast<const char*>(bytes.data()),
                  static_cast<std::streamsize>(bytes.size()));
      },
      true);
  return summary;
}

}  // namespace ilme::exporter
