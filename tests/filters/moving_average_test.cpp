#include <catch2/catch.hpp>

#include "ilme/filters/moving_average.hpp"

using namespace ilme;
using ilme::filters::MovingAverageFilter;
using ilme::filters::MovingAverageOptions;

namespace {

Clip ramp(const std::vector<double>& values) {
  Clip clip(ChannelLayout({"x"}));
  for (std::size_t i = 0; i < values.size(); ++i) {
    Frame f(static_cast<std::int64_t>(i) * 10, 1);
    f.set(0, values[i]);
    clip.append(f);
  }
  return clip;
}

std::vector<double> valuesOf(const Clip& clip) {
  std::vector<double> out;
  for (const auto& f : clip.frames()) out.push_back(f.values[0]);
  return out;
}

}  // namespace

TEST_CASE("moving average with window 2 matches hand-worked numbers, fewer samples at the ends") {
  // Window 2: samples i-2 .. i+2.
  // i=0: (1+2+6)/3 = 3;  i=1: (1+2+6+3)/4 = 3;  i=2: (1+2+6+3+8)/5 = 4
  // i=3: (2+6+3+8+0)/5 = 3.8;  i=4: (6+3+8+0)/4 = 4.25;  i=5: (3+8+0)/3 = 11/3
  Clip clip = ramp({1, 2, 6, 3, 8, 0});
  clip.addFilter(std::make_shared<MovingAverageFilter>(MovingAverageOptions{2, {}}));
  const auto out = valuesOf(clip.filter());
  REQUIRE(out.size() == 6);
  CHECK(out[0] == Approx(3.0));
  CHECK(out[1] == Approx(3.0));
  CHECK(out[2] == Approx(4.0));
  CHECK(out[3] == Approx(3.8));
  CHECK(out[4] == Approx(4.25));
  CHECK(out[5] == Approx(11.0 / 3.0));
}

TEST_CASE("moving average leaves the unfiltered clip unchanged and keeps the times") {
  Clip clip = ramp({0, 10, 0});
  clip.addFilter(std::make_shared<MovingAverageFilter>(MovingAverageOptions{1, {}}));
  const Clip filtered = clip.filter();
  CHECK(valuesOf(clip) == std::vector<double>{0, 10, 0});
  CHECK(filtered[2].time_ms == 20);
  CHECK(filtered[1].values[0] == Approx(10.0 / 3.0));
}

TEST_CASE("moving average skips lost samples and does not change them") {
  Clip clip(ChannelLayout({"x"}));
  const double values[] = {1, 100, 3};
  for (int i = 0; i < 3; ++i) {
    Frame f(i, 1);
    f.set(0, values[i], i == 1 ? ValueState::lost : ValueState::observed);
    clip.append(f);
  }
  clip.addFilter(std::make_shared<MovingAverageFilter>(MovingAverageOptions{1, {}}));
  const Clip out = clip.filter();
  CHECK(out[0].values[0] == Approx(1.0));  // window 0..1 holds one real sample
  CHECK(out[1].values[0] == 100.0);
  CHECK(out[1].states[0] == ValueState::lost);
  CHECK(out[2].values[0] == Approx(3.0));
}

TEST_CASE("filters in a chain run in order") {
  Clip clip = ramp({0, 0, 9, 0, 0});
  clip.addFilter(std::make_shared<MovingAverageFilter>(MovingAverageOptions{1, {}}));
  clip.addFilter(std::make_shared<MovingAverageFilter>(MovingAverageOptions{1, {}}));
  // After one pass: 0, 3, 3, 3, 0. After two: 1.5, 2, 3, 2, 1.5.
  const auto out = valuesOf(clip.filter());
  CHECK(out[0] == Approx(1.5));
  CHECK(out[1] == Approx(2.0));
  CHECK(out[2] == Approx(3.0));
}

TEST_CASE("a negative moving-average window is refused by name") {
  MovingAverageOptions options;
  options.window_size = -1;
  CHECK_FALSE(options.validate().isOk());
  CHECK(options.validate().message().find("window_size") != std::string::npos);
}
