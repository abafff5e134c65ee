// glTF 2.0 binary (.glb): the rigged character (or its skeleton only) with one animation per take.
//
// What the file holds (checked by the Khronos glTF-Validator in tests, no errors or warnings):
//  - one node per bone, named as the bone, with its rest translation (and rotation when not
//    identity); the root bones are the scene's roots;
//  - unless skeleton_only: a mesh node (a scene root, no transform) with the skinned mesh, one
//    primitive per part (POSITION, NORMAL, JOINTS_0 as unsigned bytes, WEIGHTS_0, indices), a
//    skin over all bones with inverse bind matrices, and one metallic-roughness material per
//    material (no textures);
//  - per take an animation named as the take: for each bone channel a LINEAR sampler on the take's
//    own sample times (seconds = time_ms / 1000) targeting the node's `rotation` (rest * rotation)
//    or `translation` (rest + offset). The head sensors' rotation is folded into the `head`
//    node's rotation channel when the take has no neck or head rotation (foldsHeadSensor()).
// Axes are glTF's, which are Ilme's head frame: no conversion. No morph targets: Ilme's rigs drive
// bones only.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "ilme/character/character.hpp"
#include "ilme/export/take_tracks.hpp"
#include "ilme/model/status.hpp"

namespace ilme::exporter {

struct GltfOptions {
  bool skeleton_only = false;      // true: bones and animations only, no mesh (default false)
  std::string generator = "Ilme";  // asset.generator
};

struct GltfSummary {
  std::size_t nodes = 0;
  std::size_t triangles = 0;
  std::size_t animations = 0;
  std::size_t channels = 0;   // over all animations
  std::size_t keyframes = 0;  // samples over all channels
  std::uint64_t bytes = 0;
  std::string brief() const;
};

// Builds the file in memory. Throws InputError when a take names a bone the character lacks
// (listing them) or breaks TakeTracks::validate().
std::vector<std::uint8_t> encodeGlb(const character::Character& character,
                                    const std::vector<TakeTracks>& takes,
                                    const GltfOptions& options, GltfSummary* summary = nullptr);
// Writes it atomically: on any error no file is left behind.
GltfSummary writeGlb(const character::Character& character, const std::vector<TakeTracks>& takes,
                     const GltfOptions& options, const std::filesystem::path& path);

}  // namespace ilme::exporter
