#include "ilme/markers/gap_fill.hpp"

#include <numeric>

#include "ilme/model/clip_csv.hpp"

namespace ilme::markers {

std::int64_t GapFillSummary::totalFilled() const {
  return std::accumulate(filled.begin(), filled.end(), std::int64_t{0});
}

std::string GapFillSummary::brief() const {
  std::int64_t span_count = std::accumulate(spans.begin(), spans.end(), std::int64_t{0});
  std::int64_t left = std::accumulate(left_lost.begin(), left_lost.end(), std::int64_t{0});
  return std::to_string(totalFilled()) + " values interpolated in " + std::to_string(span_count) +
         " gaps" + (left > 0 ? ", " + std::to_string(left) + " left lost" : "");
}

GapFillSummary fillGaps(Clip& tracks, const GapFillOptions& options) {
  GapFillSummary summary;
  summary.markers = trackMarkers(tracks.channels());
  const std::size_t m = summary.markers.size();
  summary.filled.assign(m, 0);
  summary.spans.assign(m, 0);
  summary.left_lost.assign(m, 0);
  const std::size_t frames = tracks.size();
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t c = k * 3;
    std::size_t f = 0;
    while (f < frames) {
      if (tracks[f].states[c] != ValueState::lost) {
        ++f;
        continue;
      }
      std::size_t end = f;  // one past the span
      while (end < frames && tracks[end].states[c] == ValueState::lost) ++end;
      const bool has_before = f > 0 && tracks[f - 1].isReal(c);
      const bool has_after = end < frames && tracks[end].isReal(c);
      const std::int64_t span_ms = (has_after ? tracks[end].time_ms : tracks[end - 1].time_ms) -
                                   (has_before ? tracks[f - 1].time_ms : tracks[f].time_ms);
      const bool too_long = options.max_gap_ms > 0 && span_ms > options.max_gap_ms;
      if ((!has_before && !has_after) || too_long) {
        summary.left_lost[k] += static_cast<std::int64_t>(end - f);
        f = end;
        continue;
      }
      for (std::size_t g = f; g < end; ++g) {
        Frame& frame = tracks.frameAt(g);
        for (std::size_t d = 0; d < 3; ++d) {
          double value;
          if (has_before && has_after) {
            const Frame& a = tracks[f - 1];
            const Frame& b = tracks[end];
            const double t = static_cast<double>(frame.time_ms - a.time_ms) /
                             static_cast<double>(b.time_ms - a.time_ms);
            value = a.values[c + d] + t * (b.values[c + d] - a.values[c + d]);
          } else {
            value = has_before ? tracks[f - 1].values[c + d] : tracks[end].values[c + d];
          }
          frame.set(c + d, value, ValueState::interpolated);
        }
      }
      summary.filled[k] += static_cast<std::int64_t>(end - f);
      ++summary.spans[k];
      f = end;
    }
  }
  return summary;
}

}  // namespace ilme::markers
