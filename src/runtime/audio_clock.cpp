#include "ilme/runtime/audio_clock.hpp"

#include <algorithm>
#include <cmath>

namespace ilme::runtime {

double AudioClock::update(double audio_position_ms, double elapsed_ms) {
  if (!started_) {
    start(audio_position_ms);
    return time_ms_;
  }
  elapsed_ms = std::max(0.0, elapsed_ms);
  const double predicted_ms = time_ms_ + elapsed_ms;
  const double error_ms = audio_position_ms - predicted_ms;
  if (std::abs(error_ms) > options_.snap_ms) {
    time_ms_ = audio_position_ms;  // a seek or a stalled device: jump, do not glide
    return time_ms_;
  }
  // Remove a share of the error proportional to the time that passed (frame-rate independent).
  const double share = std::min(1.0, options_.correction_per_s * elapsed_ms / 1000.0);
  // Never step backwards by a correction: at worst the time holds still for a frame.
  time_ms_ = std::max(time_ms_, predicted_ms + error_ms * share);
  return time_ms_;
}

}  // namespace ilme::runtime
