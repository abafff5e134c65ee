// What a tracks clip (clip_csv.hpp: `MARKER.x, MARKER.y, MARKER.area` per marker) says about its
// markers' states: counts per state and the spans of frames where a marker was not observed.
// One place for the counting that `ilme process`'s take summaries, the studio's track table, its
// timeline and its plots all show.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "ilme/model/clip.hpp"

namespace ilme {

// Marker-frames per state.
struct MarkerStateCounts {
  std::int64_t found = 0;         // ValueState::observed
  std::int64_t interpolated = 0;  // filled in by gap filling
  std::int64_t lost = 0;          // not found and not filled
  std::int64_t hidden = 0;        // marked hidden (ground truth, corrections)
  std::int64_t total() const { return found + interpolated + lost + hidden; }
  MarkerStateCounts& operator+=(const MarkerStateCounts& other);
};

// Frames with start_ms <= time_ms < end_ms count (default: every frame).
struct TimeRange {
  std::int64_t start_ms = std::numeric_limits<std::int64_t>::min();
  std::int64_t end_ms = std::numeric_limits<std::int64_t>::max();
  bool contains(std::int64_t time_ms) const { return time_ms >= start_ms && time_ms < end_ms; }
};

// The state of marker `marker` (its index in trackMarkers order) in `frame`.
inline ValueState markerState(const Frame& frame, std::size_t marker) {
  return frame.states[marker * 3];
}
// The number of markers of a tracks clip (channels / 3).
inline std::size_t markerCount(const Clip& tracks) { return tracks.channelCount() / 3; }

// One entry per marker, in the clip's marker order.
std::vector<MarkerStateCounts> countStatesPerMarker(const Clip& tracks,
                                                    const TimeRange& range = {});
// Over every marker.
MarkerStateCounts countStates(const Clip& tracks, const TimeRange& range = {});

// A run of consecutive frames (first_frame..last_frame, inclusive) in one state.
struct StateSpan {
  std::size_t first_frame = 0;
  std::size_t last_frame = 0;
  std::int64_t start_ms = 0;  // the first frame's time
  std::int64_t end_ms = 0;    // the last frame's time
  ValueState state = ValueState::lost;
  bool contains(std::int64_t time_ms) const { return time_ms >= start_ms && time_ms <= end_ms; }
};

// The runs where marker `marker` was not observed (lost, interpolated or hidden), in time order;
// a change of state starts a new run.
std::vector<StateSpan> markerStateSpans(const Clip& tracks, std::size_t marker);
// The runs where some marker was not observed, each frame taking the worst state of its markers
// (lost before hidden before interpolated), in time order.
std::vector<StateSpan> anyMarkerStateSpans(const Clip& tracks);

// The first span starting after `time_ms`, or the last span starting before it (for Next and
// Previous); nullopt when there is none.
std::optional<StateSpan> nextSpan(const std::vector<StateSpan>& spans, std::int64_t time_ms);
std::optional<StateSpan> previousSpan(const std::vector<StateSpan>& spans, std::int64_t time_ms);

}  // namespace ilme
