#include "ilme/synth/script.hpp"

#include <algorithm>
#include <cmath>

#include "random.hpp"

namespace ilme::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

Expression mix(const Expression& a, const Expression& b, double t) {
  Expression e;
  e.jaw_open = a.jaw_open + (b.jaw_open - a.jaw_open) * t;
  e.smile = a.smile + (b.smile - a.smile) * t;
  e.brow = a.brow + (b.brow - a.brow) * t;
  e.pucker = a.pucker + (b.pucker - a.pucker) * t;
  return e;
}

Expression pose(double jaw, double smile, double brow, double pucker) {
  Expression e;
  e.jaw_open = jaw;
  e.smile = smile;
  e.brow = brow;
  e.pucker = pucker;
  return e;
}

const Expression kNeutral{};
const Expression kMin = pose(0.0, -0.35, -1.0, 1.0);
const Expression kMax = pose(1.0, 1.0, 1.0, 0.0);

}  // namespace

CaptureScript::CaptureScript(std::uint64_t seed, double duration_s) : duration_s_(duration_s) {
  Random root(seed);
  Random segments = root.fork(1);
  Random eyes = root.fork(2);

  tap_times_s_ = {0.30, 0.60, 0.90};
  calibration_ = {
      {"neutral", 1.25, {1.05, 1.45}, kNeutral},
      {"min", 1.95, {1.75, 2.15}, kMin},
      {"max", 2.60, {2.40, 2.80}, kMax},
  };
  keys_ = {{0.0, kNeutral}, {1.50, kNeutral}, {1.75, kMin},     {2.15, kMin},
           {2.40, kMax},    {2.80, kMax},     {3.15, kNeutral}, {3.70, kNeutral}};
  hidden_.push_back({3.30, 3.50});

  // Random segments from 3.7 s on, each ending back at neutral.
  double t = 3.70;
  const double end = duration_s + 1.0;
  while (t < end) {
    const double kind = segments.uniform();
    if (kind < 0.40) {  // speech
      const double length = segments.uniform(1.5, 4.0);
      const double stop = t + length;
      speech_.push_back({t, stop});
      double s = t;
      const double base_pitch = segments.uniform(105.0, 175.0);
      while (s < stop) {
        Syllable syllable;
        syllable.start_s = s;
        syllable.duration_s = segments.uniform(0.15, 0.30);
        syllable.jaw_peak = segments.uniform(0.15, 0.60);
        if (segments.chance(0.2)) syllable.pucker = segments.uniform(0.3, 0.6);
        if (segments.chance(0.2)) syllable.smile = segments.uniform(0.2, 0.4);
        syllable.pitch_hz = base_pitch * segments.uniform(0.85, 1.2);
        syllables_.push_back(syllable);
        s += syllable.duration_s + (segments.chance(0.15) ? segments.uniform(0.05, 0.25) : 0.0);
      }
      keys_.push_back({s, kNeutral});
      t = s;
    } else {
      Expression target;
      double hold = segments.uniform(0.4, 1.2);
      if (kind < 0.52) {
        target = pose(0.0, segments.uniform(0.6, 1.0), segments.uniform(0.0, 0.3), 0.0);
      } else if (kind < 0.62) {
        target = pose(0.0, 0.0, segments.uniform(0.6, 1.0), 0.0);
      } else if (kind < 0.72) {
        target = pose(0.0, -segments.uniform(0.3, 0.7), -segments.uniform(0.6, 1.0), 0.0);
      } else if (kind < 0.82) {
        target = pose(segments.uniform(0.7, 1.0), 0.0, segments.uniform(0.0, 0.5), 0.0);
      } else if (kind < 0.86) {
        target = pose(0.0, 0.0, 0.0, segments.uniform(0.6, 1.0));
      } else {  // rest, maybe with the lower lip tucked in
        hold = segments.uniform(0.8, 1.6);
        if (segments.chance(0.8)) {
          const double start = t + segments.uniform(0.2, hold - 0.45);
          hidden_.push_back({start, start + segments.uniform(0.12, 0.30)});
        }
        keys_.push_back({t + hold, kNeutral});
        t += hold;
        continue;
      }
      const double ramp = segments.uniform(0.18, 0.35);
      keys_.push_back({t + ramp, target});
      keys_.push_back({t + ramp + hold, target});
      keys_.push_back({t + 2.0 * ramp + hold, kNeutral});
      t += 2.0 * ramp + hold + segments.uniform(0.1, 0.4);
      keys_.push_back({t, kNeutral});
    }
  }

  // Blinks every 2..5 s after the calibration, 0.12..0.2 s long, never in a hold.
  for (double b = 3.9 + eyes.uniform(0.0, 1.5); b < end; b += eyes.uniform(2.0, 5.0)) {
    blinks_.push_back({b, b + eyes.uniform(0.12, 0.20)});
  }
  // Now and then a bigger glint, 0.3..0.8 s.
  for (double g = 4.5 + eyes.uniform(0.0, 3.0); g < end; g += eyes.uniform(4.0, 9.0)) {
    big_glints_.push_back({g, g + eyes.uniform(0.3, 0.8)});
  }
}

const CaptureScript::Syllable* CaptureScript::syllableAt(double t_s, double* envelope) const {
  *envelope = 0.0;
  auto it = std::upper_bound(syllables_.begin(), syllables_.end(), t_s,
                             [](double t, const Syllable& s) { return t < s.start_s; });
  if (it == syllables_.begin()) return nullptr;
  --it;
  const double phase = (t_s - it->start_s) / it->duration_s;
  if (phase < 0.0 || phase >= 1.0) return nullptr;
  const double s = std::sin(kPi * phase);
  *envelope = s * s;
  return &*it;
}

Expression CaptureScript::at(double t_s) const {
  // Posed part: smoothstep between keyframes.
  Expression e;
  auto it = std::upper_bound(keys_.begin(), keys_.end(), t_s,
                             [](double t, const Key& k) { return t < k.time_s; });
  if (it == keys_.begin()) {
    e = keys_.front().pose;
  } else if (it == keys_.end()) {
    e = keys_.back().pose;
  } else {
    const Key& a = *(it - 1);
    const Key& b = *it;
    const double span = b.time_s - a.time_s;
    e = mix(a.pose, b.pose, span > 0.0 ? smoothstep((t_s - a.time_s) / span) : 1.0);
  }
  // Speech on top.
  double envelope = 0.0;
  if (const Syllable* s = syllableAt(t_s, &envelope)) {
    e.jaw_open += s->jaw_peak * envelope;
    e.pucker += s->pucker * envelope;
    e.smile += s->smile * envelope;
  }
  e.jaw_open = std::clamp(e.jaw_open, 0.0, 1.0);
  e.pucker = std::clamp(e.pucker, 0.0, 1.0);
  e.smile = std::clamp(e.smile, -1.0, 1.0);
  e.brow = std::clamp(e.brow, -1.0, 1.0);
  for (const TimeSpan& b : blinks_) {
    if (t_s < b.start_s - 0.05) break;
    if (t_s < b.end_s + 0.05 && t_s >= b.start_s - 0.05) {
      const double phase = (t_s - (b.start_s - 0.05)) / (b.end_s - b.start_s + 0.1);
      e.blink = std::sin(kPi * std::clamp(phase, 0.0, 1.0));
    }
  }
  for (const TimeSpan& h : hidden_) {
    if (h.contains(t_s)) {
      e.lower_lip_hidden = true;
      e.jaw_open = 0.0;  // the lips are pressed: no opening while tucked
    }
  }
  return e;
}

}  // namespace ilme::synth
