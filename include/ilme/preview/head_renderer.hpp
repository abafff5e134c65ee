// Offscreen rendering of a rigged head with Irrlicht, driven bone by bone from a pose (thesis §11:
// the neck and jaw by rotation, the other bones by translation, each relative to its rest state).
//
// Needs no display: Irrlicht's console device with the Burning's Video software rasterizer (its
// per-frame ASCII art goes to /dev/null, and the SIGINT/SIGTERM handlers it installs are replaced
// by the ones that were there before). Skinning runs on the CPU. Rendering is deterministic: the
// same pose gives the same pixels.
//
// Frames: poses and the camera are given in Ilme's head frame (rotation.hpp); the model is a .b3d
// in Irrlicht's left-handed frame, and character/left_handed.hpp converts between them. The image
// shows the actor as a camera in front of the face sees them: the actor's left on the image's
// right.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <glm/vec3.hpp>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ilme/character/character.hpp"
#include "ilme/model/status.hpp"

namespace ilme::preview {

struct RenderOptions {
  int width_px = 640;   // image width; default 640, any size from 16 to 4096
  int height_px = 480;  // image height; default 480
  // Camera in the head frame (m): in front of the face, looking at the face's centre. Move the
  // position closer (smaller z) to fill the image with the face.
  glm::dvec3 camera_position_m{0.0, 0.185, 0.60};
  glm::dvec3 camera_target_m{0.0, 0.165, 0.0};
  double vertical_fov_deg = 30.0;               // default 30; smaller zooms in
  glm::dvec3 background_rgb{0.18, 0.20, 0.23};  // 0..1
  Status validate() const;
};

// An 8-bit RGB image, rows top to bottom, 3 bytes per pixel.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;
  const std::uint8_t* pixel(int x, int y) const { return &rgb[3 * (y * width + x)]; }
};

class HeadRenderer {
 public:
  // The default head (character/default_head.hpp), handed to Irrlicht as an in-memory .b3d.
  explicit HeadRenderer(const RenderOptions& options = {});
  // A skinned model file Irrlicht loads (.b3d, .x, .ms3d). Throws InputError naming the file when
  // it does not load or has no joints.
  HeadRenderer(const RenderOptions& options, const std::filesystem::path& model);
  // A Character (an imported one, character/import.hpp, or the default head with its ARKit
  // morphs) turned into an Irrlicht mesh in memory and skinned on the CPU: before a render that
  // follows a change of pose or weights, the active morph targets (weights not 0) are added to the
  // rest shape, then every vertex is skinned (character::morphedPositions, skinPositions). Base-
  // colour textures are decoded by Irrlicht (PNG, JPEG); one that does not decode is drawn in its
  // colour and named in notes(). bounds() looks at the vertices bound mostly to `focus_bone` and
  // the bones below it (the head, for framing a face), or at all when it is empty or not there.
  // Throws InputError naming the character when it does not validate or has no triangles.
  HeadRenderer(const RenderOptions& options, const character::Character& character,
               const std::string& focus_bone = "");
  ~HeadRenderer();
  HeadRenderer(const HeadRenderer&) = delete;
  HeadRenderer& operator=(const HeadRenderer&) = delete;

  // The model's joint names, in its order.
  std::vector<std::string> jointNames() const;
  // Binds pose slots to the model's joints by name (the animation's bone order). Throws
  // InputError naming every bone the model lacks (`source` names the model in the message).
  void bindBones(const std::vector<std::string>& bone_names);
  // Sets the bound bones relative to rest (same order as bindBones); bones not given stay at rest.
  void setPose(const std::vector<character::BonePose>& bones);
  // Back to the rest pose (morph weights are kept).
  void resetPose();
  // The morph target weights (name, weight; names the character lacks do nothing) for the next
  // render. A renderer of a model file or of the plain default head has no morph targets.
  void setMorphWeights(const std::vector<std::pair<std::string, float>>& weights);
  std::vector<std::string> morphNames() const;
  // What the renderer could not show (a texture that did not decode), one sentence each.
  const std::vector<std::string>& notes() const;

  // Moves the camera (head frame, m; the vertical field of view in degrees) for the next render.
  // Throws InputError when the position and the target coincide or the field of view is outside
  // 1..170 degrees.
  void setCamera(const glm::dvec3& position_m, const glm::dvec3& target_m, double vertical_fov_deg);
  const RenderOptions& options() const;
  // Aims the camera at the centre of bounds() from these orbit angles (degrees; 0, 0 looks at the
  // face from the front), as near as fits the bounds' sphere in the view.
  void frame(double yaw_deg = 0.0, double pitch_deg = 0.0);

  // The model's axis-aligned bounds in the head frame (m), {min, max}: in the rest pose before the
  // first render, else as skinned by the last render (a Character's: as posed now, around its
  // focus bone).
  std::array<glm::dvec3, 2> bounds() const;

  // Renders the current pose.
  RgbImage render();

  // The pixel (x right, y down) where a point given in the head frame (m) appears, or nullopt
  // when it is behind the camera. Valid after the first render().
  std::optional<std::array<int, 2>> pixelOf(const glm::dvec3& point_m) const;

  // Skinned vertex positions of the model's mesh buffer `buffer` after the last render(), in the
  // head frame (m); for tests comparing Irrlicht's skinning with character::skinPositions.
  // Irrlicht orders a buffer's vertices as its loader first meets them; bufferTriangles gives its
  // triangles (clockwise, Irrlicht's front) to map them back to the model's own order.
  std::vector<glm::vec3> skinnedPositions(int buffer) const;
  std::vector<std::array<std::uint32_t, 3>> bufferTriangles(int buffer) const;
  int bufferCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ilme::preview
