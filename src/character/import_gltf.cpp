// glTF 2.0 and VRM through tinygltf (import.hpp has the contract).
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <set>
#include <sstream>

#include "character_import_support.hpp"
#include "ilme/character/import.hpp"

namespace ilme::character {

namespace {

// Keeps every image's encoded bytes as they are (no decoding: the preview decodes what it shows).
bool keepImageBytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                    const unsigned char* bytes, int size, void*) {
  image->image.assign(bytes, bytes + size);
  image->as_is = true;
  return true;
}

// The extensions whose data the importer reads or may ignore without losing the model.
const std::set<std::string>& knownExtensions() {
  static const std::set<std::string> kKnown = {"KHR_materials_unlit",
                                               "KHR_materials_emissive_strength",
                                               "KHR_materials_ior",
                                               "KHR_materials_specular",
                                               "KHR_materials_transmission",
                                               "KHR_materials_volume",
                                               "KHR_materials_clearcoat",
                                               "KHR_materials_sheen",
                                               "KHR_materials_variants",
                                               "KHR_materials_pbrSpecularGlossiness",
                                               "KHR_texture_transform",
                                               "KHR_lights_punctual",
                                               "KHR_mesh_quantization",
                                               "KHR_materials_iridescence",
                                               "KHR_materials_anisotropy",
                                               "VRM",
                                               "VRMC_vrm",
                                               "VRMC_springBone",
                                               "VRMC_materials_mtoon",
                                               "VRMC_node_constraint",
                                               "VRMC_materials_hdr_emissiveMultiplier",
                                               "VRMC_vrm_animation",
                                               "EXT_texture_webp"};
  return kKnown;
}

// Reads accessor `index` as floats (normalized integers scaled to 0..1 or -1..1), `components`
// per element; sparse accessors are applied. Empty when the accessor has no data here.
std::vector<float> readFloats(const tinygltf::Model& model, int index, int components) {
  const tinygltf::Accessor& a = model.accessors.at(static_cast<std::size_t>(index));
  std::vector<float> out(a.count * static_cast<std::size_t>(components), 0.0f);
  // An unknown component type has no size (-1): refused before any offset is computed with it.
  const int size_or_error =
      tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType));
  if (size_or_error <= 0) {
    throw InputError("accessor " + std::to_string(index) + " has component type " +
                     std::to_string(a.componentType) + ", which glTF does not define");
  }
  const auto component_bytes = static_cast<std::size_t>(size_or_error);
  const auto read_component = [&](const unsigned char* p) -> float {
    switch (a.componentType) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float f;
        std::memcpy(&f, p, 4);
        return f;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return a.normalized ? *p / 255.0f : *p;
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const auto v = static_cast<float>(static_cast<signed char>(*p));
        return a.normalized ? std::max(v / 127.0f, -1.0f) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        std::uint16_t v;
        std::memcpy(&v, p, 2);
        return a.normalized ? v / 65535.0f : v;
      }
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        std::int16_t v;
        std::memcpy(&v, p, 2);
        return a.normalized ? std::max(v / 32767.0f, -1.0f) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        std::uint32_t v;
        std::memcpy(&v, p, 4);
        return static_cast<float>(v);
      }
      default:
        return 0.0f;
    }
  };
  const auto read_view = [&](int view_index, std::size_t offset, std::size_t count,
                             const std::function<void(std::size_t, const unsigned char*)>& put,
                             std::size_t element_bytes) {
    const tinygltf::BufferView& view = model.bufferViews.at(static_cast<std::size_t>(view_index));
    const tinygltf::Buffer& buffer = model.buffers.at(static_cast<std::size_t>(view.buffer));
    const std::size_t stride = view.byteStride != 0 ? view.byteStride : element_bytes;
    const std::size_t start = view.byteOffset + offset;
    if (count > 0 && start + stride * (count - 1) + element_bytes > buffer.data.size()) {
      throw InputError("accessor " + std::to_string(index) + " reaches past its buffer");
    }
    for (std::size_t i = 0; i < count; ++i) put(i, buffer.data.data() + start + stride * i);
  };
  const std::size_t element_bytes = component_bytes * static_cast<std::size_t>(components);
  if (a.bufferView >= 0) {
    read_view(
        a.bufferView, a.byteOffset, a.count,
        [&](std::size_t i, const unsigned char* p) {
          for (int c = 0; c < components; ++c)
            out[i * components + c] = read_component(p + c * component_bytes);
        },
        element_bytes);
  }
  if (a.sparse.isSparse) {
    std::vector<std::size_t> indices(static_cast<std::size_t>(a.sparse.count));
    const int index_type = a.sparse.indices.componentType;
    const int index_size =
        tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(index_type));
    if (index_size <= 0) {
      throw InputError("accessor " + std::to_string(index) + " has sparse index type " +
                       std::to_string(index_type) + ", which glTF does not define");
    }
    const auto index_bytes = static_cast<std::size_t>(index_size);
    read_view(
        a.sparse.indices.bufferView, a.sparse.indices.byteOffset, indices.size(),
        [&](std::size_t i, const unsigned char* p) {
          std::uint32_t v = 0;
          std::memcpy(&v, p, index_bytes);
          indices[i] = v;
        },
        index_bytes);
    read_view(
        a.sparse.values.bufferView, a.sparse.values.byteOffset, indices.size(),
        [&](std::size_t i, const unsigned char* p) {
          if (indices[i] >= a.count) return;
          for (int c = 0; c < components; ++c) {
            out[indices[i] * components + c] = read_component(p + c * component_bytes);
          }
        },
        element_bytes);
  }
  return out;
}

std::vector<std::uint32_t> readIndices(const tinygltf::Model& model, int index) {
  const std::vector<float> values = readFloats(model, index, 1);
  std::vector<std::uint32_t> out(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) out[i] = static_cast<std::uint32_t>(values[i]);
  // Unsigned ints above 2^24 lose precision as floats: read those exactly.
  const tinygltf::Accessor& a = model.accessors.at(static_cast<std::size_t>(index));
  if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT && a.bufferView >= 0 &&
      !a.sparse.isSparse) {
    const tinygltf::BufferView& view = model.bufferViews.at(static_cast<std::size_t>(a.bufferView));
    const auto& data = model.buffers.at(static_cast<std::size_t>(view.buffer)).data;
    const std::size_t stride = view.byteStride != 0 ? view.byteStride : 4;
    for (std::size_t i = 0; i < a.count; ++i) {
      std::memcpy(&out[i], data.data() + view.byteOffset + a.byteOffset + stride * i, 4);
    }
  }
  return out;
}

NodeRest restOf(const tinygltf::Node& node) {
  NodeRest rest;
  if (node.matrix.size() == 16) {
    glm::dmat4 m;
    for (int i = 0; i < 16; ++i) glm::value_ptr(m)[i] = node.matrix[static_cast<std::size_t>(i)];
    rest = decompose(m);
  } else {
    if (node.translation.size() == 3) {
      rest.translation = {node.translation[0], node.translation[1], node.translation[2]};
    }
    if (node.rotation.size() == 4) {
      rest.rotation = glm::normalize(
          glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]));
    }
    if (node.scale.size() == 3) rest.scale = {node.scale[0], node.scale[1], node.scale[2]};
  }
  return rest;
}

std::vector<std::string> targetNames(const tinygltf::Value& extras) {
  std::vector<std::string> names;
  if (!extras.IsObject() || !extras.Has("targetNames")) return names;
  const tinygltf::Value& list = extras.Get("targetNames");
  if (!list.IsArray()) return names;
  for (std::size_t i = 0; i < list.ArrayLen(); ++i) {
    names.push_back(list.Get(static_cast<int>(i)).IsString()
                        ? list.Get(static_cast<int>(i)).Get<std::string>()
                        : std::string());
  }
  return names;
}

// Every index the importer follows points into its list: a model that names a node, mesh,
// accessor, buffer view or buffer it does not have is refused here, naming the first (the
// importer indexes the lists directly after this).
void requireValidIndices(const tinygltf::Model& model, const std::string& file) {
  const auto in = [&](int index, std::size_t size, bool optional, const std::string& where,
                      const char* kind) {
    if ((optional && index == -1) || (index >= 0 && static_cast<std::size_t>(index) < size)) {
      return;
    }
    throw InputError(file + ": " + where + " names " + kind + " " + std::to_string(index) +
                     ", but the model has " + std::to_string(size) +
                     "; the file is damaged or was written wrongly, export it again");
  };
  const std::size_t nodes = model.nodes.size(), accessors = model.accessors.size();
  for (std::size_t s = 0; s < model.scenes.size(); ++s) {
    for (int n : model.scenes[s].nodes) in(n, nodes, false, "scene " + std::to_string(s), "node");
  }
  for (std::size_t n = 0; n < nodes; ++n) {
    const tinygltf::Node& node = model.nodes[n];
    const std::string where = "node " + std::to_string(n);
    for (int c : node.children) in(c, nodes, false, where, "child node");
    in(node.mesh, model.meshes.size(), true, where, "mesh");
    in(node.skin, model.skins.size(), true, where, "skin");
  }
  for (std::size_t m = 0; m < model.meshes.size(); ++m) {
    for (const tinygltf::Primitive& prim : model.meshes[m].primitives) {
      const std::string where = "mesh " + std::to_string(m);
      for (const auto& [name, index] : prim.attributes) {
        in(index, accessors, false, where + " attribute " + name, "accessor");
      }
      for (const auto& target : prim.targets) {
        for (const auto& [name, index] : target) {
          in(index, accessors, false, where + " morph target " + name, "accessor");
        }
      }
      in(prim.indices, accessors, true, where + " indices", "accessor");
    }
  }
  for (std::size_t a = 0; a < accessors; ++a) {
    const tinygltf::Accessor& accessor = model.accessors[a];
    const std::string where = "accessor " + std::to_string(a);
    in(accessor.bufferView, model.bufferViews.size(), true, where, "buffer view");
    if (accessor.sparse.isSparse) {
      in(accessor.sparse.indices.bufferView, model.bufferViews.size(), false,
         where + " sparse indices", "buffer view");
      in(accessor.sparse.values.bufferView, model.bufferViews.size(), false,
         where + " sparse values", "buffer view");
    }
  }
  for (std::size_t v = 0; v < model.bufferViews.size(); ++v) {
    in(model.bufferViews[v].buffer, model.buffers.size(), false, "buffer view " + std::to_string(v),
       "buffer");
  }
  for (std::size_t k = 0; k < model.skins.size(); ++k) {
    const tinygltf::Skin& skin = model.skins[k];
    const std::string where = "skin " + std::to_string(k);
    for (int j : skin.joints) in(j, nodes, false, where, "joint node");
    in(skin.inverseBindMatrices, accessors, true, where + " inverse bind matrices", "accessor");
    in(skin.skeleton, nodes, true, where + " skeleton", "node");
  }
}

}  // namespace

LoadedCharacter loadGltfCharacter(const std::filesystem::path& path, const ImportOptions& options) {
  const std::string file = path.string();
  std::ifstream probe(path, std::ios::binary);
  if (!probe) throw InputError(file + ": cannot open the character file; check the path");
  char magic[4] = {};
  probe.read(magic, 4);
  const bool binary = probe.gcount() == 4 && std::memcmp(magic, "glTF", 4) == 0;
  probe.close();

  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keepImageBytes, nullptr);
  tinygltf::Model model;
  std::string error, warning;
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &error, &warning, file)
                         : loader.LoadASCIIFromFile(&model, &error, &warning, file);
  if (!ok) {
    std::string reason = error.empty() ? warning : error;
    while (!reason.empty() && (reason.back() == '\n' || reason.back() == ' ')) reason.pop_back();
    throw InputError(file + ": not a readable glTF model (" + reason +
                     "); give a .glb, .gltf or .vrm file written by a glTF exporter");
  }

  requireValidIndices(model, file);

  LoadedCharacter out;
  out.path = path;
  out.format = CharacterFormat::gltf;
  out.animations = model.animations.size();
  out.images = model.images.size();
  out.character.name = path.stem().string();
  std::set<std::string> unknown_extensions;
  for (const std::string& e : model.extensionsUsed) {
    if (e == "VRM") out.format = CharacterFormat::vrm0;
    if (e == "VRMC_vrm") out.format = CharacterFormat::vrm1;
    if (e == "KHR_draco_mesh_compression" || e == "EXT_meshopt_compression") {
      out.notes.push_back("it uses " + e +
                          " (compressed meshes), which this Ilme cannot decode: those meshes are "
                          "left out; export the model without mesh compression");
    } else if (e == "KHR_texture_basisu") {
      out.notes.push_back(
          "it uses KHR_texture_basisu (KTX2 textures), which Ilme cannot show: "
          "those textures are left out of the preview and kept in the export");
    } else if (knownExtensions().count(e) == 0) {
      unknown_extensions.insert(e);
    }
  }
  for (const std::string& e : unknown_extensions) {
    out.notes.push_back("it uses the extension " + e +
                        ", which Ilme does not know: its data is kept in an export, not shown");
  }
  if (out.format == CharacterFormat::vrm0) {
    out.head_from_model = glm::angleAxis(3.14159265358979323846, glm::dvec3(0.0, 1.0, 0.0));
  }

  // Bones: every node, parents before children (depth first from the roots).
  const std::size_t node_count = model.nodes.size();
  std::vector<int> parent_of(node_count, -1);
  for (std::size_t n = 0; n < node_count; ++n) {
    for (int c : model.nodes[n].children) {
      if (c >= 0 && static_cast<std::size_t>(c) < node_count) {
        parent_of[static_cast<std::size_t>(c)] = static_cast<int>(n);
      }
    }
  }
  std::vector<int> bone_of(node_count, -1);
  std::set<std::string> used_names;
  const std::function<void(int)> visit = [&](int n) {
    if (bone_of[static_cast<std::size_t>(n)] >= 0) return;
    const tinygltf::Node& node = model.nodes[static_cast<std::size_t>(n)];
    Bone bone;
    bone.name = node.name.empty() ? "node_" + std::to_string(n) : node.name;
    while (!used_names.insert(bone.name).second) bone.name += "#" + std::to_string(n);
    const NodeRest rest = restOf(node);
    bone.rest_translation_m = rest.translation;
    bone.rest_rotation = rest.rotation;
    bone.rest_scale = rest.scale;
    const int parent = parent_of[static_cast<std::size_t>(n)];
    bone.parent = parent >= 0 ? bone_of[static_cast<std::size_t>(parent)] : -1;
    if (bone.parent < 0) {
      // The file's frame into the head frame at the roots.
      bone.rest_translation_m = out.head_from_model * bone.rest_translation_m;
      bone.rest_rotation = out.head_from_model * bone.rest_rotation;
    }
    bone_of[static_cast<std::size_t>(n)] = static_cast<int>(out.character.skeleton.bones.size());
    out.character.skeleton.bones.push_back(bone);
    out.bone_node.push_back(n);
    out.file_rest.push_back(rest);
    for (int c : node.children) {
      if (c >= 0 && static_cast<std::size_t>(c) < node_count) visit(c);
    }
  };
  for (std::size_t n = 0; n < node_count; ++n) {
    if (parent_of[n] < 0) visit(static_cast<int>(n));
  }
  const std::vector<glm::dmat4> rest_model = out.character.skeleton.restModelFromBone();

  // Materials: base colour and its texture's bytes.
  for (std::size_t m = 0; m < model.materials.size(); ++m) {
    const tinygltf::Material& src = model.materials[m];
    Material material;
    material.name = src.name.empty() ? "material_" + std::to_string(m) : src.name;
    const auto& f = src.pbrMetallicRoughness.baseColorFactor;
    if (f.size() == 4) material.base_color = {f[0], f[1], f[2], f[3]};
    material.roughness = src.pbrMetallicRoughness.roughnessFactor;
    const int texture = src.pbrMetallicRoughness.baseColorTexture.index;
    if (texture >= 0 && static_cast<std::size_t>(texture) < model.textures.size()) {
      const int source = model.textures[static_cast<std::size_t>(texture)].source;
      if (source >= 0 && static_cast<std::size_t>(source) < model.images.size()) {
        const tinygltf::Image& image = model.images[static_cast<std::size_t>(source)];
        material.base_color_image =
            !image.uri.empty()
                ? image.uri
                : (image.name.empty() ? "image " + std::to_string(source) : image.name);
        material.base_color_mime = image.mimeType;
        material.base_color_bytes = image.image;
        if (image.image.empty()) {
          out.notes.push_back("the texture '" + material.base_color_image + "' of material '" +
                              material.name +
                              "' is missing (not beside the file or not readable): the "
                              "character loads without it");
        }
      }
    }
    out.character.materials.push_back(std::move(material));
  }
  int fallback_material = -1;

  // Meshes: one part per triangle primitive, on every node that shows the mesh.
  std::vector<int> morph_mesh_of(model.meshes.size(), -1);
  for (std::size_t n = 0; n < node_count; ++n) {
    const tinygltf::Node& node = model.nodes[n];
    if (node.mesh < 0 || static_cast<std::size_t>(node.mesh) >= model.meshes.size()) continue;
    const tinygltf::Mesh& mesh = model.meshes[static_cast<std::size_t>(node.mesh)];
    const int node_bone = bone_of[n];
    const tinygltf::Skin* skin =
        node.skin >= 0 && static_cast<std::size_t>(node.skin) < model.skins.size()
            ? &model.skins[static_cast<std::size_t>(node.skin)]
            : nullptr;
    std::vector<glm::dmat4> joint_bind;  // model_from_mesh per joint: rest * inverse bind
    std::vector<int> joint_bone;
    if (skin != nullptr) {
      out.skinned = true;
      std::vector<float> ibm;
      if (skin->inverseBindMatrices >= 0) ibm = readFloats(model, skin->inverseBindMatrices, 16);
      for (std::size_t j = 0; j < skin->joints.size(); ++j) {
        const int bone = bone_of.at(static_cast<std::size_t>(skin->joints[j]));
        glm::dmat4 inverse_bind(1.0);
        if (ibm.size() >= (j + 1) * 16) {
          for (int k = 0; k < 16; ++k) glm::value_ptr(inverse_bind)[k] = ibm[j * 16 + k];
        }
        joint_bind.push_back(rest_model[static_cast<std::size_t>(bone)] * inverse_bind);
        joint_bone.push_back(bone);
      }
    }
    const std::string mesh_name =
        mesh.name.empty() ? "mesh_" + std::to_string(node.mesh) : mesh.name;
    std::vector<std::string> names = targetNames(mesh.extras);
    for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
      const tinygltf::Primitive& prim = mesh.primitives[p];
      const std::string part_name =
          mesh_name + (mesh.primitives.size() > 1 ? "/" + std::to_string(p) : "");
      if (prim.extensions.count("KHR_draco_mesh_compression") != 0) {
        out.notes.push_back("mesh '" + part_name + "' is Draco-compressed and left out");
        continue;
      }
      if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) {
        out.notes.push_back("mesh '" + part_name + "' is not made of triangles (mode " +
                            std::to_string(prim.mode) + ") and is left out");
        continue;
      }
      const auto position = prim.attributes.find("POSITION");
      if (position == prim.attributes.end() ||
          model.accessors.at(static_cast<std::size_t>(position->second)).bufferView < 0) {
        out.notes.push_back("mesh '" + part_name +
                            "' has no vertex positions here and is left out");
        continue;
      }
      if (names.empty()) names = targetNames(prim.extras);
      Part part;
      part.name = part_name;
      const std::vector<float> pos = readFloats(model, position->second, 3);
      const std::size_t count = pos.size() / 3;
      std::vector<float> nrm, uv, joints, weights;
      const auto attribute = [&](const char* name, int components) {
        const auto it = prim.attributes.find(name);
        return it == prim.attributes.end() ? std::vector<float>()
                                           : readFloats(model, it->second, components);
      };
      nrm = attribute("NORMAL", 3);
      uv = attribute("TEXCOORD_0", 2);
      if (skin != nullptr) {
        joints = attribute("JOINTS_0", 4);
        weights = attribute("WEIGHTS_0", 4);
      }
      std::vector<glm::dmat4> vertex_model(count, rest_model[static_cast<std::size_t>(node_bone)]);
      part.vertices.resize(count);
      for (std::size_t i = 0; i < count; ++i) {
        Vertex& v = part.vertices[i];
        bool bound = false;
        if (!joints.empty() && joints.size() >= (i + 1) * 4 && weights.size() >= (i + 1) * 4) {
          float sum = 0.0f;
          glm::dmat4 blend(0.0);
          for (int k = 0; k < 4; ++k) {
            const auto j = static_cast<std::size_t>(joints[i * 4 + k]);
            const float w = weights[i * 4 + k];
            if (w <= 0.0f || j >= joint_bone.size()) {
              v.joints[k] = 0;
              v.weights[k] = 0.0f;
              continue;
            }
            v.joints[k] = static_cast<std::uint16_t>(joint_bone[j]);
            v.weights[k] = w;
            blend += static_cast<double>(w) * joint_bind[j];
            sum += w;
          }
          if (sum > 0.0f) {
            for (float& w : v.weights) w /= sum;
            vertex_model[i] = blend / static_cast<double>(sum);
            bound = true;
          }
        }
        if (!bound) {
          v.joints = {static_cast<std::uint16_t>(node_bone), 0, 0, 0};
          v.weights = {1.0f, 0.0f, 0.0f, 0.0f};
        }
        const glm::dvec4 at(pos[i * 3], pos[i * 3 + 1], pos[i * 3 + 2], 1.0);
        v.position_m = glm::vec3(glm::dvec3(vertex_model[i] * at));
        glm::dvec3 normal(0.0, 0.0, 1.0);
        if (nrm.size() >= (i + 1) * 3) {
          normal =
              glm::dmat3(vertex_model[i]) * glm::dvec3(nrm[i * 3], nrm[i * 3 + 1], nrm[i * 3 + 2]);
        }
        const double length = glm::length(normal);
        v.normal = length > 1e-12 ? glm::vec3(normal / length) : glm::vec3(0.0f, 0.0f, 1.0f);
        if (uv.size() >= (i + 1) * 2) v.uv = {uv[i * 2], uv[i * 2 + 1]};
      }
      if (prim.indices >= 0) {
        const std::vector<std::uint32_t> indices = readIndices(model, prim.indices);
        for (std::size_t i = 0; i + 2 < indices.size(); i += 3) {
          if (indices[i] < count && indices[i + 1] < count && indices[i + 2] < count) {
            part.triangles.push_back({indices[i], indices[i + 1], indices[i + 2]});
          }
        }
      } else {
        for (std::uint32_t i = 0; i + 2 < count; i += 3)
          part.triangles.push_back({i, i + 1, i + 2});
      }
      for (std::size_t t = 0; t < prim.targets.size(); ++t) {
        MorphTarget morph;
        morph.name =
            t < names.size() && !names[t].empty() ? names[t] : "target_" + std::to_string(t);
        morph.position_deltas_m.assign(count, glm::vec3(0.0f));
        const auto tp = prim.targets[t].find("POSITION");
        if (tp != prim.targets[t].end()) {
          const std::vector<float> d = readFloats(model, tp->second, 3);
          for (std::size_t i = 0; i < count && d.size() >= (i + 1) * 3; ++i) {
            morph.position_deltas_m[i] = glm::vec3(
                glm::dmat3(vertex_model[i]) * glm::dvec3(d[i * 3], d[i * 3 + 1], d[i * 3 + 2]));
          }
        }
        part.morphs.push_back(std::move(morph));
      }
      int material = prim.material;
      if (material < 0 || static_cast<std::size_t>(material) >= out.character.materials.size()) {
        if (fallback_material < 0) {
          fallback_material = static_cast<int>(out.character.materials.size());
          out.character.materials.push_back(Material{"default"});
        }
        material = fallback_material;
      }
      part.material = material;
      out.character.parts.push_back(std::move(part));
    }
    std::size_t target_count = 0;
    for (const auto& prim : mesh.primitives)
      target_count = std::max(target_count, prim.targets.size());
    if (target_count > 0) {
      int& index = morph_mesh_of[static_cast<std::size_t>(node.mesh)];
      if (index < 0) {
        MorphMesh m;
        m.name = mesh_name;
        m.mesh = node.mesh;
        for (std::size_t t = 0; t < target_count; ++t) {
          m.targets.push_back(
              t < names.size() && !names[t].empty() ? names[t] : "target_" + std::to_string(t));
          m.default_weights.push_back(t < mesh.weights.size() ? static_cast<float>(mesh.weights[t])
                                                              : 0.0f);
        }
        index = static_cast<int>(out.morph_meshes.size());
        out.morph_meshes.push_back(std::move(m));
      }
      out.morph_meshes[static_cast<std::size_t>(index)].bones.push_back(node_bone);
    }
  }

  // VRM humanoid bones: 0.x lists {bone, node}, 1.0 maps bone -> {node}.
  const auto node_name = [&](int node) -> std::string {
    if (node < 0 || static_cast<std::size_t>(node) >= node_count) return {};
    return out.character.skeleton
        .bones[static_cast<std::size_t>(bone_of[static_cast<std::size_t>(node)])]
        .name;
  };
  if (const auto vrm = model.extensions.find("VRM"); vrm != model.extensions.end()) {
    const tinygltf::Value& bones = vrm->second.Get("humanoid").Get("humanBones");
    for (std::size_t i = 0; bones.IsArray() && i < bones.ArrayLen(); ++i) {
      const tinygltf::Value& b = bones.Get(static_cast<int>(i));
      if (b.Get("bone").IsString() && b.Get("node").IsNumber()) {
        out.humanoid[b.Get("bone").Get<std::string>()] =
            node_name(static_cast<int>(b.Get("node").GetNumberAsInt()));
      }
    }
  }
  if (const auto vrm = model.extensions.find("VRMC_vrm"); vrm != model.extensions.end()) {
    const tinygltf::Value& bones = vrm->second.Get("humanoid").Get("humanBones");
    if (bones.IsObject()) {
      for (const std::string& key : bones.Keys()) {
        const tinygltf::Value& node = bones.Get(key).Get("node");
        if (node.IsNumber()) out.humanoid[key] = node_name(static_cast<int>(node.GetNumberAsInt()));
      }
    }
  }

  finishImport(out, options);
  return out;
}

}  // namespace ilme::character
