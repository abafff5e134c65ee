// `ilme render`: one take of an animation file rendered offscreen by HeadRenderer into an MP4
// (H.264, media/video_writer.hpp), muxed with the take's stretch of the recording's audio.
//
// Frames are at the take's own rate (1000 / its mean sample interval, unless fps is given), from 0
// to the take's last sample; each frame's pose is runtime::sample() at that time, as a game plays
// it. The audio is the source recording cut from the take's start_ms for the take's length (the
// take's times are on the source video's clock). The file appears only when complete.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "ilme/model/progress.hpp"
#include "ilme/model/status.hpp"
#include "ilme/preview/head_renderer.hpp"

namespace ilme::preview {

struct TakeRenderOptions {
  RenderOptions view;           // image size (even width and height for H.264) and camera
  double fps = 0.0;             // frames per second; 0 (default) = the take's own rate
  std::filesystem::path model;  // empty (default) = the default head
  // The animator's character (.glb/.gltf/.vrm/.fbx/.dae) or "default" (the default head driven by
  // its 52 ARKit morph targets), bound through `rig`'s targets (or auto-bound) and framed on its
  // head; empty (default) = `model` or the default head. Not with `model`.
  std::filesystem::path character;
  std::filesystem::path rig;    // the rig profile for `character`; empty = assets/rigs/default.json
  std::filesystem::path audio;  // the recording (video or WAV) the take was cut from; empty =
                                // no audio stream
  Status validate() const;
};

struct TakeRenderSummary {
  std::int64_t frames = 0;
  std::int64_t duration_ms = 0;
  std::int64_t audio_samples = 0;
  std::size_t bone_targets = 0;    // with a character: its driven bones
  std::size_t morph_targets = 0;   // and morph targets
  std::vector<std::string> notes;  // the character's importer and renderer notes
  std::string brief() const;
};

// Throws InputError naming the file: an animation of another version or corrupt, an unknown take
// (listing the file's takes), a model lacking the animation's bones (naming them), a character
// that does not load or that the rig cannot bind (character/import.hpp, rig/bindings.hpp),
// unreadable audio. Nothing is left at `output` on any error.
TakeRenderSummary renderTake(const std::filesystem::path& animation, const std::string& take,
                             const std::filesystem::path& output, const TakeRenderOptions& options,
                             const Progress& progress = {});

}  // namespace ilme::preview
