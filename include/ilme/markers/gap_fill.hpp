// Gap filling (thesis §3.2.2): every span where a marker was lost is replaced by values
// interpolated linearly in time between the last real observation before it and the first after
// it, and marked `interpolated`. A span at the start or the end of the clip holds the nearest real
// observation (also `interpolated`). A marker never observed stays `lost`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ilme/model/clip.hpp"

namespace ilme::markers {

struct GapFillOptions {
  // Longest span to fill, milliseconds; longer spans stay `lost`. Default 0 = no limit.
  std::int64_t max_gap_ms = 0;
};

struct GapFillSummary {
  std::vector<std::string> markers;
  std::vector<std::int64_t> filled;     // frames filled, per marker
  std::vector<std::int64_t> spans;      // spans filled, per marker
  std::vector<std::int64_t> left_lost;  // frames left lost (too long, or never observed)
  std::int64_t totalFilled() const;
  std::string brief() const;
};

// Fills the lost spans of a tracks clip (channels M.x, M.y, M.area) in place.
GapFillSummary fillGaps(Clip& tracks, const GapFillOptions& options = {});

}  // namespace ilme::markers
