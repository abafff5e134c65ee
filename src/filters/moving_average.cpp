#include "ilme/filters/moving_average.hpp"

#include <algorithm>
#include <cmath>

namespace ilme::filters {

Status MovingAverageOptions::validate() const {
  if (window_size < 0) {
    return Status::invalid("window_size is " + std::to_string(window_size) +
                           "; it must be 0 or more samples");
  }
  return Status::ok();
}

MovingAverageFilter::MovingAverageFilter(MovingAverageOptions options)
    : options_(std::move(options)) {
  throwIfInvalid(options_.validate(), "moving average");
}

std::string MovingAverageFilter::name() const {
  return "moving-average(" + std::to_string(options_.window_size) + ")";
}

std::vector<Frame> MovingAverageFilter::run(const std::vector<Frame>& frames,
                                            const ChannelLayout& layout) const {
  std::vector<bool> selected(layout.size(), options_.channels.empty());
  for (const auto& name : options_.channels) selected[layout.index(name)] = true;

  const auto n = static_cast<std::ptrdiff_t>(frames.size());
  const std::ptrdiff_t w = options_.window_size;
  std::vector<Frame> out = frames;

  // Plain channels: a running sum over real values keeps the cost O(n) per channel.
  for (std::size_t c = 0; c < layout.size(); ++c) {
    if (!selected[c] || layout.isRotationChannel(c)) continue;
    double sum = 0.0;
    std::ptrdiff_t count = 0;
    std::ptrdiff_t lo = 0, hi = -1;  // current window [lo, hi]
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      const std::ptrdiff_t want_hi = std::min(n - 1, i + w);
      const std::ptrdiff_t want_lo = std::max<std::ptrdiff_t>(0, i - w);
      while (hi < want_hi) {
        ++hi;
        if (frames[hi].isReal(c)) sum += frames[hi].values[c], ++count;
      }
      while (lo < want_lo) {
        if (frames[lo].isReal(c)) sum -= frames[lo].values[c], --count;
        ++lo;
      }
      if (frames[i].isReal(c) && count > 0) out[i].values[c] = sum / static_cast<double>(count);
    }
  }

  // Rotation groups: mean of sign-aligned quaternions, renormalized.
  for (std::size_t s : layout.rotationStarts()) {
    if (!selected[s]) continue;
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      if (!frames[i].isReal(s)) continue;
      const double* centre = &frames[i].values[s];
      double acc[4] = {0, 0, 0, 0};
      for (std::ptrdiff_t j = std::max<std::ptrdiff_t>(0, i - w); j <= std::min(n - 1, i + w);
           ++j) {
        if (!frames[j].isReal(s)) continue;
        const double* q = &frames[j].values[s];
        const double dot = q[0] * centre[0] + q[1] * centre[1] + q[2] * centre[2] + q[3] * centre[3];
        const double sign = dot < 0 ? -1.0 : 1.0;
        for (int k = 0; k < 4; ++k) acc[k] += sign * q[k];
      }
      const double norm = std::sqrt(acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2] +
                                    acc[3] * acc[3]);
      if (norm > 0) {
        for (int k = 0; k < 4; ++k) out[i].values[s + k] = acc[k] / norm;
      }
    }
  }
  return out;
}

}  // namespace ilme::filters
