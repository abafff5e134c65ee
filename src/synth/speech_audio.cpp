#include "ilme/synth/speech_audio.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "random.hpp"

namespace ilme::synth {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

Status SpeechAudioOptions::validate() const {
  if (rate_hz < 8000 || rate_hz > 96000) {
    return Status::invalid("audio rate " + std::to_string(rate_hz) + " Hz must be 8000..96000");
  }
  if (!(voice_level >= 0.0 && voice_level <= 1.0) || !(tap_level >= 0.0 && tap_level <= 1.0) ||
      !(room_noise >= 0.0 && room_noise <= 0.1)) {
    return Status::invalid("voice_level and tap_level must be in [0, 1], room_noise in [0, 0.1]");
  }
  return Status::ok();
}

std::vector<float> synthesizeSpeechAudio(const CaptureScript& script,
                                         const SpeechAudioOptions& options) {
  throwIfInvalid(options.validate(), "synthetic audio");
  const double rate = options.rate_hz;
  const auto total = static_cast<std::size_t>(std::ceil(script.duration_s() * rate));
  std::vector<float> pcm(total, 0.0f);
  Random random(options.seed ^ 0x51ED270B27C3A1F5ull);

  // Voice: harmonics of a gliding pitch, shaped by two formants that follow the mouth.
  constexpr int kHarmonics = 14;
  double phase = 0.0;
  double weights[kHarmonics] = {0};
  const std::size_t block = static_cast<std::size_t>(rate / 1000.0);  // 1 ms
  double envelope = 0.0;
  double pitch = 120.0;
  double breath = 0.0;
  double lowpass = 0.0;
  for (std::size_t start = 0; start < total; start += block) {
    const double t = static_cast<double>(start) / rate;
    double syllable_envelope = 0.0;
    const CaptureScript::Syllable* syllable = script.syllableAt(t, &syllable_envelope);
    if (syllable != nullptr) {
      const double phase_in = (t - syllable->start_s) / syllable->duration_s;
      pitch = syllable->pitch_hz * (1.0 + 0.06 * std::sin(kPi * phase_in)) *
              (1.0 + 0.01 * std::sin(2.0 * kPi * 5.5 * t));
      // A breathy consonant at the start of some syllables.
      if (phase_in < 0.12 && std::fmod(syllable->start_s * 7.3, 1.0) < 0.5) breath = 1.0;
    }
    const Expression e = script.at(t);
    const double f1 = 300.0 + 550.0 * e.jaw_open;
    const double f2 = 1500.0 + 600.0 * e.smile - 700.0 * e.pucker;
    for (int k = 0; k < kHarmonics; ++k) {
      const double f = pitch * (k + 1);
      weights[k] = (std::exp(-std::pow((f - f1) / 180.0, 2)) +
                    0.6 * std::exp(-std::pow((f - f2) / 250.0, 2)) + 0.08) /
                   (1.0 + 0.15 * k);
    }
    const double target = syllable_envelope;
    const std::size_t stop = std::min(total, start + block);
    for (std::size_t i = start; i < stop; ++i) {
      envelope += (target - envelope) * 0.02;
      phase += 2.0 * kPi * pitch / rate;
      if (phase > 2.0 * kPi) phase -= 2.0 * kPi;
      double voice = 0.0;
      // sin(k * phase) by the Chebyshev recurrence.
      const double c2 = 2.0 * std::cos(phase);
      double s_prev = 0.0;
      double s_cur = std::sin(phase);
      for (int k = 0; k < kHarmonics; ++k) {
        voice += weights[k] * s_cur;
        const double s_next = c2 * s_cur - s_prev;
        s_prev = s_cur;
        s_cur = s_next;
      }
      const double white = random.uniform(-1.0, 1.0);
      lowpass += (white - lowpass) * 0.3;
      const double hiss = white - lowpass;  // high-passed: breath and "s" sounds
      breath *= 0.9995;
      const double sample = options.voice_level * (0.45 * envelope * voice + 0.5 * breath * hiss) +
                            options.room_noise * 1.7 * white;
      pcm[i] = static_cast<float>(sample);
    }
  }

  // Taps: a knock on the helmet, a sharp attack decaying in a few milliseconds.
  for (double tap : script.tapTimes()) {
    const auto first = static_cast<std::size_t>(std::lround(tap * rate));
    const auto length = static_cast<std::size_t>(0.03 * rate);
    for (std::size_t k = 0; k < length && first + k < total; ++k) {
      const double dt = static_cast<double>(k) / rate;
      const double decay = std::exp(-dt / 0.0025);
      const double ring = std::sin(2.0 * kPi * 1800.0 * dt + 0.5 * kPi);
      const double click =
          options.tap_level * decay * (0.7 * ring + 0.3 * random.uniform(-1.0, 1.0));
      pcm[first + k] = static_cast<float>(std::clamp(pcm[first + k] + click, -1.0, 1.0));
    }
  }
  return pcm;
}

}  // namespace ilme::synth
