// Helpers for the export tests: synthetic takes with known values, and the external checkers
// (the Khronos glTF-Validator under node, Blender) run as processes.
#pragma once

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "ilme/export/take_tracks.hpp"
#include "ilme/model/rotation.hpp"
#include "test_support.hpp"

namespace ilme::test {

// A take of `samples` samples every `step_ms`: the jaw opens to `jaw_max_deg` and closes (sine),
// the neck turns (yaw 10 sin), the left mouth corner moves up, the upper lip forward.
inline exporter::TakeTracks syntheticTake(const std::string& name, int samples = 26,
                                          std::int64_t step_ms = 40, double jaw_max_deg = 20.0) {
  exporter::TakeTracks take;
  take.name = name;
  exporter::BoneTrack jaw{"jaw", {}, {}}, neck{"neck", {}, {}}, corner{"mouth_left", {}, {}},
      lip{"lip_upper", {}, {}};
  for (int i = 0; i < samples; ++i) {
    const double u = samples > 1 ? double(i) / (samples - 1) : 0.0;
    take.times_ms.push_back(i * step_ms);
    jaw.rotations.push_back(
        quatFromEuler({0.0, jaw_max_deg * std::sin(3.14159265358979 * u), 0.0}));
    neck.rotations.push_back(quatFromEuler({10.0 * std::sin(6.28318530717959 * u), 0.0, 0.0}));
    corner.translations_m.push_back({0.002 * u, 0.006 * u, 0.0});
    lip.translations_m.push_back({0.0, 0.0, 0.004 * u});
  }
  take.bones = {neck, jaw, corner, lip};
  return take;
}

// Runs a shell command, capturing stdout and stderr into `output`; returns the exit status.
inline int run(const std::string& command, std::string& output, const TempDir&) {
  const CommandRun result = runCommand(command);
  output = result.output;
  return result.exit_code;
}

// The Khronos glTF-Validator's verdict on a .glb: 0 = no errors and no warnings.
inline int validateGltf(const std::filesystem::path& glb, std::string& report, const TempDir& dir) {
  const std::filesystem::path modules = sourceDir() / "tools" / "node_modules";
  if (!std::filesystem::exists(modules / "gltf-validator")) {
    report =
        "gltf-validator is not installed in " + modules.string() + "; run scripts/install-deps.sh";
    return -1;
  }
  return run("node '" + (sourceDir() / "tests" / "export" / "validate_gltf.js").string() + "' '" +
                 modules.string() + "' '" + glb.string() + "'",
             report, dir);
}

}  // namespace ilme::test

namespace ilme::test {

// Imports `file` (glb or bvh) into Blender and returns the JSON its check script prints
// (tests/export/blender_check.py): actions with keyframe counts, the first key frames, and
// `bone`'s rotation relative to rest and to its parent at keyframe `key`.
inline std::string blenderCheck(const std::string& format, const std::filesystem::path& file,
                                const std::string& bone, int key, const TempDir& dir, int& status) {
  std::string output;
  status = run("blender -b --factory-startup --python-exit-code 1 --python '" +
                   (sourceDir() / "tests" / "export" / "blender_check.py").string() + "' -- " +
                   format + " '" + file.string() + "' " + bone + " " + std::to_string(key),
               output, dir);
  const std::size_t at = output.find("RESULT ");
  if (at == std::string::npos) return output;
  return output.substr(at + 7, output.find('\n', at) - at - 7);
}

}  // namespace ilme::test
