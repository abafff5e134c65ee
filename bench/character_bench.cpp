// The animator's own character (issue 13): end-to-end jaw figure and speed.
//
//   character_bench [DEMO_DIR]
//
// 1. End to end: the takes of an `ilme demo` run (DEMO_DIR, default: a fresh demo in a temporary
//    folder) exported onto the default head's ARKit morphs (auto-bound) and onto RobotExpressive
//    (../shared/data/characters; its `Surprised` morph bound to arkit:JawOpen, its Head and Neck
//    to the head): the Pearson correlation of the exported jaw-open weight with the capture's
//    truth jaw opening (synth::CaptureScript, seed 2013) at the same video times.
// 2. Speed: a generated ~10 MB .glb character (about 50,000 triangles, 52 morph targets, 60 bones)
//    loaded; a 10-minute take at 30 fps exported onto it.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "big_character.hpp"
#include "ilme/character/default_head.hpp"
#include "ilme/character/import.hpp"
#include "ilme/export/character_export.hpp"
#include "ilme/export/gltf.hpp"
#include "ilme/model/assets.hpp"
#include "ilme/model/rotation.hpp"
#include "ilme/pipeline/demo.hpp"
#include "ilme/rig/bindings.hpp"
#include "ilme/runtime/animation.hpp"
#include "ilme/synth/script.hpp"

using namespace ilme;
using Clock = std::chrono::steady_clock;

namespace {

double seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i] / n, mb += b[i] / n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

exporter::TakeTracks toTracks(const runtime::Animation& animation, const runtime::Take& take) {
  exporter::TakeTracks out;
  out.name = take.name;
  out.times_ms.assign(take.times_ms.begin(), take.times_ms.end());
  for (std::size_t b = 0; b < animation.bones.size(); ++b) {
    exporter::BoneTrack track;
    track.bone = animation.bones[b].name;
    if (b < take.rotations.size()) {
      for (const glm::quat& q : take.rotations[b]) track.rotations.emplace_back(glm::dquat(q));
    }
    if (b < take.translations.size()) {
      for (const glm::vec3& t : take.translations[b]) track.translations_m.emplace_back(t);
    }
    out.bones.push_back(std::move(track));
  }
  for (const glm::quat& q : take.head_rotations) out.head_rotations.emplace_back(glm::dquat(q));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::filesystem::path demo = argc > 1 ? argv[1] : "";
    if (demo.empty()) {
      demo = std::filesystem::temp_directory_path() / "ilme-character-bench-demo";
      if (!std::filesystem::exists(demo / "out" / "demo.ilmeanim")) {
        std::printf("running the demo into %s (a few minutes)...\n", demo.string().c_str());
        pipeline::DemoOptions options;
        options.folder = demo;
        pipeline::runDemo(options);
      }
    }
    const runtime::Animation animation =
        runtime::loadAnimationOrThrow((demo / "out" / "demo.ilmeanim").string());
    const synth::CaptureOptions capture = pipeline::DemoOptions::defaultCapture();
    const synth::CaptureScript script(capture.seed, capture.duration_s);
    const rig::RigProfile rig = rig::readRigProfile(assetPath("rigs/default.json"));

    // The default head with its ARKit morphs, auto-bound.
    const character::LoadedCharacter head =
        character::fromCharacter(character::makeDefaultHead({36, true}), "default");
    const auto head_targets =
        rig::bindCharacter(rig, head.boneNames(), head.morphNames(), {}, "default rig", "default");
    // RobotExpressive: Surprised opens its mouth; it follows JawOpen.
    const std::filesystem::path robot_file =
        std::filesystem::path(ILME_BENCH_DATA) / "characters" / "RobotExpressive.glb";
    const bool have_robot = std::filesystem::exists(robot_file);
    std::vector<double> truth, on_head, on_robot;
    character::LoadedCharacter robot;
    std::vector<rig::CharacterTarget> robot_targets;
    if (have_robot) {
      robot = character::loadCharacter(robot_file);
      robot_targets = rig::autoBind(rig, robot.boneNames(), {}, {}).targets;
      rig::CharacterTarget surprised;
      surprised.target = "Surprised";
      surprised.terms = {{"arkit:JawOpen", 1.0}};
      robot_targets.push_back(surprised);
    }
    for (const runtime::Take& take : animation.takes) {
      const exporter::TakeTracks tracks = toTracks(animation, take);
      const auto h = exporter::evaluateTake(head, head_targets, rig, tracks);
      const auto* jaw = h.findMorph("JawOpen");
      for (std::size_t s = 0; s < tracks.sampleCount(); ++s) {
        truth.push_back(script.at((take.start_ms + tracks.times_ms[s]) / 1000.0).jaw_open);
        on_head.push_back(jaw->weights[s]);
      }
      if (have_robot) {
        const auto r = exporter::evaluateTake(robot, robot_targets, rig, tracks);
        for (double w : r.findMorph("Surprised")->weights) on_robot.push_back(w);
      }
    }
    std::printf("end to end (%zu takes, %zu samples of %s):\n", animation.takes.size(),
                truth.size(), (demo / "out" / "demo.ilmeanim").string().c_str());
    std::printf("  default head, ARKit morph JawOpen vs truth jaw opening: r = %.4f\n",
                pearson(on_head, truth));
    // The file's own weights (ilme process writes the 52 ARKit curves, .ilmeanim version 2), as a
    // game playing it with the runtime library reads them.
    if (const int jaw_open = animation.findMorph("JawOpen"); jaw_open >= 0) {
      std::vector<double> from_file;
      for (const runtime::Take& take : animation.takes) {
        for (std::int32_t t : take.times_ms) {
          from_file.push_back(runtime::sampleMorph(take, static_cast<std::size_t>(jaw_open), t));
        }
      }
      std::printf("  the file's own JawOpen weights (runtime::sampleMorph) vs truth: r = %.4f\n",
                  pearson(from_file, truth));
    } else {
      std::printf("  the file has no morph weights (made before ilme process wrote them)\n");
    }
    if (have_robot) {
      std::printf("  RobotExpressive, morph Surprised (<- arkit:JawOpen) vs truth: r = %.4f\n",
                  pearson(on_robot, truth));
    } else {
      std::printf("  RobotExpressive: %s is absent, skipped\n", robot_file.string().c_str());
    }

    // Speed.
    const std::filesystem::path big =
        std::filesystem::temp_directory_path() / "ilme-big-character.glb";
    exporter::writeGlb(bench::bigCharacter(), {}, {}, big);
    const auto load_start = Clock::now();
    const character::LoadedCharacter loaded = character::loadCharacter(big);
    const double load_s = seconds(load_start);
    std::printf("load: %.1f MB glb, %zu triangles, %zu morph targets, %zu bones: %.2f s\n",
                std::filesystem::file_size(big) / 1e6, loaded.character.triangleCount(),
                loaded.morphNames().size(), loaded.character.skeleton.bones.size(), load_s);
    exporter::TakeTracks ten_minutes;
    ten_minutes.name = "ten_minutes";
    exporter::BoneTrack neck{"neck", {}, {}}, jaw{"jaw", {}, {}}, corner{"mouth_left", {}, {}};
    for (int i = 0; i < 600 * 30; ++i) {
      const double t = i / 30.0;
      ten_minutes.times_ms.push_back(static_cast<std::int64_t>(std::llround(t * 1000.0)));
      neck.rotations.push_back(quatFromEuler({10.0 * std::sin(t), 0.0, 0.0}));
      jaw.rotations.push_back(quatFromEuler({0.0, 12.0 + 12.0 * std::sin(3.0 * t), 0.0}));
      corner.translations_m.push_back({0.0, 0.004 * std::sin(0.5 * t), 0.0});
    }
    ten_minutes.bones = {neck, jaw, corner};
    const auto export_start = Clock::now();
    const auto targets =
        rig::bindCharacter(rig, loaded.boneNames(), loaded.morphNames(), {}, "rig", "big");
    const auto on_big = exporter::evaluateTake(loaded, targets, rig, ten_minutes);
    const auto bytes = exporter::encodeCharacterGlb(loaded, {on_big});
    {
      std::ofstream out(big.string() + ".out.glb", std::ios::binary);
      out.write(reinterpret_cast<const char*>(bytes.data()),
                static_cast<std::streamsize>(bytes.size()));
    }
    std::printf(
        "export: a 10-minute take (18,000 samples, %zu morph + %zu bone targets) onto it: "
        "%.2f s, %.1f MB\n",
        on_big.morphs.size(), on_big.bones.size(), seconds(export_start), bytes.size() / 1e6);
    std::filesystem::remove(big);
    std::filesystem::remove(big.string() + ".out.glb");
    return 0;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "character_bench: %s\n", error.what());
    return 1;
  }
}
