// The performance of a synthetic capture: what the actor's face does at each instant.
//
// Every capture starts the same way, so tests and the demo know where things are:
//   0.30, 0.60, 0.90 s   three taps on the helmet (the sync gesture: clicks in the audio, spikes
//                        in the accelerometer, a small jolt of the phone in the image);
//   1.05 .. 1.45 s       neutral held   (calibration time 1.25 s)
//   1.75 .. 2.15 s       minimum held   (1.95 s): lips puckered, brows frowning, corners in
//   2.40 .. 2.80 s       maximum held   (2.60 s): jaw open, wide smile, brows raised
//   3.30 .. 3.50 s       the lower lip tucked under the upper lip (its marker hidden)
// then, from 3.7 s to the end, a random (seeded) mix of speech, smiles, brow raises, frowns, jaw
// opening, puckers and rests, with blinks and more lower-lip tucks. No blinks during the holds.
#pragma once

#include <cstdint>
#include <vector>

namespace ilme::synth {

// Expression parameters; the face geometry (face_model.hpp) turns them into marker motion.
struct Expression {
  double jaw_open = 0.0;          // 0 closed .. 1 wide open
  double smile = 0.0;             // -1 frown (corners down and in) .. 0 .. 1 wide smile
  double brow = 0.0;              // -1 frown (brows down and together) .. 0 .. 1 raised
  double pucker = 0.0;            // 0 .. 1 lips pushed forward and together
  double blink = 0.0;             // 0 eyes open .. 1 closed
  bool lower_lip_hidden = false;  // the upper lip covers the lower lip (and its marker)
};

struct TimeSpan {
  double start_s = 0.0;
  double end_s = 0.0;
  bool contains(double t_s) const { return t_s >= start_s && t_s < end_s; }
};

// One of the three calibration expressions, held still over `hold`.
struct CalibrationPose {
  const char* name = "";  // "neutral", "min", "max"
  double time_s = 0.0;    // the middle of the hold: pick the frame nearest this
  TimeSpan hold;
  Expression expression;
};

class CaptureScript {
 public:
  // The script for `duration_s` seconds from `seed`.
  CaptureScript(std::uint64_t seed, double duration_s);

  // The face at time t (seconds, video time base). Smooth in t except for the lip-tuck flag.
  Expression at(double t_s) const;

  double duration_s() const { return duration_s_; }
  const std::vector<double>& tapTimes() const { return tap_times_s_; }
  const std::vector<CalibrationPose>& calibration() const { return calibration_; }
  const std::vector<TimeSpan>& lowerLipHidden() const { return hidden_; }
  // Spans when the actor speaks (audio is voiced there).
  const std::vector<TimeSpan>& speech() const { return speech_; }
  // Spans when a bigger glint (a few tens of px2 at 720p) shows in an eye.
  const std::vector<TimeSpan>& bigGlints() const { return big_glints_; }

  // Speech syllables: the jaw opens and closes once per syllable, the voice follows.
  struct Syllable {
    double start_s = 0.0;
    double duration_s = 0.0;
    double jaw_peak = 0.0;  // 0..1
    double pucker = 0.0;    // "oo"
    double smile = 0.0;     // "ee"
    double pitch_hz = 0.0;  // voice fundamental
  };
  const std::vector<Syllable>& syllables() const { return syllables_; }
  // Syllable envelope at t (0 outside syllables, sin^2 inside) and the syllable, if any.
  const Syllable* syllableAt(double t_s, double* envelope) const;

 private:
  struct Key {
    double time_s;
    Expression pose;
  };
  double duration_s_;
  std::vector<double> tap_times_s_;
  std::vector<CalibrationPose> calibration_;
  std::vector<Key> keys_;  // posed expression keyframes, smoothstep in between
  std::vector<Syllable> syllables_;
  std::vector<TimeSpan> speech_;
  std::vector<TimeSpan> hidden_;
  std::vector<TimeSpan> blinks_;
  std::vector<TimeSpan> big_glints_;
};

}  // namespace ilme::synth
