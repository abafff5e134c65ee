// AudioClock: the time to sample an animation at, taken from the audio's playback position (thesis
// §11: lips stay in sync only if the timestamp comes from the audio clip, never from a separate
// timer, which drifts under load).
//
// Audio devices report their position coarsely (once per buffer, 10 to 40 ms) and sometimes jump.
// AudioClock runs a smooth per-frame time forward by the game's elapsed (monotonic) frame time and
// pulls it toward the reported audio position every frame, so:
//  - between audio updates the pose still moves every frame (no stepping at the buffer rate);
//  - a frame-time spike is covered by the elapsed time, so the pose lands on the audio time at
//  once;
//  - a speed difference between the audio device's clock and the game's timer cannot accumulate:
//    the error stays bounded by about the audio position's granularity, however long the take;
//  - an error beyond `snap_ms` (a seek, a stall of the audio device) is jumped over at once.
// The time never steps backwards except by a snap. C++17, no allocation.
#pragma once

namespace ilme::runtime {

struct AudioClockOptions {
  // Fraction of the remaining error removed per second of play, 1/s; default 4. Higher follows a
  // jumpy audio position more closely (and jitters with it); lower is smoother but slower to
  // absorb a clock-rate difference (steady error = rate difference / this).
  double correction_per_s = 4.0;
  // An error larger than this is snapped to at once, ms; default 120. Keep it above the audio
  // device's reporting granularity plus the longest expected frame.
  double snap_ms = 120.0;
};

class AudioClock {
 public:
  explicit AudioClock(AudioClockOptions options = {}) : options_(options) {}

  // (Re)starts at the audio's position: at playback start and after a seek.
  void start(double audio_position_ms) {
    time_ms_ = audio_position_ms;
    started_ = true;
  }
  // One call per game frame: the audio's reported position (ms) and the monotonic time elapsed
  // since the previous call (ms, >= 0). Returns the time to sample at (timeMs()). The first call
  // without start() starts at `audio_position_ms`.
  double update(double audio_position_ms, double elapsed_ms);
  double timeMs() const { return time_ms_; }

 private:
  AudioClockOptions options_;
  double time_ms_ = 0.0;
  bool started_ = false;
};

}  // namespace ilme::runtime
