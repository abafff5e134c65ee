#include "ilme/preview/head_renderer.hpp"

#include <irrlicht/irrlicht.h>

#include <csignal>
#include <cstdio>
#include <functional>
#include <glm/common.hpp>
#include <glm/gtc/quaternion.hpp>
#include <unordered_map>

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

  ~Impl() {
    if (device != nullptr) {
      device->closeDevice();
      device->drop();
    }
    if (sink != nullptr) std::fclose(sink);
  }

  void open(const std::function<scene::IAnimatedMesh*(scene::ISceneManager*)>& load) {
    throwIfInvalid(options.validate(), "render options");
    sink = std::fopen("/dev/null", "w");
    device = createOffscreenDevice(options.width_px, options.height_px, sink);
    if (device == nullptr) throw InputError("Irrlicht could not create its software renderer");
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

    scene->setAmbientLight(video::SColorf(0.16f, 0.16f, 0.18f));
    // A key light above and to the camera's right (the actor's left), and a dim cool fill from the
    // other side; a large radius keeps their strength even over the head.
    scene->addLightSceneNode(nullptr, toIrr({0.7, 0.9, 1.1}), video::SColorf(0.62f, 0.6f, 0.56f),
                             100.0f);
    scene->addLightSceneNode(nullptr, toIrr({-1.0, 0.1, 0.6}), video::SColorf(0.18f, 0.2f, 0.25f),
                             100.0f);
    camera = scene->addCameraSceneNode(nullptr, toIrr(options.camera_position_m),
                                       toIrr(options.camera_target_m));
    camera->setFOV(static_cast<f32>(options.vertical_fov_deg * 3.14159265358979 / 180.0));
    camera->setAspectRatio(static_cast<f32>(options.width_px) / options.height_px);
    camera->setNearValue(0.01f);
    camera->setFarValue(10.0f);
    for (std::size_t j = 0; j < rest.size(); ++j) setJoint(static_cast<int>(j), {});
  }

  void setJoint(int joint, const character::BonePose& pose) {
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

HeadRenderer::~HeadRenderer() = default;

std::vector<std::string> HeadRenderer::jointNames() const {
  std::vector<std::string> names;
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
  for (std::size_t j = 0; j < impl_->rest.size(); ++j) {
    impl_->setJoint(static_cast<int>(j), character::BonePose{});
  }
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
  impl_->camera->updateAbsolutePosition();
}

const RenderOptions& HeadRenderer::options() const { return impl_->options; }

std::array<glm::dvec3, 2> HeadRenderer::bounds() const {
  glm::dvec3 low(1e30);
  glm::dvec3 high(-1e30);
  for (int b = 0; b < bufferCount(); ++b) {
    for (const glm::vec3& p : skinnedPositions(b)) {
      low = glm::min(low, glm::dvec3(p));
      high = glm::max(high, glm::dvec3(p));
    }
  }
  if (low.x > high.x) return {glm::dvec3(0.0), glm::dvec3(0.0)};
  return {low, high};
}

RgbImage HeadRenderer::render() {
  video::IVideoDriver* driver = impl_->device->getVideoDriver();
  const glm::dvec3& bg = impl_->options.background_rgb;
  const video::SColor background(255, static_cast<u32>(bg.r * 255.0 + 0.5),
                                 static_cast<u32>(bg.g * 255.0 + 0.5),
                                 static_cast<u32>(bg.b * 255.0 + 0.5));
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
  scene::IMeshBuffer* mb = impl_->mesh->getMeshBuffer(static_cast<u32>(buffer));
  std::vector<std::array<std::uint32_t, 3>> out;
  const u16* indices = mb->getIndices();
  for (u32 i = 0; i + 2 < mb->getIndexCount(); i += 3) {
    out.push_back({indices[i], indices[i + 1], indices[i + 2]});
  }
  return out;
}

int HeadRenderer::bufferCount() const {
  return static_cast<int>(impl_->mesh->getMeshBufferCount());
}

std::vector<glm::vec3> HeadRenderer::skinnedPositions(int buffer) const {
  scene::IMeshBuffer* mb = impl_->mesh->getMeshBuffer(static_cast<u32>(buffer));
  std::vector<glm::vec3> out;
  for (u32 i = 0; i < mb->getVertexCount(); ++i) {
    const core::vector3df p = mb->getPosition(i);
    out.push_back(character::leftHandedFromHead(glm::vec3(p.X, p.Y, p.Z)));
  }
  return out;
}

}  // namespace ilme::preview
