// runtime_player: how a game plays an Ilme animation in sync with its audio.
//
//   runtime_player FILE [TAKE] [--fps F] [--print-every MS] [--spike-every N] [--realtime]
//   runtime_player --write-demo FILE        writes a small demo animation (a jaw opening and
//                                           closing, the lips following) to try the player on
//
// The "game" runs frames at F fps (default 60), with a 300 ms hitch every N frames (default 50;
// 0 = none). A simulated audio device plays the take and reports its position coarsely (once per
// 1024-sample buffer at 48 kHz), as real devices do; an AudioClock turns that into the time of each
// frame and the pose is sampled at it. Without --realtime the game's clock is simulated, so the
// example runs instantly; with it, frames follow the wall clock.
// Prints one line every MS of take time (default 250): the time, the audio position, and each
// bone's rotation angle (deg) and axis, or translation (mm).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "ilme/runtime/animation.hpp"
#include "ilme/runtime/audio_clock.hpp"

namespace rt = ilme::runtime;

namespace {

int usage() {
  std::fprintf(stderr,
               "usage: runtime_player FILE [TAKE] [--fps F] [--print-every MS] "
               "[--spike-every N] [--realtime]\n"
               "       runtime_player --write-demo FILE\n");
  return 2;
}

// Two seconds at 30 fps: the jaw opens 20 degrees and closes twice, lip_lower follows.
rt::Animation demoAnimation() {
  rt::Animation animation;
  animation.bones = {{"jaw", rt::kRotation}, {"lip_lower", rt::kTranslation}};
  rt::Take take;
  take.name = "demo";
  take.rotations.resize(2);
  take.translations.resize(2);
  for (int i = 0; i <= 60; ++i) {
    const std::int32_t t = static_cast<std::int32_t>(std::lround(i * 1000.0 / 30.0));
    const float open = 0.5f - 0.5f * std::cos(static_cast<float>(t) * 2.0f * 3.14159265f / 1000.0f);
    const float half_angle = 0.5f * open * 20.0f * 3.14159265f / 180.0f;
    take.times_ms.push_back(t);
    take.rotations[0].push_back(glm::quat(std::cos(half_angle), std::sin(half_angle), 0, 0));
    take.translations[1].push_back(glm::vec3(0.0f, -0.004f * open, 0.0f));
  }
  animation.takes.push_back(take);
  return animation;
}

void printPose(const rt::Animation& animation, const rt::BoneTransform* pose, double time_ms,
               double audio_ms) {
  std::printf("t=%9.1f ms audio=%9.1f ms", time_ms, audio_ms);
  for (std::size_t b = 0; b < animation.bones.size(); ++b) {
    const auto& bone = animation.bones[b];
    std::printf("  %s:", bone.name.c_str());
    if (bone.channels & rt::kRotation) {
      const glm::quat& q = pose[b].rotation;
      const float s = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
      const float angle = 2.0f * std::atan2(s, q.w) * 180.0f / 3.14159265f;
      const float inv = s > 1e-9f ? 1.0f / s : 0.0f;
      std::printf(" rot %.2f deg about (%.2f %.2f %.2f)", angle, q.x * inv, q.y * inv, q.z * inv);
    }
    if (bone.channels & rt::kTranslation) {
      const glm::vec3& p = pose[b].translation;
      std::printf(" move (%.2f %.2f %.2f) mm", p.x * 1000, p.y * 1000, p.z * 1000);
    }
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--write-demo") == 0) {
    const rt::Result saved = rt::saveAnimation(demoAnimation(), argv[2]);
    if (!saved) {
      std::fprintf(stderr, "runtime_player: %s\n", saved.message.c_str());
      return 1;
    }
    std::printf("wrote %s\n", argv[2]);
    return 0;
  }
  std::string path, take_name;
  double fps = 60.0, print_every_ms = 250.0;
  long spike_every = 50;
  bool realtime = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--fps" && i + 1 < argc) {
      fps = std::atof(argv[++i]);
    } else if (arg == "--print-every" && i + 1 < argc) {
      print_every_ms = std::atof(argv[++i]);
    } else if (arg == "--spike-every" && i + 1 < argc) {
      spike_every = std::atol(argv[++i]);
    } else if (arg == "--realtime") {
      realtime = true;
    } else if (!arg.empty() && arg[0] == '-') {
      return usage();
    } else if (path.empty()) {
      path = arg;
    } else if (take_name.empty()) {
      take_name = arg;
    } else {
      return usage();
    }
  }
  if (path.empty() || fps <= 0 || print_every_ms <= 0) return usage();

  // Load once at startup (the game's loading screen); errors carry a code and a message.
  rt::Animation animation;
  if (const rt::Result loaded = rt::loadAnimation(path, animation); !loaded) {
    std::fprintf(stderr, "runtime_player: %s (%s)\n", loaded.message.c_str(),
                 rt::toString(loaded.code));
    return 1;
  }
  if (animation.takes.empty()) {
    std::fprintf(stderr, "runtime_player: %s has no takes\n", path.c_str());
    return 1;
  }
  const rt::Take* take = take_name.empty() ? &animation.takes[0] : animation.findTake(take_name);
  if (!take) {
    std::fprintf(stderr, "runtime_player: %s has no take '%s'; it has:", path.c_str(),
                 take_name.c_str());
    for (const auto& t : animation.takes) std::fprintf(stderr, " %s", t.name.c_str());
    std::fprintf(stderr, "\n");
    return 1;
  }
  std::printf("playing take '%s' (%d ms, %zu bones) at %.0f fps\n", take->name.c_str(),
              take->durationMs(), animation.bones.size(), fps);

  // Allocated once; the frame loop below does not allocate.
  rt::Pose pose = rt::makePose(animation);
  rt::SampleCursor cursor;
  rt::AudioClock clock;
  const double buffer_ms = 1024.0 / 48.0;
  const auto wall_start = std::chrono::steady_clock::now();
  double game_ms = 0.0, next_print_ms = 0.0;
  clock.start(0.0);
  for (long frame = 0;; ++frame) {
    double frame_ms = 1000.0 / fps;
    if (spike_every > 0 && frame % spike_every == spike_every - 1) frame_ms = 300.0;
    if (realtime) {
      std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(frame_ms));
      const double now_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall_start)
              .count();
      frame_ms = now_ms - game_ms;
      game_ms = now_ms;
    } else {
      game_ms += frame_ms;
    }
    // The audio device: plays from game time 0, reports once per buffer.
    const double audio_ms = std::floor(game_ms / buffer_ms) * buffer_ms;
    const double t = clock.update(audio_ms, frame_ms);
    rt::sample(*take, t, pose, &cursor);
    if (t >= next_print_ms) {
      printPose(animation, pose.bones.data(), t, audio_ms);
      while (next_print_ms <= t) next_print_ms += print_every_ms;
    }
    if (t > take->durationMs()) break;
  }
  std::printf("done\n");
  return 0;
}
