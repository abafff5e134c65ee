// MovingAverageFilter (thesis §3.5): each value becomes the mean of the values from
// `window_size` samples before to `window_size` samples after it (2 * window_size + 1 samples);
// near the ends the window holds what is available. Only real values are averaged: a lost or
// missing value is neither used nor changed. Rotation groups are averaged as quaternions (signs
// aligned to the centre sample, then normalized).
#pragma once

#include <string>
#include <vector>

#include "ilme/model/clip.hpp"
#include "ilme/model/status.hpp"

namespace ilme::filters {

struct MovingAverageOptions {
  int window_size = 2;  // samples on each side; the thesis uses 2 for markers, 60 for accelerometer
  // Channels to smooth, by name; empty = every channel.
  std::vector<std::string> channels;

  Status validate() const;
};

class MovingAverageFilter : public IFilter {
 public:
  explicit MovingAverageFilter(MovingAverageOptions options);
  std::vector<Frame> run(const std::vector<Frame>& frames,
                         const ChannelLayout& layout) const override;
  std::string name() const override;

 private:
  MovingAverageOptions options_;
};

}  // namespace ilme::filters
