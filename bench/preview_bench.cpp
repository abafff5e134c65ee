// The preview on the animator's own character (issue 13): frames per second at 640x480 with
// Burning's Video (software), each frame posed, morphed and skinned on the CPU and rasterized, as
// the studio's Preview pane and `ilme render --character` do.
//
//   preview_bench [FRAMES]
//
// Characters: the default head with its 52 ARKit morph targets (all 52 moving), RobotExpressive
// (tests/data/characters; its Head and Neck turning, its 3 morph targets moving), and a generated
// character of about 50,000 triangles, 52 morph targets and 60 bones (all moving). Each frame:
// a new pose and new weights (every morph active), then render(). The goal is 60 fps.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "big_character.hpp"
#include "ilme/character/import.hpp"
#include "ilme/model/rotation.hpp"
#include "ilme/preview/character_take.hpp"
#include "ilme/preview/head_renderer.hpp"

using namespace ilme;
using Clock = std::chrono::steady_clock;

namespace {

double seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

void run(const std::string& label, const character::LoadedCharacter& loaded, int frames) {
  preview::RenderOptions options;  // 640x480
  const auto open_start = Clock::now();
  preview::HeadRenderer renderer(options, loaded.character, preview::headBoneOf(loaded));
  const double open_s = seconds(open_start);
  renderer.bindBones(loaded.boneNames());
  renderer.frame();
  const std::vector<std::string> morphs = loaded.morphNames();
  const std::size_t bones = loaded.character.skeleton.bones.size();
  renderer.render();  // the first frame (textures, buffers) is not counted
  double pose_s = 0.0;
  double render_s = 0.0;
  const auto start = Clock::now();
  for (int f = 0; f < frames; ++f) {
    const double t = f / 30.0;
    const auto pose_start = Clock::now();
    std::vector<character::BonePose> pose(bones);
    for (std::size_t b = 0; b < bones; ++b) {
      pose[b].rotation = quatFromEuler({3.0 * std::sin(t + 0.1 * b), 2.0 * std::sin(2.0 * t), 0.0});
    }
    std::vector<std::pair<std::string, float>> weights;
    for (std::size_t m = 0; m < morphs.size(); ++m) {
      weights.emplace_back(morphs[m], static_cast<float>(0.5 + 0.5 * std::sin(t + 0.3 * m)));
    }
    renderer.setPose(pose);
    renderer.setMorphWeights(weights);
    renderer.bounds();  // the CPU morphs and skinning run here, so they are timed apart
    pose_s += seconds(pose_start);
    const auto render_start = Clock::now();
    renderer.render();
    render_s += seconds(render_start);
  }
  const double total_s = seconds(start);
  std::printf(
      "  %-16s %6zu triangles %3zu morphs %3zu bones: %6.1f fps (morph+skin %.2f ms, raster+read "
      "%.2f ms per frame; renderer made in %.3f s)\n",
      label.c_str(), loaded.character.triangleCount(), morphs.size(), bones, frames / total_s,
      1000.0 * pose_s / frames, 1000.0 * render_s / frames, open_s);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const int frames = argc > 1 ? std::max(1, std::atoi(argv[1])) : 300;
    std::printf("preview at 640x480, Burning's Video, %d frames each, every morph active:\n",
                frames);
    run("default head", preview::loadCharacterOrDefault("default"), frames);
    const std::filesystem::path robot =
        std::filesystem::path(ILME_SOURCE_TESTS) / "data" / "characters" / "RobotExpressive.glb";
    if (std::filesystem::exists(robot)) {
      const auto load_start = Clock::now();
      const character::LoadedCharacter loaded = character::loadCharacter(robot);
      std::printf("  (RobotExpressive.glb loaded in %.3f s)\n", seconds(load_start));
      run("RobotExpressive", loaded, frames);
    } else {
      std::printf("  RobotExpressive: %s is absent, skipped\n", robot.string().c_str());
    }
    run("generated 50k", character::fromCharacter(bench::bigCharacter(), "big"), frames);
    return 0;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "preview_bench: %s\n", error.what());
    return 1;
  }
}
