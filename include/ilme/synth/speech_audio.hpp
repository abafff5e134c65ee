// The sound track of a synthetic capture: a voice that follows the script's syllables (so lip
// sync can be checked against the jaw), breath noise at consonants, room noise, and sharp taps
// (clicks) at the script's tap times (the sync gesture).
#pragma once

#include <cstdint>
#include <vector>

#include "ilme/model/status.hpp"
#include "ilme/synth/script.hpp"

namespace ilme::synth {

struct SpeechAudioOptions {
  int rate_hz = 48000;        // sample rate
  double voice_level = 0.25;  // peak voice amplitude (full scale 1); 0 = taps only
  double tap_level = 0.9;     // peak tap amplitude
  double room_noise = 0.003;  // RMS of the background hiss
  std::uint64_t seed = 1;
  Status validate() const;
};

// Mono PCM in [-1, 1] for the script's whole duration. A tap at time T starts at sample
// round(T * rate_hz) with its largest sample within the first 0.5 ms.
std::vector<float> synthesizeSpeechAudio(const CaptureScript& script,
                                         const SpeechAudioOptions& options);

}  // namespace ilme::synth
