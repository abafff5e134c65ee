// The animation runtime's goals (bench/README.md, "Runtime"): one sample per bone under 100 ns,
// and a 10-minute take loading in under 50 ms.
//
// Builds a synthetic 10-minute take of the default rig's shape (13 bones: neck and jaw rotate, 11
// translate) at 60 samples a second (twice a phone's rate, so a worst case), writes it to a
// temporary file and measures:
//  - load: loadAnimation() from the (warm) file, median of 15;
//  - playback: sample() every bone at 60 game frames a second through the whole take with a cursor;
//  - random access: sample() at random times with a cursor (binary-search fallback each time);
//  - slerp instead of nlerp.
// Ratios are against the same run's baselines.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <vector>

#include "ilme/runtime/animation.hpp"

namespace rt = ilme::runtime;
using Clock = std::chrono::steady_clock;

namespace {

rt::Animation tenMinuteTake(double rate_hz) {
  rt::Animation animation;
  const char* rotating[] = {"neck", "jaw"};
  const char* moving[] = {
      "lip_lower",       "chin",       "brow_right_inner", "brow_right_outer", "brow_left_inner",
      "brow_left_outer", "cheek_left", "cheek_right",      "lip_upper",        "mouth_left",
      "mouth_right"};
  for (const char* name : rotating) animation.bones.push_back({name, rt::kRotation});
  for (const char* name : moving) animation.bones.push_back({name, rt::kTranslation});
  rt::Take take;
  take.name = "ten_minutes";
  take.start_ms = 12000;
  const std::size_t bones = animation.bones.size();
  take.rotations.resize(bones);
  take.translations.resize(bones);
  for (int i = 0;; ++i) {
    const auto t = static_cast<std::int32_t>(std::lround(i * 1000.0 / rate_hz));
    if (t > 600000) break;
    take.times_ms.push_back(t);
    const float s = static_cast<float>(t) / 1000.0f;
    for (std::size_t b = 0; b < bones; ++b) {
      const float phase = s * (1.0f + 0.1f * static_cast<float>(b));
      if (animation.bones[b].channels & rt::kRotation) {
        const float half = 0.15f * std::sin(phase);
        take.rotations[b].push_back(glm::quat(std::cos(half), std::sin(half), 0.0f, 0.0f));
      } else {
        take.translations[b].push_back(
            glm::vec3(0.004f * std::sin(phase), 0.006f * std::cos(phase), 0.0f));
      }
    }
    take.head_rotations.push_back(glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  }
  animation.takes.push_back(std::move(take));
  return animation;
}

double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

int main() {
  const rt::Animation animation = tenMinuteTake(60.0);
  const rt::Take& take = animation.takes[0];
  const std::size_t bones = animation.bones.size();
  const auto path = std::filesystem::temp_directory_path() / "ilme_runtime_bench.ilmeanim";
  if (const auto saved = rt::saveAnimation(animation, path.string()); !saved) {
    std::fprintf(stderr, "%s\n", saved.message.c_str());
    return 1;
  }
  const auto file_bytes = std::filesystem::file_size(path);
  std::printf("take: %zu samples (10 min at 60 Hz), %zu bones, file %.2f MB\n", take.sampleCount(),
              bones, static_cast<double>(file_bytes) / 1e6);

  // Load.
  std::vector<double> loads;
  for (int i = 0; i < 15; ++i) {
    rt::Animation loaded;
    const auto start = Clock::now();
    const auto r = rt::loadAnimation(path.string(), loaded);
    loads.push_back(seconds(Clock::now() - start) * 1000.0);
    if (!r || loaded.takes[0].sampleCount() != take.sampleCount()) {
      std::fprintf(stderr, "load failed: %s\n", r.message.c_str());
      return 1;
    }
  }
  std::sort(loads.begin(), loads.end());
  std::printf(
      "load 10-minute take: median %.2f ms, best %.2f ms (goal < 50 ms: %.2f of the "
      "budget)\n",
      loads[loads.size() / 2], loads.front(), loads[loads.size() / 2] / 50.0);

  // Playback at 60 game frames per second, through the whole take, 5 times.
  std::vector<rt::BoneTransform> pose(bones);
  rt::SampleCursor cursor;
  double checksum = 0.0;
  long calls = 0;
  auto start = Clock::now();
  for (int pass = 0; pass < 5; ++pass) {
    cursor = {};
    for (double t = 0.0; t <= take.durationMs(); t += 1000.0 / 60.0) {
      rt::sample(take, t, pose.data(), bones, &cursor);
      checksum += pose[1].rotation.x + pose[5].translation.y;
      ++calls;
    }
  }
  const double play_ns = seconds(Clock::now() - start) * 1e9 / (static_cast<double>(calls) * bones);

  // Random access (every call a binary search over 36k samples).
  std::mt19937 random(1);
  std::uniform_real_distribution<double> anywhere(0.0, take.durationMs());
  std::vector<double> times(200000);
  for (auto& t : times) t = anywhere(random);
  start = Clock::now();
  for (double t : times) {
    rt::sample(take, t, pose.data(), bones, &cursor);
    checksum += pose[1].rotation.x;
  }
  const double random_ns = seconds(Clock::now() - start) * 1e9 / (times.size() * bones);

  // Slerp playback.
  cursor = {};
  long slerp_calls = 0;
  start = Clock::now();
  for (double t = 0.0; t <= take.durationMs(); t += 1000.0 / 60.0) {
    rt::sample(take, t, pose.data(), bones, &cursor, rt::RotationInterpolation::slerp);
    checksum += pose[0].rotation.x;
    ++slerp_calls;
  }
  const double slerp_ns =
      seconds(Clock::now() - start) * 1e9 / (static_cast<double>(slerp_calls) * bones);

  std::printf(
      "sample per bone, playback with cursor (nlerp): %.1f ns (goal < 100 ns: %.2f of it)\n",
      play_ns, play_ns / 100.0);
  std::printf("sample per bone, random seeks (binary search): %.1f ns (%.2fx playback)\n",
              random_ns, random_ns / play_ns);
  std::printf("sample per bone, playback with slerp:          %.1f ns (%.2fx nlerp)\n", slerp_ns,
              slerp_ns / play_ns);
  std::printf("a whole %zu-bone pose per game frame: %.2f us\n", bones, play_ns * bones / 1000.0);
  std::printf("(checksum %.3f)\n", checksum);
  std::filesystem::remove(path);
  return 0;
}
