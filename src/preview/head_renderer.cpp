#include "ilme/preview/head_renderer.hpp"

#include <irrlicht/irrlicht.h>

#include <csignal>
#include <cstdio>
#include <functional>
#include <glm/common.hpp>
#include <glm/gtc/quaternion.hpp>
#include <unordered_map>
#include <unordered_set>

#include "ilme/character/b3d.hpp"
#include "ilme/character/default_head.hpp"
#include "ilme/character/left_handed.hpp"

namespace ilme::preview {

namespace {

using namespace irr;

core::vector3df toIrr(const glm::dvec3& head_frame) {
  const glm::dvec3 p = character::leftHandedFromHead(head_frame);
  return {static_cast<f32>(p.x), static_cast<f32>(p.y), static_cast<f32>(p.z)};
}

// Irrlicht's matrices act on row vectors (v * M): row i is the image of axis i. glm's column i is
// the image of axis i. So M[4 * i + j] = m[i][j].
glm::dmat3 fromIrrMatrix(const core::matrix4& m) {
  glm::dmat3 out;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out[i][j] = m[4 * i + j];
  }
  return out;
}

core::matrix4 toIrrMatrix(const glm::dmat3& m) {
  core::matrix4 out;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out[4 * i + j] = static_cast<f32>(m[i][j]);
  }
  return out;
}

// Creates the console device with Burning's Video; restores the SIGINT / SIGTERM handlers that
// Irrlicht's console device replaces with its own (which only close the device).
IrrlichtDevice* createOffscreenDevice(int width, int height, std::FILE* sink) {
  struct sigaction old_int {
  }, old_term{};
  sigaction(SIGINT, nullptr, &old_int);
  sigaction(SIGTERM, nullptr, &old_term);
  SIrrlichtCreationParameters params;
  params.DriverType = video::EDT_BURNINGSVIDEO;
  params.DeviceType = EIDT_CONSOLE;
  params.WindowSize = core::dimension2d<u32>(static_cast<u32>(width), static_cast<u32>(height));
  params.Bits = 32;
  params.WindowId = sink;
  params.LoggingLevel = ELL_NONE;
  IrrlichtDevice* device = createDeviceEx(params);
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  return device;
}

}  // namespace

Status RenderOptions::validate() const {
  if (width_px < 16 || width_px > 4096 || height_px < 16 || height_px > 4096) {
    return Status::invalid("size is " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                           ", must be 16 to 4096 on each side");
  }
  if (!(vertical_fov_deg > 1.0 && vertical_fov_deg < 170.0)) {
    return Status::invalid("vertical_fov_deg is " + std::to_string(vertical_fov_deg) +
                           ", must be between 1 and 170 (default 30)");
  }
  if (glm::length(camera_position_m - camera_target_m) < 1e-6) {
    return Status::invalid("camera_position_m and camera_target_m coincide");
  }
  return Status::ok();
}

struct HeadRenderer::Impl {
  RenderOptions options;
  std::FILE* sink = nullptr;
  IrrlichtDevice* device = nullptr;
  scene::ISkinnedMesh* mesh = nullptr;
  scene::IAnimatedMeshSceneNode* node = nullptr;
  std::string source;
  struct Rest {
    glm::dvec3 position;  // Irrlicht frame
    glm::dmat3 rotation;
  };
  std::vector<Rest> rest;  // per joint
  std::vector<int> bound;  // pose slot -> joint index
  scene::ICameraSceneNode* camera = nullptr;
  std::array<scene::ILightSceneNode*, 2> lights{};

  // A Character drawn by CPU skinning (the third constructor): its mesh is Irrlicht's plain mesh,
  // rewritten from the pose and the active morph weights before a render that follows a change.
  std::unique_ptr<character::Character> character;
  scene::SMesh* cpu_mesh = nullptr;
  struct Chunk {  // one mesh buffer: Irrlicht's indices are 16 bits, so a large part is cut up
    std::size_t part = 0;
    std::vector<std::uint32_t> vertices;  // buffer vertex -> part vertex
    scene::SMeshBuffer* buffer = nullptr;
  };
  std::vector<Chunk> chunks;
  struct SparseMorph {  // the vertices a morph target moves, and by how much
    std::string name;
    std::vector<std::uint32_t> index;
    std::vector<glm::vec3> position;
    std::vector<glm::vec3> normal;  // empty when the target has no normal deltas
  };
  std::vector<std::vector<SparseMorph>> part_morphs;
  std::vector<glm::dmat4> model_from_rest;  // inverse bind, per bone
  character::Pose cpu_pose;                 // per skeleton bone
  std::vector<std::pair<std::string, float>> weights;
  std::vector<std::uint8_t> focus;  // per part vertex (flattened): counts for bounds()
  std::vector<std::string> notes;
  bool dirty = true;
  std::vector<std::vector<glm::vec3>> scratch_p, scratch_n;

  scene::IMesh* drawn() const {
    return cpu_mesh != nullptr ? static_cast<scene::IMesh*>(cpu_mesh) : mesh;
  }

  ~Impl() {
    if (cpu_mesh != nullptr) cpu_mesh->drop();
    if (device != nullptr) {
      device->closeDevice();
      device->drop();
    }
    if (sink != nullptr) std::fclose(sink);
  }

  void createDevice() {
    throwIfInvalid(options.validate(), "render options");
    sink = std::fopen("/dev/null", "w");
    device = createOffscreenDevice(options.width_px, options.height_px, sink);
    if (device == nullptr) throw InputError("Irrlicht could not create its software renderer");
  }

  void open(const std::function<scene::IAnimatedMesh*(scene::ISceneManager*)>& load) {
    createDevice();
    scene::ISceneManager* scene = device->getSceneManager();
    scene::IAnimatedMesh* loaded = load(scene);
    if (loaded == nullptr) {
      throw InputError(source +
                       ": Irrlicht cannot load this model; give a skinned .b3d, .x or "
                       ".ms3d file");
    }
    if (loaded->getMeshType() != scene::EAMT_SKINNED) {
      throw InputError(source + ": the model has no skeleton; give a skinned model");
    }
    mesh = static_cast<scene::ISkinnedMesh*>(loaded);
    if (mesh->getJointCount() == 0) {
      throw InputError(source + ": the model has no joints; give a skinned model");
    }
    node = scene->addAnimatedMeshSceneNode(mesh);
    node->setJointMode(scene::EJUOR_CONTROL);
    node->setAnimationSpeed(0.0f);
    for (u32 i = 0; i < node->getMaterialCount(); ++i) {
      video::SMaterial& material = node->getMaterial(i);
      material.Lighting = true;
      material.NormalizeNormals = true;
    }
    const auto& joints = mesh->getAllJoints();
    for (u32 i = 0; i < joints.size(); ++i) {
      rest.push_back({glm::dvec3(joints[i]->LocalMatrix.getTranslation().X,
                                 joints[i]->LocalMatrix.getTranslation().Y,
                                 joints[i]->LocalMatrix.getTranslation().Z),
                      fromIrrMatrix(joints[i]->LocalMatrix)});
    }

    addLightsAndCamera();
    for (std::size_t j = 0; j < rest.size(); ++j) setJoint(static_cast<int>(j), {});
  }

  void addLightsAndCamera() {
    scene::ISceneManager* scene = device->getSceneManager();
    scene->setAmbientLight(video::SColorf(0.16f, 0.16f, 0.18f));
    // A key light above and to the camera's right (the actor's left), and a dim cool fill from the
    // other side; a large radius keeps their strength even over the head.
    lights[0] = scene->addLightSceneNode(nullptr, toIrr({0.7, 0.9, 1.1}),
                                         video::SColorf(0.62f, 0.6f, 0.56f), 100.0f);
    lights[1] = scene->addLightSceneNode(nullptr, toIrr({-1.0, 0.1, 0.6}),
                                         video::SColorf(0.18f, 0.2f, 0.25f), 100.0f);
    camera = scene->addCameraSceneNode(nullptr, toIrr(options.camera_position_m),
                                       toIrr(options.camera_target_m));
    camera->setFOV(static_cast<f32>(options.vertical_fov_deg * 3.14159265358979 / 180.0));
    camera->setAspectRatio(static_cast<f32>(options.width_px) / options.height_px);
    camera->setNearValue(0.01f);
    camera->setFarValue(10.0f);
  }

  // The Character's parts as 16-bit mesh buffers, its textures decoded by Irrlicht.
  void openCharacter(const character::Character& source, const std::string& focus_bone) {
    throwIfInvalid(source.validate(), source.name);
    if (source.parts.empty() || source.vertexCount() == 0) {
      throw InputError(source.name + ": the character has no mesh to draw");
    }
    character = std::make_unique<character::Character>(source);
    createDevice();
    scene::ISceneManager* scene = device->getSceneManager();
    video::IVideoDriver* driver = device->getVideoDriver();
    const character::Character& c = *character;

    std::vector<video::ITexture*> textures(c.materials.size(), nullptr);
    for (std::size_t m = 0; m < c.materials.size(); ++m) {
      const character::Material& material = c.materials[m];
      if (material.base_color_bytes.empty()) continue;
      const std::string name = "ilme_texture_" + std::to_string(m) +
                               (material.base_color_mime == "image/jpeg" ? ".jpg" : ".png");
      io::IReadFile* file = scene->getFileSystem()->createMemoryReadFile(
          const_cast<std::uint8_t*>(material.base_color_bytes.data()),
          static_cast<s32>(material.base_color_bytes.size()), name.c_str(), false);
      textures[m] = driver->getTexture(file);
      file->drop();
      if (textures[m] == nullptr) {
        notes.push_back("material '" + material.name + "': its base-colour texture (" +
                        material.base_color_mime + ") did not decode; drawn in its colour");
      }
    }

    cpu_mesh = new scene::SMesh();
    constexpr std::size_t kMaxBufferVertices = 65535;
    for (std::size_t p = 0; p < c.parts.size(); ++p) {
      const character::Part& part = c.parts[p];
      const character::Material* material =
          part.material >= 0 && static_cast<std::size_t>(part.material) < c.materials.size()
              ? &c.materials[static_cast<std::size_t>(part.material)]
              : nullptr;
      const glm::dvec4 colour = material != nullptr ? material->base_color : glm::dvec4(0.8);
      const video::SColor vertex_colour =
          video::SColorf(static_cast<f32>(colour.r), static_cast<f32>(colour.g),
                         static_cast<f32>(colour.b), static_cast<f32>(colour.a))
              .toSColor();
      std::unordered_map<std::uint32_t, u16> local;
      Chunk chunk;
      chunk.part = p;
      const auto flush = [&] {
        if (chunk.buffer == nullptr) return;
        chunk.buffer->recalculateBoundingBox();
        cpu_mesh->addMeshBuffer(chunk.buffer);
        chunk.buffer->drop();  // the mesh holds it
        chunks.push_back(std::move(chunk));
        chunk = Chunk{};
        chunk.part = p;
        local.clear();
      };
      for (const auto& triangle : part.triangles) {
        if (chunk.buffer != nullptr && chunk.vertices.size() + 3 > kMaxBufferVertices) flush();
        if (chunk.buffer == nullptr) {
          chunk.buffer = new scene::SMeshBuffer();
          video::SMaterial& m = chunk.buffer->Material;
          m.Lighting = true;
          m.NormalizeNormals = false;  // update() writes unit normals
          m.BackfaceCulling = true;
          // The material's colour lights as the .b3d brush of the default head does.
          m.ColorMaterial = video::ECM_NONE;
          m.DiffuseColor = vertex_colour;
          m.AmbientColor = vertex_colour;
          if (material != nullptr && textures[static_cast<std::size_t>(part.material)]) {
            m.setTexture(0, textures[static_cast<std::size_t>(part.material)]);
          }
        }
        // Reversed: Irrlicht's front faces are clockwise (left_handed.hpp).
        for (int k : {0, 2, 1}) {
          const std::uint32_t v = triangle[static_cast<std::size_t>(k)];
          auto [it, added] = local.emplace(v, static_cast<u16>(chunk.vertices.size()));
          if (added) {
            const character::Vertex& vertex = part.vertices[v];
            video::S3DVertex out;
            out.Color = video::SColor(255, 255, 255, 255);
            out.TCoords = core::vector2df(vertex.uv.x, vertex.uv.y);
            chunk.buffer->Vertices.push_back(out);
            chunk.vertices.push_back(v);
          }
          chunk.buffer->Indices.push_back(it->second);
        }
      }
      flush();
    }
    if (chunks.empty()) throw InputError(c.name + ": the character has no triangles to draw");

    part_morphs.resize(c.parts.size());
    for (std::size_t p = 0; p < c.parts.size(); ++p) {
      for (const character::MorphTarget& morph : c.parts[p].morphs) {
        SparseMorph sparse;
        sparse.name = morph.name;
        const bool normals = morph.normal_deltas.size() == morph.position_deltas_m.size();
        for (std::size_t i = 0; i < morph.position_deltas_m.size(); ++i) {
          const glm::vec3 dn = normals ? morph.normal_deltas[i] : glm::vec3(0.0f);
          if (morph.position_deltas_m[i] == glm::vec3(0.0f) && dn == glm::vec3(0.0f)) continue;
          sparse.index.push_back(static_cast<std::uint32_t>(i));
          sparse.position.push_back(morph.position_deltas_m[i]);
          if (normals) sparse.normal.push_back(dn);
        }
        part_morphs[p].push_back(std::move(sparse));
      }
    }
    const std::vector<glm::dmat4> rest_model = c.skeleton.restModelFromBone();
    for (const glm::dmat4& m : rest_model) model_from_rest.push_back(glm::inverse(m));
    cpu_pose.bones.assign(c.skeleton.bones.size(), character::BonePose{});

    // bounds() looks at the vertices whose strongest bone is the focus bone or below it.
    std::vector<bool> in_focus(c.skeleton.bones.size(), false);
    if (const auto f = c.skeleton.find(focus_bone); f && !focus_bone.empty()) {
      for (std::size_t b = 0; b < c.skeleton.bones.size(); ++b) {
        const int parent = c.skeleton.bones[b].parent;
        in_focus[b] = static_cast<int>(b) == *f ||
                      (parent >= 0 && in_focus[static_cast<std::size_t>(parent)]);
      }
    }
    bool any_focus = false;
    for (const character::Part& part : c.parts) {
      for (const character::Vertex& v : part.vertices) {
        int strongest = 0;
        for (int k = 1; k < 4; ++k) {
          if (v.weights[static_cast<std::size_t>(k)] >
              v.weights[static_cast<std::size_t>(strongest)])
            strongest = k;
        }
        const bool inside = in_focus[v.joints[static_cast<std::size_t>(strongest)]];
        focus.push_back(inside ? 1 : 0);
        any_focus = any_focus || inside;
      }
    }
    if (!any_focus) std::fill(focus.begin(), focus.end(), std::uint8_t{1});

    scene::IMeshSceneNode* cpu_node = scene->addMeshSceneNode(cpu_mesh);
    cpu_node->setAutomaticCulling(scene::EAC_OFF);  // the mesh moves under its bounding box
    addLightsAndCamera();
    update();
    // The lights sit about the focus as they sit about the default head (0.2 m across).
    const auto [low, high] = boundsOfFocus();
    const glm::dvec3 centre = 0.5 * (low + high);
    const double scale = std::max(1e-3, glm::length(high - low)) / 0.2;
    lights[0]->setPosition(toIrr(centre + scale * glm::dvec3(0.7, 0.9, 1.1)));
    lights[1]->setPosition(toIrr(centre + scale * glm::dvec3(-1.0, 0.1, 0.6)));
    lights[0]->setRadius(static_cast<f32>(100.0 * std::max(1.0, scale)));
    lights[1]->setRadius(static_cast<f32>(100.0 * std::max(1.0, scale)));
  }

  // Morphs (only the non-zero weights), then linear blend skinning, into the mesh buffers.
  void update() {
    if (!dirty || !character) return;
    const character::Character& c = *character;
    const std::vector<glm::dmat4> posed = character::posedModelFromBone(c.skeleton, cpu_pose);
    std::vector<glm::mat4> skin(posed.size());
    for (std::size_t b = 0; b < posed.size(); ++b)
      skin[b] = glm::mat4(posed[b] * model_from_rest[b]);
    scratch_p.resize(c.parts.size());
    scratch_n.resize(c.parts.size());
    for (std::size_t p = 0; p < c.parts.size(); ++p) {
      const character::Part& part = c.parts[p];
      std::vector<glm::vec3>& pos = scratch_p[p];
      std::vector<glm::vec3>& nrm = scratch_n[p];
      pos.resize(part.vertices.size());
      nrm.resize(part.vertices.size());
      for (std::size_t i = 0; i < part.vertices.size(); ++i) {
        pos[i] = part.vertices[i].position_m;
        nrm[i] = part.vertices[i].normal;
      }
      for (const auto& [name, weight] : weights) {
        if (weight == 0.0f) continue;
        for (const SparseMorph& morph : part_morphs[p]) {
          if (morph.name != name) continue;
          for (std::size_t k = 0; k < morph.index.size(); ++k) {
            pos[morph.index[k]] += weight * morph.position[k];
          }
          for (std::size_t k = 0; k < morph.normal.size(); ++k) {
            nrm[morph.index[k]] += weight * morph.normal[k];
          }
        }
      }
      for (std::size_t i = 0; i < part.vertices.size(); ++i) {
        const character::Vertex& v = part.vertices[i];
        glm::mat4 m = v.weights[0] * skin[v.joints[0]];
        for (std::size_t k = 1; k < 4; ++k) {
          if (v.weights[k] > 0.0f) m += v.weights[k] * skin[v.joints[k]];
        }
        pos[i] = glm::vec3(m * glm::vec4(pos[i], 1.0f));
        const glm::vec3 n = glm::mat3(m) * nrm[i];
        const float length = glm::length(n);
        nrm[i] = length > 0.0f ? n / length : part.vertices[i].normal;
      }
    }
    for (Chunk& chunk : chunks) {
      const std::vector<glm::vec3>& pos = scratch_p[chunk.part];
      const std::vector<glm::vec3>& nrm = scratch_n[chunk.part];
      for (std::size_t i = 0; i < chunk.vertices.size(); ++i) {
        video::S3DVertex& out = chunk.buffer->Vertices[static_cast<u32>(i)];
        const glm::vec3 p = character::leftHandedFromHead(pos[chunk.vertices[i]]);
        const glm::vec3 n = character::leftHandedFromHead(nrm[chunk.vertices[i]]);
        out.Pos.set(p.x, p.y, p.z);
        out.Normal.set(n.x, n.y, n.z);
      }
      chunk.buffer->recalculateBoundingBox();
      chunk.buffer->setDirty(scene::EBT_VERTEX);
    }
    cpu_mesh->recalculateBoundingBox();
    dirty = false;
  }

  // {min, max} in the head frame of the focus vertices as last updated (all for a model file).
  std::array<glm::dvec3, 2> boundsOfFocus() const {
    glm::dvec3 low(1e30);
    glm::dvec3 high(-1e30);
    if (character) {
      std::size_t first = 0;
      for (std::size_t p = 0; p < scratch_p.size(); ++p) {
        for (std::size_t i = 0; i < scratch_p[p].size(); ++i) {
          if (!focus[first + i]) continue;
          low = glm::min(low, glm::dvec3(scratch_p[p][i]));
          high = glm::max(high, glm::dvec3(scratch_p[p][i]));
        }
        first += scratch_p[p].size();
      }
    } else {
      scene::IMesh* m = drawn();
      for (u32 b = 0; b < m->getMeshBufferCount(); ++b) {
        scene::IMeshBuffer* mb = m->getMeshBuffer(b);
        for (u32 i = 0; i < mb->getVertexCount(); ++i) {
          const core::vector3df q = mb->getPosition(i);
          const glm::dvec3 p = character::leftHandedFromHead(glm::dvec3(q.X, q.Y, q.Z));
          low = glm::min(low, p);
          high = glm::max(high, p);
        }
      }
    }
    if (low.x > high.x) return {glm::dvec3(0.0), glm::dvec3(0.0)};
    return {low, high};
  }

  void setJoint(int joint, const character::BonePose& pose) {
    if (character) {
      cpu_pose.bones[static_cast<std::size_t>(joint)] = pose;
      dirty = true;
      return;
    }
    // Relative to rest: rotation rest * delta, translation rest + delta (both converted once).
    const glm::dquat delta = character::leftHandedFromHead(glm::normalize(pose.rotation));
    const glm::dvec3 offset = character::leftHandedFromHead(pose.translation_m);
    const glm::dmat3 rotation = rest[joint].rotation * glm::mat3_cast(delta);
    scene::IBoneSceneNode* bone = node->getJointNode(static_cast<u32>(joint));
    const glm::dvec3 position = rest[joint].position + offset;
    bone->setPosition(core::vector3df(static_cast<f32>(position.x), static_cast<f32>(position.y),
                                      static_cast<f32>(position.z)));
    bone->setRotation(toIrrMatrix(rotation).getRotationDegrees());
  }
};

HeadRenderer::HeadRenderer(const RenderOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->source = "the default head";
  impl_->open([](scene::ISceneManager* scene) -> scene::IAnimatedMesh* {
    // The in-memory file must outlive the load only; getMesh copies what it needs.
    std::vector<std::uint8_t> bytes = character::encodeB3d(character::makeDefaultHead());
    io::IReadFile* file = scene->getFileSystem()->createMemoryReadFile(
        bytes.data(), static_cast<s32>(bytes.size()), "default_head.b3d", false);
    scene::IAnimatedMesh* mesh = scene->getMesh(file);
    file->drop();
    return mesh;
  });
}

HeadRenderer::HeadRenderer(const RenderOptions& options, const std::filesystem::path& model)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->source = model.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(model, ec)) {
    throw InputError(model.string() + ": model file not found");
  }
  impl_->open([&model](scene::ISceneManager* scene) {
    return scene->getMesh(io::path(model.string().c_str()));
  });
}

HeadRenderer::HeadRenderer(const RenderOptions& options, const character::Character& character,
                           const std::string& focus_bone)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->source = character.name.empty() ? std::string("the character") : character.name;
  impl_->openCharacter(character, focus_bone);
}

HeadRenderer::~HeadRenderer() = default;

std::vector<std::string> HeadRenderer::jointNames() const {
  std::vector<std::string> names;
  if (impl_->character) {
    for (const character::Bone& bone : impl_->character->skeleton.bones) names.push_back(bone.name);
    return names;
  }
  for (u32 i = 0; i < impl_->mesh->getJointCount(); ++i) {
    names.emplace_back(impl_->mesh->getJointName(i));
  }
  return names;
}

void HeadRenderer::bindBones(const std::vector<std::string>& bone_names) {
  std::unordered_map<std::string, int> joints;
  const std::vector<std::string> names = jointNames();
  for (std::size_t i = 0; i < names.size(); ++i) joints.emplace(names[i], static_cast<int>(i));
  std::vector<int> bound;
  std::string missing;
  for (const std::string& bone : bone_names) {
    const auto it = joints.find(bone);
    if (it == joints.end()) {
      missing += (missing.empty() ? "" : ", ") + bone;
      bound.push_back(-1);
    } else {
      bound.push_back(it->second);
    }
  }
  if (!missing.empty()) {
    throw InputError(impl_->source + ": the model lacks the animation's bones " + missing +
                     "; add joints with these names or pick another model");
  }
  impl_->bound = std::move(bound);
}

void HeadRenderer::setPose(const std::vector<character::BonePose>& bones) {
  resetPose();
  for (std::size_t i = 0; i < bones.size() && i < impl_->bound.size(); ++i) {
    impl_->setJoint(impl_->bound[i], bones[i]);
  }
}

void HeadRenderer::resetPose() {
  if (impl_->character) {
    std::fill(impl_->cpu_pose.bones.begin(), impl_->cpu_pose.bones.end(), character::BonePose{});
    impl_->dirty = true;
    return;
  }
  for (std::size_t j = 0; j < impl_->rest.size(); ++j) {
    impl_->setJoint(static_cast<int>(j), character::BonePose{});
  }
}

void HeadRenderer::setMorphWeights(const std::vector<std::pair<std::string, float>>& weights) {
  if (!impl_->character || weights == impl_->weights) return;
  impl_->weights = weights;
  impl_->dirty = true;
}

std::vector<std::string> HeadRenderer::morphNames() const {
  return impl_->character ? impl_->character->morphNames() : std::vector<std::string>{};
}

const std::vector<std::string>& HeadRenderer::notes() const { return impl_->notes; }

void HeadRenderer::frame(double yaw_deg, double pitch_deg) {
  const auto [low, high] = bounds();
  const double radius = std::max(0.02, 0.5 * glm::length(high - low));
  const glm::dvec3 target = 0.5 * (low + high);
  const double pi = 3.14159265358979323846;
  const double aspect = static_cast<double>(impl_->options.width_px) / impl_->options.height_px;
  const double half_v = impl_->options.vertical_fov_deg * pi / 360.0;
  const double half_h = std::atan(std::tan(half_v) * aspect);
  const double distance = radius / std::sin(std::min(half_v, half_h));
  const double yaw = yaw_deg * pi / 180.0;
  const double pitch = pitch_deg * pi / 180.0;
  const glm::dvec3 direction(std::sin(yaw) * std::cos(pitch), std::sin(pitch),
                             std::cos(yaw) * std::cos(pitch));
  setCamera(target + distance * direction, target, impl_->options.vertical_fov_deg);
}

void HeadRenderer::setCamera(const glm::dvec3& position_m, const glm::dvec3& target_m,
                             double vertical_fov_deg) {
  RenderOptions next = impl_->options;
  next.camera_position_m = position_m;
  next.camera_target_m = target_m;
  next.vertical_fov_deg = vertical_fov_deg;
  throwIfInvalid(next.validate(), "camera");
  impl_->options = next;
  impl_->camera->setPosition(toIrr(position_m));
  impl_->camera->setTarget(toIrr(target_m));
  impl_->camera->setFOV(static_cast<f32>(vertical_fov_deg * 3.14159265358979 / 180.0));
  // A large character seen from afar: the far plane stays beyond it.
  impl_->camera->setFarValue(
      static_cast<f32>(std::max(10.0, 4.0 * glm::length(position_m - target_m))));
  impl_->camera->updateAbsolutePosition();
}

const RenderOptions& HeadRenderer::options() const { return impl_->options; }

std::array<glm::dvec3, 2> HeadRenderer::bounds() const {
  impl_->update();
  return impl_->boundsOfFocus();
}

RgbImage HeadRenderer::render() {
  video::IVideoDriver* driver = impl_->device->getVideoDriver();
  const glm::dvec3& bg = impl_->options.background_rgb;
  const video::SColor background(255, static_cast<u32>(bg.r * 255.0 + 0.5),
                                 static_cast<u32>(bg.g * 255.0 + 0.5),
                                 static_cast<u32>(bg.b * 255.0 + 0.5));
  impl_->update();
  impl_->device->run();
  driver->beginScene(true, true, background);
  impl_->device->getSceneManager()->drawAll();
  driver->endScene();
  video::IImage* shot = driver->createScreenShot();
  if (shot == nullptr) throw InputError("Irrlicht returned no image");
  RgbImage image;
  image.width = static_cast<int>(shot->getDimension().Width);
  image.height = static_cast<int>(shot->getDimension().Height);
  image.rgb.resize(static_cast<std::size_t>(image.width) * image.height * 3);
  if (shot->getColorFormat() == video::ECF_A8R8G8B8) {
    // Fast path: 32-bit pixels, B, G, R, A in memory order (little endian).
    const auto* data = static_cast<const std::uint8_t*>(shot->lock());
    const u32 pitch = shot->getPitch();
    for (int y = 0; y < image.height; ++y) {
      const std::uint8_t* row = data + static_cast<std::size_t>(y) * pitch;
      std::uint8_t* out = &image.rgb[3 * static_cast<std::size_t>(y) * image.width];
      for (int x = 0; x < image.width; ++x, row += 4, out += 3) {
        out[0] = row[2];
        out[1] = row[1];
        out[2] = row[0];
      }
    }
    shot->unlock();
  } else {
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x) {
        const video::SColor c = shot->getPixel(static_cast<u32>(x), static_cast<u32>(y));
        std::uint8_t* out = &image.rgb[3 * (static_cast<std::size_t>(y) * image.width + x)];
        out[0] = static_cast<std::uint8_t>(c.getRed());
        out[1] = static_cast<std::uint8_t>(c.getGreen());
        out[2] = static_cast<std::uint8_t>(c.getBlue());
      }
    }
  }
  shot->drop();
  return image;
}

std::optional<std::array<int, 2>> HeadRenderer::pixelOf(const glm::dvec3& point_m) const {
  scene::ISceneManager* scene = impl_->device->getSceneManager();
  scene::ICameraSceneNode* camera = scene->getActiveCamera();
  const glm::dvec3 to_point = point_m - impl_->options.camera_position_m;
  const glm::dvec3 forward = impl_->options.camera_target_m - impl_->options.camera_position_m;
  if (glm::dot(to_point, forward) <= 0.0) return std::nullopt;
  const core::position2d<s32> p =
      scene->getSceneCollisionManager()->getScreenCoordinatesFrom3DPosition(toIrr(point_m), camera);
  return std::array<int, 2>{p.X, p.Y};
}

std::vector<std::array<std::uint32_t, 3>> HeadRenderer::bufferTriangles(int buffer) const {
  scene::IMeshBuffer* mb = impl_->drawn()->getMeshBuffer(static_cast<u32>(buffer));
  std::vector<std::array<std::uint32_t, 3>> out;
  const u16* indices = mb->getIndices();
  for (u32 i = 0; i + 2 < mb->getIndexCount(); i += 3) {
    out.push_back({indices[i], indices[i + 1], indices[i + 2]});
  }
  return out;
}

int HeadRenderer::bufferCount() const {
  return static_cast<int>(impl_->drawn()->getMeshBufferCount());
}

std::vector<glm::vec3> HeadRenderer::skinnedPositions(int buffer) const {
  scene::IMeshBuffer* mb = impl_->drawn()->getMeshBuffer(static_cast<u32>(buffer));
  std::vector<glm::vec3> out;
  for (u32 i = 0; i < mb->getVertexCount(); ++i) {
    const core::vector3df p = mb->getPosition(i);
    out.push_back(character::leftHandedFromHead(glm::vec3(p.X, p.Y, p.Z)));
  }
  return out;
}

}  // namespace ilme::preview
