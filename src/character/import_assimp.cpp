// FBX, Collada and the other formats assimp reads (import.hpp has the contract).
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <fstream>
#include <functional>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <map>

#include "character_import_support.hpp"
#include "ilme/character/import.hpp"

namespace ilme::character {

namespace {

glm::dmat4 toGlm(const aiMatrix4x4& m) {
  // assimp is row-major (a1..a4 the first row); glm is column-major.
  glm::dmat4 out;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) out[c][r] = m[static_cast<unsigned>(r)][static_cast<unsigned>(c)];
  }
  return out;
}

// FBX's axis system (UpAxis, FrontAxis and their signs) into +Y up, +Z front, and its unit
// (UnitScaleFactor: centimetres per file unit) into metres.
glm::dmat4 fbxHeadFromFile(const aiScene& scene, std::vector<std::string>& notes) {
  const aiMetadata* meta = scene.mMetaData;
  if (meta == nullptr) return glm::dmat4(1.0);
  int up = 1, up_sign = 1, front = 2, front_sign = 1, coord = 0, coord_sign = 1;
  double unit_cm = 1.0;
  meta->Get("UpAxis", up);
  meta->Get("UpAxisSign", up_sign);
  meta->Get("FrontAxis", front);
  meta->Get("FrontAxisSign", front_sign);
  meta->Get("CoordAxis", coord);
  meta->Get("CoordAxisSign", coord_sign);
  float unit_f = 1.0f;
  if (meta->Get("UnitScaleFactor", unit_f))
    unit_cm = unit_f;
  else
    meta->Get("UnitScaleFactor", unit_cm);
  if (up < 0 || up > 2 || front < 0 || front > 2 || coord < 0 || coord > 2 || up == front ||
      up == coord || front == coord) {
    notes.push_back("its FBX axis system is inconsistent; the axes are taken as they are");
    up = 1, front = 2, coord = 0, up_sign = front_sign = coord_sign = 1;
  }
  glm::dmat4 m(0.0);
  m[3][3] = 1.0;
  // Column = file axis, row = head axis: file coord -> X, up -> Y, front -> Z.
  m[coord][0] = coord_sign;
  m[up][1] = up_sign;
  m[front][2] = front_sign;
  const double scale = unit_cm / 100.0;
  return glm::scale(glm::dmat4(1.0), glm::dvec3(scale)) * m;
}

// The file's animations on the skeleton's bones. Only the root's keys need converting (the
// children's local transforms stay in the file's units under the converted root); a root key
// keeps the root's rest for the parts it does not key. Scale keys are left out: the export writes
// bones without scale.
void readFileAnimations(const aiScene& scene, const std::map<std::string, int>& bone_by_name,
                        const glm::dmat4& head_from_file, LoadedCharacter& out) {
  for (unsigned a = 0; a < scene.mNumAnimations; ++a) {
    const aiAnimation& source = *scene.mAnimations[a];
    const double ticks_per_s = source.mTicksPerSecond > 0.0 ? source.mTicksPerSecond : 25.0;
    FileAnimation animation;
    animation.name =
        source.mName.length > 0 ? source.mName.C_Str() : "animation_" + std::to_string(a);
    for (unsigned c = 0; c < source.mNumChannels; ++c) {
      const aiNodeAnim& keys = *source.mChannels[c];
      const auto bone = bone_by_name.find(keys.mNodeName.C_Str());
      if (bone == bone_by_name.end()) continue;
      FileAnimation::Channel channel;
      channel.bone = bone->second;
      const Bone& rest = out.character.skeleton.bones[static_cast<std::size_t>(bone->second)];
      const bool root = rest.parent < 0;
      const NodeRest file_rest = out.file_rest[static_cast<std::size_t>(bone->second)];
      const auto convert = [&](const glm::dvec3& t, const glm::dquat& r) {
        return decompose(head_from_file * glm::translate(glm::dmat4(1.0), t) * glm::mat4_cast(r) *
                         glm::scale(glm::dmat4(1.0), file_rest.scale));
      };
      for (unsigned k = 0; k < keys.mNumPositionKeys; ++k) {
        const aiVectorKey& key = keys.mPositionKeys[k];
        glm::dvec3 t(key.mValue.x, key.mValue.y, key.mValue.z);
        if (root) t = convert(t, file_rest.rotation).translation;
        channel.translation_times_s.push_back(key.mTime / ticks_per_s);
        channel.translations.push_back(t);
      }
      for (unsigned k = 0; k < keys.mNumRotationKeys; ++k) {
        const aiQuatKey& key = keys.mRotationKeys[k];
        glm::dquat r(key.mValue.w, key.mValue.x, key.mValue.y, key.mValue.z);
        if (root) r = convert(file_rest.translation, r).rotation;
        channel.rotation_times_s.push_back(key.mTime / ticks_per_s);
        channel.rotations.push_back(glm::normalize(r));
      }
      if (!channel.translations.empty() || !channel.rotations.empty()) {
        animation.channels.push_back(std::move(channel));
      }
    }
    if (!animation.channels.empty()) out.file_animations.push_back(std::move(animation));
  }
}

}  // namespace

LoadedCharacter loadAssimpCharacter(const std::filesystem::path& path,
                                    const ImportOptions& options) {
  const std::string file = path.string();
  Assimp::Importer importer;
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
  const aiScene* scene = importer.ReadFile(
      file, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_LimitBoneWeights |
                aiProcess_GenNormals | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw InputError(file + ": not a readable model (" + importer.GetErrorString() +
                     "); give a .glb, .gltf, .vrm, .fbx or .dae file");
  }
  LoadedCharacter out;
  out.path = path;
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  out.format = ext == ".fbx" ? CharacterFormat::fbx
                             : (ext == ".dae" ? CharacterFormat::collada : CharacterFormat::other);
  out.character.name = path.stem().string();
  out.animations = scene->mNumAnimations;
  out.images = scene->mNumTextures;
  const glm::dmat4 head_from_file =
      out.format == CharacterFormat::fbx ? fbxHeadFromFile(*scene, out.notes) : glm::dmat4(1.0);

  // Bones: every node, depth first; the root carries the axis and unit conversion.
  std::map<const aiNode*, int> bone_of;
  std::map<std::string, int> bone_by_name;
  std::vector<const aiNode*> nodes;
  const std::function<void(const aiNode*, int)> visit = [&](const aiNode* node, int parent) {
    Bone bone;
    bone.name =
        node->mName.length > 0 ? node->mName.C_Str() : "node_" + std::to_string(nodes.size());
    while (bone_by_name.count(bone.name) != 0) bone.name += "#" + std::to_string(nodes.size());
    glm::dmat4 local = toGlm(node->mTransformation);
    const NodeRest file_rest = decompose(local);
    if (parent < 0) local = head_from_file * local;
    const NodeRest rest = decompose(local);
    bone.rest_translation_m = rest.translation;
    bone.rest_rotation = rest.rotation;
    bone.rest_scale = rest.scale;
    bone.parent = parent;
    const int index = static_cast<int>(out.character.skeleton.bones.size());
    bone_of[node] = index;
    bone_by_name[bone.name] = index;
    out.character.skeleton.bones.push_back(bone);
    out.bone_node.push_back(-1);
    out.file_rest.push_back(file_rest);
    nodes.push_back(node);
    for (unsigned c = 0; c < node->mNumChildren; ++c) visit(node->mChildren[c], index);
  };
  visit(scene->mRootNode, -1);
  const std::vector<glm::dmat4> rest_model = out.character.skeleton.restModelFromBone();

  const std::filesystem::path folder = path.parent_path();
  for (unsigned m = 0; m < scene->mNumMaterials; ++m) {
    const aiMaterial* src = scene->mMaterials[m];
    Material material;
    aiString name;
    material.name = src->Get(AI_MATKEY_NAME, name) == AI_SUCCESS && name.length > 0
                        ? name.C_Str()
                        : "material_" + std::to_string(m);
    aiColor4D colour;
    if (src->Get(AI_MATKEY_BASE_COLOR, colour) == AI_SUCCESS ||
        src->Get(AI_MATKEY_COLOR_DIFFUSE, colour) == AI_SUCCESS) {
      material.base_color = {colour.r, colour.g, colour.b, colour.a};
    }
    aiString texture;
    if (src->GetTexture(aiTextureType_BASE_COLOR, 0, &texture) == AI_SUCCESS ||
        src->GetTexture(aiTextureType_DIFFUSE, 0, &texture) == AI_SUCCESS) {
      material.base_color_image = texture.C_Str();
      if (const aiTexture* embedded = scene->GetEmbeddedTexture(texture.C_Str())) {
        if (embedded->mHeight == 0) {
          const auto* bytes = reinterpret_cast<const std::uint8_t*>(embedded->pcData);
          material.base_color_bytes.assign(bytes, bytes + embedded->mWidth);
          material.base_color_mime = std::string("image/") + embedded->achFormatHint;
        }
      } else {
        std::string relative = texture.C_Str();
        std::replace(relative.begin(), relative.end(), '\\', '/');
        std::filesystem::path image = folder / relative;
        if (!std::filesystem::exists(image))
          image = folder / std::filesystem::path(relative).filename();
        std::ifstream in(image, std::ios::binary);
        if (in) {
          material.base_color_bytes.assign(std::istreambuf_iterator<char>(in), {});
          const std::string e = image.extension().string();
          material.base_color_mime =
              (e == ".jpg" || e == ".jpeg" || e == ".JPG") ? "image/jpeg" : "image/png";
        }
      }
      if (material.base_color_bytes.empty()) {
        out.notes.push_back("the texture '" + material.base_color_image + "' of material '" +
                            material.name +
                            "' is missing (not beside the file or not readable): the character "
                            "loads without it");
      }
    }
    out.character.materials.push_back(std::move(material));
  }

  for (std::size_t n = 0; n < nodes.size(); ++n) {
    const aiNode* node = nodes[n];
    for (unsigned k = 0; k < node->mNumMeshes; ++k) {
      const aiMesh* mesh = scene->mMeshes[node->mMeshes[k]];
      const std::string mesh_name =
          mesh->mName.length > 0 ? mesh->mName.C_Str() : "mesh_" + std::to_string(node->mMeshes[k]);
      if ((mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) == 0) {
        out.notes.push_back("mesh '" + mesh_name + "' has no triangles and is left out");
        continue;
      }
      Part part;
      part.name = mesh_name;
      part.material = static_cast<int>(mesh->mMaterialIndex);
      const std::size_t count = mesh->mNumVertices;
      part.vertices.resize(count);
      // Skin weights (assimp keeps at most four per vertex with LimitBoneWeights).
      std::vector<std::vector<std::pair<float, int>>> influences(count);  // (weight, bind)
      std::vector<glm::dmat4> bind;  // model_from_mesh per mesh bone: rest * offset
      std::vector<int> bind_bone;
      for (unsigned b = 0; b < mesh->mNumBones; ++b) {
        const aiBone* bone = mesh->mBones[b];
        const auto it = bone_by_name.find(bone->mName.C_Str());
        if (it == bone_by_name.end()) continue;
        out.skinned = true;
        for (unsigned w = 0; w < bone->mNumWeights; ++w) {
          const aiVertexWeight& vw = bone->mWeights[w];
          if (vw.mVertexId < count && vw.mWeight > 0.0f) {
            influences[vw.mVertexId].push_back({vw.mWeight, static_cast<int>(bind.size())});
          }
        }
        bind.push_back(rest_model[static_cast<std::size_t>(it->second)] *
                       toGlm(bone->mOffsetMatrix));
        bind_bone.push_back(it->second);
      }
      std::vector<glm::dmat4> vertex_model(count, rest_model[n]);
      for (std::size_t i = 0; i < count; ++i) {
        Vertex& v = part.vertices[i];
        auto& list = influences[i];
        std::sort(list.begin(), list.end(),
                  [](const auto& a, const auto& b) { return a.first > b.first; });
        if (list.size() > 4) list.resize(4);
        float sum = 0.0f;
        for (const auto& [w, b] : list) sum += w;
        if (sum > 0.0f) {
          glm::dmat4 blend(0.0);
          v.joints = {0, 0, 0, 0};
          v.weights = {0.0f, 0.0f, 0.0f, 0.0f};
          for (std::size_t slot = 0; slot < list.size(); ++slot) {
            v.joints[slot] =
                static_cast<std::uint16_t>(bind_bone[static_cast<std::size_t>(list[slot].second)]);
            v.weights[slot] = list[slot].first / sum;
            blend += static_cast<double>(v.weights[slot]) *
                     bind[static_cast<std::size_t>(list[slot].second)];
          }
          vertex_model[i] = blend;
        } else {
          v.joints = {static_cast<std::uint16_t>(n), 0, 0, 0};
          v.weights = {1.0f, 0.0f, 0.0f, 0.0f};
        }
        const aiVector3D& p = mesh->mVertices[i];
        v.position_m = glm::vec3(glm::dvec3(vertex_model[i] * glm::dvec4(p.x, p.y, p.z, 1.0)));
        glm::dvec3 normal(0.0, 0.0, 1.0);
        if (mesh->mNormals != nullptr) {
          const aiVector3D& q = mesh->mNormals[i];
          normal = glm::dmat3(vertex_model[i]) * glm::dvec3(q.x, q.y, q.z);
        }
        const double length = glm::length(normal);
        v.normal = length > 1e-12 ? glm::vec3(normal / length) : glm::vec3(0.0f, 0.0f, 1.0f);
        if (mesh->mTextureCoords[0] != nullptr) {
          v.uv = {mesh->mTextureCoords[0][i].x, 1.0f - mesh->mTextureCoords[0][i].y};
        }
      }
      for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
        const aiFace& face = mesh->mFaces[f];
        if (face.mNumIndices == 3 && face.mIndices[0] < count && face.mIndices[1] < count &&
            face.mIndices[2] < count) {
          part.triangles.push_back({face.mIndices[0], face.mIndices[1], face.mIndices[2]});
        }
      }
      // Morph targets: assimp keeps each one's full positions; Ilme keeps offsets.
      MorphMesh morphs;
      morphs.name = mesh_name;
      morphs.mesh = static_cast<int>(node->mMeshes[k]);
      morphs.bones.push_back(static_cast<int>(n));
      for (unsigned a = 0; a < mesh->mNumAnimMeshes; ++a) {
        const aiAnimMesh* anim = mesh->mAnimMeshes[a];
        MorphTarget morph;
        morph.name = anim->mName.length > 0 ? anim->mName.C_Str() : "target_" + std::to_string(a);
        morph.position_deltas_m.assign(count, glm::vec3(0.0f));
        if (anim->mVertices != nullptr && anim->mNumVertices == count) {
          for (std::size_t i = 0; i < count; ++i) {
            const aiVector3D d = anim->mVertices[i] - mesh->mVertices[i];
            morph.position_deltas_m[i] =
                glm::vec3(glm::dmat3(vertex_model[i]) * glm::dvec3(d.x, d.y, d.z));
          }
        }
        morphs.targets.push_back(morph.name);
        morphs.default_weights.push_back(0.0f);
        part.morphs.push_back(std::move(morph));
      }
      if (!morphs.targets.empty()) out.morph_meshes.push_back(std::move(morphs));
      if (part.material < 0 || part.material >= static_cast<int>(out.character.materials.size())) {
        part.material = 0;
        if (out.character.materials.empty()) out.character.materials.push_back(Material{"default"});
      }
      out.character.parts.push_back(std::move(part));
    }
  }
  readFileAnimations(*scene, bone_by_name, head_from_file, out);
  finishImport(out, options);
  return out;
}

}  // namespace ilme::character
