// `ilme export`: an animation file's takes (runtime/animation.hpp) written as glb, bvh, csv or
// Live Link CSV with the default head's skeleton. The command is a thin wrapper over this.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "ilme/export/gltf.hpp"
#include "ilme/export/take_tracks.hpp"
#include "ilme/export/text_formats.hpp"

namespace ilme::exporter {

enum class ExportFormat { glb, bvh, csv, livelink };

struct ExportRequest {
  std::filesystem::path animation;  // the .ilmeanim file
  ExportFormat format = ExportFormat::glb;
  std::filesystem::path output;
  std::string take;            // the take to export; empty with all_takes = every take
  bool all_takes = false;      // every take (glb and csv only: BVH and Live Link hold one)
  bool skeleton_only = false;  // glb: bones and animations only
};

struct ExportSummary {
  std::size_t takes = 0;
  std::size_t samples = 0;
  std::string detail;  // the format's own brief()
  std::string brief() const;
};

// Loads the animation and writes the output atomically. Throws InputError (another version, a
// corrupt file, an unknown take listing the file's takes, bones the model lacks) with nothing
// written.
ExportSummary exportAnimation(const ExportRequest& request);

}  // namespace ilme::exporter
