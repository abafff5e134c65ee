#include <catch2/catch.hpp>
#include <cmath>

#include "ilme/runtime/animation.hpp"
#include "ilme/runtime/audio_clock.hpp"

using namespace ilme::runtime;

namespace {

constexpr double kTakeMs = 10 * 60 * 1000.0;  // a 10-minute take

// One translating bone whose x is the take time in seconds, sampled at 30 fps: the pose tells
// exactly which time it was sampled at.
Animation clockTake() {
  Animation animation;
  animation.bones = {{"probe", kTranslation}};
  Take take;
  take.name = "ten_minutes";
  take.rotations.resize(1);
  take.translations.resize(1);
  for (int i = 0;; ++i) {
    const auto t = static_cast<std::int32_t>(std::lround(i * 1000.0 / 30.0));
    if (t > kTakeMs) break;
    take.times_ms.push_back(t);
    take.translations[0].push_back(glm::vec3(static_cast<float>(t / 1000.0), 0, 0));
  }
  animation.takes.push_back(std::move(take));
  return animation;
}

// A game frame's duration: 60 fps with hitches (a 250 ms stall every 97 frames, a 900 ms stall
// every 1009 frames).
double frameMs(long frame) {
  if (frame % 1009 == 1008) return 900.0;
  if (frame % 97 == 96) return 250.0;
  return 1000.0 / 60.0;
}

}  // namespace

TEST_CASE("the pose sampled at the audio time matches that time whatever the frame times") {
  const Animation animation = clockTake();
  const Take& take = animation.takes[0];
  SampleCursor cursor;
  double audio_ms = 0.0;
  double worst_ms = 0.0;
  long frames = 0;
  for (; audio_ms <= kTakeMs; audio_ms += frameMs(frames++)) {
    BoneTransform pose[1];
    sample(take, audio_ms, pose, 1, &cursor);
    worst_ms = std::max(worst_ms, std::abs(pose[0].translation.x * 1000.0 - audio_ms));
  }
  CHECK(frames > 30000);
  CHECK(worst_ms < 0.1);  // float seconds near 600 s resolve ~0.06 ms
  BoneTransform last[1];
  sample(take, kTakeMs + 5000.0, last, 1, &cursor);  // after the end: the last pose
  CHECK(last[0].translation.x * 1000.0 == Approx(kTakeMs).margin(0.1));
}

TEST_CASE("the audio clock follows a coarse, faster audio clock through stalls without drifting") {
  // The audio device's clock runs 0.05 % fast against the game's timer and reports its position
  // once per 1024-sample buffer at 48 kHz (21.3 ms steps); once, after 5 minutes, the device
  // glitches and jumps 2 s ahead. The pose must always show the true audio time within the
  // reporting granularity, with no error growing over the 10 minutes.
  const Animation animation = clockTake();
  const Take& take = animation.takes[0];
  const double rate = 1.0005;
  const double buffer_ms = 1024.0 / 48.0;
  AudioClock clock;
  SampleCursor cursor;
  double timer_ms = 0.0;
  double audio_offset_ms = 0.0;
  double worst_ms = 0.0, first_minute_sum = 0.0, last_minute_sum = 0.0;
  long first_minute_n = 0, last_minute_n = 0, frames = 0;
  bool glitched = false;
  clock.start(0.0);
  while (true) {
    const double dt = frameMs(frames++);
    timer_ms += dt;
    if (!glitched && timer_ms > 300000.0) {
      audio_offset_ms += 2000.0;
      glitched = true;
    }
    const double true_audio_ms = timer_ms * rate + audio_offset_ms;
    if (true_audio_ms > kTakeMs) break;
    const double reported_ms = std::floor(true_audio_ms / buffer_ms) * buffer_ms;
    const double t = clock.update(reported_ms, dt);
    BoneTransform pose[1];
    sample(take, t, pose, 1, &cursor);
    const double error_ms = pose[0].translation.x * 1000.0 - true_audio_ms;
    worst_ms = std::max(worst_ms, std::abs(error_ms));
    if (true_audio_ms < 60000.0) first_minute_sum += error_ms, ++first_minute_n;
    if (true_audio_ms > kTakeMs - 60000.0) last_minute_sum += error_ms, ++last_minute_n;
  }
  REQUIRE(first_minute_n > 1000);
  REQUIRE(last_minute_n > 1000);
  INFO("worst " << worst_ms << " ms");
  CHECK(worst_ms < buffer_ms + 2.0);
  const double first_mean = first_minute_sum / first_minute_n;
  const double last_mean = last_minute_sum / last_minute_n;
  INFO("mean error first minute " << first_mean << " ms, last minute " << last_mean << " ms");
  CHECK(std::abs(last_mean - first_mean) < 2.0);  // no drift
}

TEST_CASE("the audio clock never steps backwards except to follow a seek") {
  AudioClock clock;
  clock.start(1000.0);
  // A reported position that stalls while frames pass: time runs on by the frame time, then the
  // position catches up: time never decreases.
  double previous = clock.timeMs();
  const double reports[] = {1000, 1000, 1000, 1000, 1060, 1060, 1080, 1100};
  for (double report : reports) {
    const double t = clock.update(report, 16.0);
    CHECK(t >= previous);
    previous = t;
  }
  // A seek back by a second is followed at once.
  CHECK(clock.update(100.0, 16.0) == 100.0);
  // Without start(), the first update starts at the audio position.
  AudioClock fresh;
  CHECK(fresh.update(5000.0, 16.0) == 5000.0);
  CHECK(fresh.update(5016.0, 16.0) == Approx(5016.0));
}
