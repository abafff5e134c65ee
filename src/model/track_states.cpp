#include "ilme/model/track_states.hpp"

#include <algorithm>

namespace ilme {

namespace {

void count(ValueState state, MarkerStateCounts& counts) {
  switch (state) {
    case ValueState::observed:
      ++counts.found;
      break;
    case ValueState::interpolated:
      ++counts.interpolated;
      break;
    case ValueState::hidden:
      ++counts.hidden;
      break;
    case ValueState::lost:
    case ValueState::missing:
      ++counts.lost;
      break;
  }
}

// Higher = worse, for the one state a frame shows when several markers are not observed.
int severity(ValueState state) {
  switch (state) {
    case ValueState::observed:
      return 0;
    case ValueState::interpolated:
      return 1;
    case ValueState::hidden:
      return 2;
    case ValueState::lost:
    case ValueState::missing:
      return 3;
  }
  return 3;
}

ValueState normalState(ValueState state) {
  return state == ValueState::missing ? ValueState::lost : state;
}

void extend(std::vector<StateSpan>& spans, const Clip& tracks, std::size_t f, ValueState state) {
  if (state == ValueState::observed) return;
  state = normalState(state);
  if (!spans.empty() && spans.back().last_frame + 1 == f && spans.back().state == state) {
    spans.back().last_frame = f;
    spans.back().end_ms = tracks[f].time_ms;
  } else {
    spans.push_back({f, f, tracks[f].time_ms, tracks[f].time_ms, state});
  }
}

}  // namespace

MarkerStateCounts& MarkerStateCounts::operator+=(const MarkerStateCounts& other) {
  found += other.found;
  interpolated += other.interpolated;
  lost += other.lost;
  hidden += other.hidden;
  return *this;
}

std::vector<MarkerStateCounts> countStatesPerMarker(const Clip& tracks, const TimeRange& range) {
  std::vector<MarkerStateCounts> out(markerCount(tracks));
  for (const Frame& frame : tracks.frames()) {
    if (!range.contains(frame.time_ms)) continue;
    for (std::size_t m = 0; m < out.size(); ++m) count(markerState(frame, m), out[m]);
  }
  return out;
}

MarkerStateCounts countStates(const Clip& tracks, const TimeRange& range) {
  MarkerStateCounts total;
  for (const MarkerStateCounts& c : countStatesPerMarker(tracks, range)) total += c;
  return total;
}

std::vector<StateSpan> markerStateSpans(const Clip& tracks, std::size_t marker) {
  std::vector<StateSpan> spans;
  if (marker >= markerCount(tracks)) return spans;
  for (std::size_t f = 0; f < tracks.size(); ++f) {
    extend(spans, tracks, f, markerState(tracks[f], marker));
  }
  return spans;
}

std::vector<StateSpan> anyMarkerStateSpans(const Clip& tracks) {
  std::vector<StateSpan> spans;
  const std::size_t markers = markerCount(tracks);
  for (std::size_t f = 0; f < tracks.size(); ++f) {
    ValueState worst = ValueState::observed;
    for (std::size_t m = 0; m < markers; ++m) {
      const ValueState s = markerState(tracks[f], m);
      if (severity(s) > severity(worst)) worst = s;
    }
    extend(spans, tracks, f, worst);
  }
  return spans;
}

std::optional<StateSpan> nextSpan(const std::vector<StateSpan>& spans, std::int64_t time_ms) {
  const auto it = std::find_if(spans.begin(), spans.end(),
                               [&](const StateSpan& s) { return s.start_ms > time_ms; });
  if (it == spans.end()) return std::nullopt;
  return *it;
}

std::optional<StateSpan> previousSpan(const std::vector<StateSpan>& spans, std::int64_t time_ms) {
  const auto it = std::find_if(spans.rbegin(), spans.rend(),
                               [&](const StateSpan& s) { return s.start_ms < time_ms; });
  if (it == spans.rend()) return std::nullopt;
  return *it;
}

}  // namespace ilme
