// Smoothing of marker tracks: the thesis's MovingAverage(2) against the One Euro filter, on
// synthetic marker motion with known truth (bench/README.md, "Smoothing").
//
// The truth is speech-like marker motion in pixels at a phone's variable frame rate (30 fps with
// +-3 ms jitter): rests, quick minimum-jerk moves of 4 to 40 px over 80 to 300 ms, and bursts of
// 3 to 6 Hz oscillation (a talking jaw). Detection noise is Gaussian. Per filter it prints the
// jitter at rest (RMS error where the truth is still), the RMS error in motion, the lag (the time
// shift that best aligns output and truth in motion), the amplitude kept at 5 Hz and the overall
// RMS. It then picks the One Euro settings (causal and zero-phase) that are as still at rest as
// MovingAverage(2) at both noise levels with the least motion error, and prints the defaults'.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "ilme/filters/moving_average.hpp"
#include "ilme/filters/one_euro.hpp"

using namespace ilme;

namespace {

constexpr double kPi = 3.14159265358979;

struct Truth {
  std::vector<std::int64_t> times_ms;
  std::vector<double> values;
  std::vector<bool> moving;   // inside a move or burst (plus 100 ms after)
  std::vector<bool> resting;  // at rest for at least 100 ms before and after
};

// Position at time t (ms) of a piecewise signal built segment by segment.
struct Segment {
  double start_ms, end_ms, from, to;
  bool oscillate;
  double freq_hz, amplitude;
};

double valueAt(const std::vector<Segment>& segments, double t) {
  // Segments are contiguous and sorted: find the one holding t.
  auto it = std::upper_bound(segments.begin(), segments.end(), t,
                             [](double time, const Segment& s) { return time < s.start_ms; });
  if (it != segments.begin()) {
    const Segment& s = *(it - 1);
    if (t >= s.end_ms) return segments.back().to;
    const double u = (t - s.start_ms) / (s.end_ms - s.start_ms);
    if (s.oscillate) {
      const double envelope = std::sin(kPi * u);  // fade in and out
      return s.from +
             s.amplitude * envelope * std::sin(2 * kPi * s.freq_hz * (t - s.start_ms) / 1000);
    }
    const double mj = u * u * u * (10 - 15 * u + 6 * u * u);  // minimum jerk
    return s.from + (s.to - s.from) * mj;
  }
  return segments.front().from;
}

std::vector<Segment> script(std::mt19937& random, double duration_ms) {
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<Segment> segments;
  double t = 0, x = 100;
  while (t < duration_ms) {
    const double rest = 150 + 900 * uni(random);
    segments.push_back({t, t + rest, x, x, false, 0, 0});
    t += rest;
    if (uni(random) < 0.3) {
      const double length = 400 + 800 * uni(random);
      segments.push_back({t, t + length, x, x, true, 3 + 3 * uni(random), 4 + 12 * uni(random)});
      t += length;
    } else {
      const double length = 80 + 220 * uni(random);
      const double to = 100 + (uni(random) - 0.5) * 2 * (4 + 36 * uni(random));
      segments.push_back({t, t + length, x, to, false, 0, 0});
      x = to;
      t += length;
    }
  }
  return segments;
}

struct Scores {
  double rest_rms = 0, motion_rms = 0, lag_ms = 0, gain_5hz = 0, overall_rms = 0;
};

Scores score(const std::vector<Segment>& segments, const Truth& truth,
             const std::vector<double>& out, const std::vector<double>& out_5hz,
             const std::vector<double>& truth_5hz) {
  Scores s;
  double rest_sum = 0, motion_sum = 0, all_sum = 0;
  long rest_n = 0, motion_n = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double e = out[i] - truth.values[i];
    all_sum += e * e;
    if (truth.resting[i]) rest_sum += e * e, ++rest_n;
    if (truth.moving[i]) motion_sum += e * e, ++motion_n;
  }
  s.rest_rms = std::sqrt(rest_sum / std::max(1L, rest_n));
  s.motion_rms = std::sqrt(motion_sum / std::max(1L, motion_n));
  s.overall_rms = std::sqrt(all_sum / static_cast<double>(out.size()));
  double best = 1e300;
  for (double shift = -100; shift <= 100; shift += 1) {
    double sum = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (!truth.moving[i]) continue;
      const double e = out[i] - valueAt(segments, static_cast<double>(truth.times_ms[i]) - shift);
      sum += e * e;
    }
    if (sum < best) best = sum, s.lag_ms = shift;
  }
  double num = 0, den = 0;
  for (std::size_t i = 0; i < out_5hz.size(); ++i) {
    num += out_5hz[i] * truth_5hz[i];
    den += truth_5hz[i] * truth_5hz[i];
  }
  s.gain_5hz = num / den;
  return s;
}

Clip clipOf(const std::vector<std::int64_t>& times, const std::vector<double>& values) {
  Clip clip(ChannelLayout({"m.x"}));
  for (std::size_t i = 0; i < times.size(); ++i) {
    Frame f(times[i], 1);
    f.set(0, values[i]);
    clip.append(f);
  }
  return clip;
}

std::vector<double> run(const IFilter* filter, const Clip& clip) {
  std::vector<double> out;
  if (!filter) {
    for (const auto& f : clip.frames()) out.push_back(f.values[0]);
    return out;
  }
  for (const auto& f : filter->run(clip.frames(), clip.channels())) out.push_back(f.values[0]);
  return out;
}

}  // namespace

int main() {
  std::mt19937 random(2013);
  const double duration_ms = 120000;
  const auto segments = script(random, duration_ms);
  Truth truth;
  std::uniform_real_distribution<double> jitter(-3.0, 3.0);
  double t = 0;
  while (t < duration_ms) {
    truth.times_ms.push_back(std::llround(t));
    t += 1000.0 / 30.0 + jitter(random);
  }
  for (auto time : truth.times_ms)
    truth.values.push_back(valueAt(segments, static_cast<double>(time)));
  for (auto time : truth.times_ms) {
    bool moving = false, near_motion = false;
    for (const auto& s : segments) {
      const bool is_motion = s.oscillate || s.from != s.to;
      if (!is_motion) continue;
      if (time >= s.start_ms && time < s.end_ms + 100) moving = true;
      if (time >= s.start_ms - 100 && time < s.end_ms + 100) near_motion = true;
    }
    truth.moving.push_back(moving);
    truth.resting.push_back(!near_motion);
  }
  // A pure 5 Hz, 10 px oscillation on the same times, for the amplitude kept.
  std::vector<double> truth_5hz;
  for (auto time : truth.times_ms) truth_5hz.push_back(10 * std::sin(2 * kPi * 5 * time / 1000.0));

  // Two noise levels: a sharp 720p marker (0.3 px) and a soft or small one (1 px).
  const std::vector<double> noise_levels = {0.3, 1.0};
  std::vector<Clip> clips, clips_5hz;
  for (double noise_px : noise_levels) {
    std::normal_distribution<double> noise(0.0, noise_px);
    std::vector<double> noisy = truth.values, noisy_5hz = truth_5hz;
    for (auto& v : noisy) v += noise(random);
    for (auto& v : noisy_5hz) v += noise(random);
    clips.push_back(clipOf(truth.times_ms, noisy));
    clips_5hz.push_back(clipOf(truth.times_ms, noisy_5hz));
  }
  auto evaluate = [&](const IFilter* filter, std::size_t level) {
    return score(segments, truth, run(filter, clips[level]), run(filter, clips_5hz[level]),
                 truth_5hz);
  };
  filters::MovingAverageFilter ma2({2, {}});
  std::vector<Scores> ma2_scores;
  for (std::size_t level = 0; level < noise_levels.size(); ++level) {
    ma2_scores.push_back(evaluate(&ma2, level));
  }

  // The choice: as still at rest as the thesis's MovingAverage(2) (rest jitter no higher at either
  // noise level), and the least error in motion (mean over both levels) among those.
  filters::OneEuroOptions chosen[2];
  bool found[2] = {false, false};
  for (int zero_phase = 0; zero_phase < 2; ++zero_phase) {
    double best_motion = 1e300;
    for (double min_cutoff : {0.3, 0.5, 1.0, 1.5, 2.0, 3.0}) {
      for (double beta : {0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0}) {
        for (double d_cutoff : {1.0, 3.0}) {
          filters::OneEuroOptions o;
          o.min_cutoff_hz = min_cutoff;
          o.beta = beta;
          o.d_cutoff_hz = d_cutoff;
          o.zero_phase = zero_phase == 1;
          filters::OneEuroFilter f(o);
          bool still_enough = true;
          double motion = 0;
          for (std::size_t level = 0; level < noise_levels.size(); ++level) {
            const Scores sc = evaluate(&f, level);
            still_enough = still_enough && sc.rest_rms <= ma2_scores[level].rest_rms;
            motion += sc.motion_rms / static_cast<double>(noise_levels.size());
          }
          if (still_enough && motion < best_motion) {
            best_motion = motion;
            chosen[zero_phase] = o;
            found[zero_phase] = true;
          }
        }
      }
    }
  }

  filters::OneEuroFilter causal(chosen[0]), zero(chosen[1]);
  filters::OneEuroFilter defaults(filters::OneEuroOptions{});
  filters::MovingAverageFilter ma1({1, {}});
  for (std::size_t level = 0; level < noise_levels.size(); ++level) {
    std::printf("\nnoise %.1f px, %zu frames (%.0f s at ~30 fps)\n", noise_levels[level],
                clips[level].size(), duration_ms / 1000);
    std::printf("%-52s %8s %10s %6s %8s %8s\n", "filter", "rest RMS", "motion RMS", "lag ms",
                "5 Hz amp", "all RMS");
    auto report = [&](const std::string& name, const IFilter* filter) {
      const Scores sc = evaluate(filter, level);
      std::printf("%-52s %8.3f %10.3f %6.0f %8.3f %8.3f\n", name.c_str(), sc.rest_rms,
                  sc.motion_rms, sc.lag_ms, sc.gain_5hz, sc.overall_rms);
      return sc;
    };
    report("raw", nullptr);
    const Scores ma = report("moving-average(2) (thesis)", &ma2);
    report("moving-average(1)", &ma1);
    for (int k = 0; k < 2; ++k) {
      const filters::OneEuroFilter& f = k == 0 ? causal : zero;
      if (found[k]) {
        report("chosen " + f.name() + ", d " + std::to_string(chosen[k].d_cutoff_hz).substr(0, 3) +
                   " Hz",
               &f);
      } else {
        std::printf("chosen %s: no setting of the grid is as still at rest as moving-average(2)\n",
                    k == 0 ? "causal one-euro" : "zero-phase one-euro");
      }
    }
    const Scores d = report("default " + defaults.name(), &defaults);
    filters::OneEuroOptions causal_defaults;
    causal_defaults.zero_phase = false;
    filters::OneEuroFilter causal_default(causal_defaults);
    report("default settings, causal: " + causal_default.name(), &causal_default);
    std::printf(
        "default one-euro / moving-average(2): rest jitter %.2f, motion RMS %.2f, "
        "5 Hz amplitude %.2f, all RMS %.2f\n",
        d.rest_rms / ma.rest_rms, d.motion_rms / ma.motion_rms, d.gain_5hz / ma.gain_5hz,
        d.overall_rms / ma.overall_rms);
  }
  return 0;
}
