#include "ilme/filters/one_euro.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <random>

using namespace ilme;
using ilme::filters::OneEuroFilter;
using ilme::filters::OneEuroOptions;

namespace {

Clip series(const std::vector<double>& values, std::int64_t step_ms = 100) {
  Clip clip(ChannelLayout({"x"}));
  for (std::size_t i = 0; i < values.size(); ++i) {
    Frame f(static_cast<std::int64_t>(i) * step_ms, 1);
    f.set(0, values[i]);
    clip.append(f);
  }
  return clip;
}

std::vector<double> run(const Clip& clip, const OneEuroOptions& options) {
  const auto frames = OneEuroFilter(options).run(clip.frames(), clip.channels());
  std::vector<double> out;
  for (const auto& f : frames) out.push_back(f.values[0]);
  return out;
}

OneEuroOptions causal(double min_cutoff_hz, double beta) {
  OneEuroOptions options;
  options.min_cutoff_hz = min_cutoff_hz;
  options.beta = beta;
  options.d_cutoff_hz = 1.0;
  options.zero_phase = false;
  return options;
}

}  // namespace

TEST_CASE("one euro matches hand-worked numbers for a step at 10 Hz") {
  // dt = 0.1 s. alpha(1 Hz) = 1 / (1 + 1 / (2 pi 0.1)) = 0.3858695.
  // beta = 0: y1 = 0.3858695, y2 = y1 + 0.3858695 (1 - y1) = 0.6228438.
  const auto flat = run(series({0, 1, 1}), causal(1.0, 0.0));
  CHECK(flat[0] == 0.0);
  CHECK(flat[1] == Approx(0.3858695).epsilon(1e-6));
  CHECK(flat[2] == Approx(0.6228438).epsilon(1e-6));
  // beta = 1: speed 10 /s, smoothed 3.858695 /s; cutoff 4.858695 Hz;
  // alpha = 1 / (1 + 1 / (2 pi 4.858695 0.1)) = 0.7532578.
  const auto adaptive = run(series({0, 1}), causal(1.0, 1.0));
  CHECK(adaptive[1] == Approx(0.7532578).epsilon(1e-6));
}

TEST_CASE("one euro keeps a constant signal constant and smooths jitter at rest") {
  for (bool zero_phase : {false, true}) {
    OneEuroOptions options = causal(1.0, 0.05);
    options.zero_phase = zero_phase;
    for (double v : run(series(std::vector<double>(30, 7.5), 33), options)) CHECK(v == Approx(7.5));

    std::mt19937 random(3);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::vector<double> noisy;
    for (int i = 0; i < 600; ++i) noisy.push_back(100.0 + noise(random));
    const auto out = run(series(noisy, 33), options);
    double sum_sq = 0;
    for (std::size_t i = 60; i < out.size(); ++i) sum_sq += (out[i] - 100.0) * (out[i] - 100.0);
    const double rms = std::sqrt(sum_sq / static_cast<double>(out.size() - 60));
    INFO("rest jitter RMS " << rms << " px for 1 px noise");
    CHECK(rms < 0.5);  // at least halved
  }
}

TEST_CASE("one euro lags less in fast motion with a larger beta") {
  // A ramp of 300 units/s sampled at 30 fps: a fixed 1 Hz low-pass trails it by about
  // speed / (2 pi fc) = 48 units; beta raises the cutoff and cuts the lag.
  std::vector<double> ramp;
  for (int i = 0; i < 90; ++i) ramp.push_back(300.0 * i / 30.0);
  const auto slow = run(series(ramp, 33), causal(1.0, 0.0));
  const auto fast = run(series(ramp, 33), causal(1.0, 0.1));
  const double lag_slow = ramp.back() - slow.back();
  const double lag_fast = ramp.back() - fast.back();
  INFO("lag beta 0: " << lag_slow << ", beta 0.1: " << lag_fast);
  CHECK(lag_slow > 30.0);
  CHECK(lag_fast < lag_slow / 3.0);
  // The zero-phase variant has no lag in the middle of the ramp.
  OneEuroOptions zero = causal(1.0, 0.1);
  zero.zero_phase = true;
  const auto centred = run(series(ramp, 33), zero);
  CHECK(centred[45] == Approx(ramp[45]).margin(1.0));
}

TEST_CASE("one euro skips lost samples without changing them") {
  Clip clip = series({0, 0, 50, 0, 0});
  clip.frameAt(2).states[0] = ValueState::lost;
  const auto frames = OneEuroFilter(causal(1.0, 0.0)).run(clip.frames(), clip.channels());
  CHECK(frames[2].values[0] == 50.0);
  CHECK(frames[2].states[0] == ValueState::lost);
  for (std::size_t i : {0, 1, 3, 4}) CHECK(frames[i].values[0] == 0.0);
}

TEST_CASE("one euro filters a rotation group as one unit quaternion across sign flips") {
  Clip clip(ChannelLayout({"jaw.qw", "jaw.qx", "jaw.qy", "jaw.qz"}));
  for (int i = 0; i < 20; ++i) {
    const double half = 0.01 * i;
    const double sign = (i % 2) ? -1.0 : 1.0;  // the same rotations, alternating hemispheres
    Frame f(i * 33, 4);
    f.set(0, sign * std::cos(half));
    f.set(1, sign * std::sin(half));
    f.set(2, 0.0);
    f.set(3, 0.0);
    clip.append(f);
  }
  OneEuroOptions options = causal(1.0, 0.0);
  options.zero_phase = true;
  const auto frames = OneEuroFilter(options).run(clip.frames(), clip.channels());
  for (int i = 0; i < 20; ++i) {
    const auto& v = frames[i].values;
    CHECK(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3] == Approx(1.0));
    // A smoothed version of the input angle (never a flip to the far side of the sphere).
    const double angle = 2.0 * std::atan2(std::abs(v[1]), std::abs(v[0]));
    CHECK(angle == Approx(0.02 * i).margin(0.05));
  }
}

TEST_CASE("one euro options name the bad field") {
  OneEuroOptions options;
  options.min_cutoff_hz = 0.0;
  CHECK_THAT(options.validate().message(), Catch::Contains("min_cutoff_hz"));
  options = OneEuroOptions{};
  options.beta = -1.0;
  CHECK_THAT(options.validate().message(), Catch::Contains("beta"));
  CHECK_THROWS_AS(OneEuroFilter(options), InputError);
}
