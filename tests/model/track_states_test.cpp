#include "ilme/model/track_states.hpp"

#include <catch2/catch.hpp>
#include <string>

#include "ilme/model/clip_csv.hpp"

using namespace ilme;

namespace {

// Two markers over ten frames 40 ms apart; `a` and `b` give each frame's state by letter:
// f found, i interpolated, l lost, h hidden.
Clip tracksOf(const std::string& a, const std::string& b) {
  Clip tracks(tracksLayout({"a", "b"}));
  auto state = [](char c) {
    switch (c) {
      case 'i':
        return ValueState::interpolated;
      case 'l':
        return ValueState::lost;
      case 'h':
        return ValueState::hidden;
      default:
        return ValueState::observed;
    }
  };
  for (std::size_t f = 0; f < a.size(); ++f) {
    Frame frame(static_cast<std::int64_t>(f) * 40, 6);
    for (std::size_t c = 0; c < 3; ++c) {
      frame.set(c, 1.0, state(a[f]));
      frame.set(3 + c, 2.0, state(b[f]));
    }
    tracks.append(frame);
  }
  return tracks;
}

}  // namespace

TEST_CASE("marker states are counted per marker and within a time range") {
  const Clip tracks = tracksOf("ffllffiiff", "fffffhffff");
  const auto per_marker = countStatesPerMarker(tracks);
  REQUIRE(per_marker.size() == 2);
  CHECK(per_marker[0].found == 6);
  CHECK(per_marker[0].lost == 2);
  CHECK(per_marker[0].interpolated == 2);
  CHECK(per_marker[1].found == 9);
  CHECK(per_marker[1].hidden == 1);
  const MarkerStateCounts all = countStates(tracks);
  CHECK(all.total() == 20);
  CHECK(all.found == 15);
  // Frames 2..5 (80 ms to 200 ms, end exclusive): a lost twice, b hidden once.
  const MarkerStateCounts part = countStates(tracks, TimeRange{80, 240});
  CHECK(part.lost == 2);
  CHECK(part.hidden == 1);
  CHECK(part.found == 5);
}

TEST_CASE(
    "a marker's spans are the runs of frames it was not observed, split where the state "
    "changes") {
  const Clip tracks = tracksOf("ffllffiilf", "ffffffffff");
  const auto spans = markerStateSpans(tracks, 0);
  REQUIRE(spans.size() == 3);
  CHECK(spans[0].first_frame == 2);
  CHECK(spans[0].last_frame == 3);
  CHECK(spans[0].start_ms == 80);
  CHECK(spans[0].end_ms == 120);
  CHECK(spans[0].state == ValueState::lost);
  CHECK(spans[1].state == ValueState::interpolated);
  CHECK(spans[1].first_frame == 6);
  CHECK(spans[1].last_frame == 7);
  CHECK(spans[2].first_frame == 8);
  CHECK(spans[2].state == ValueState::lost);
  CHECK(markerStateSpans(tracks, 1).empty());
}

TEST_CASE("the spans over all markers take each frame's worst state") {
  const Clip tracks = tracksOf("fiiiffffff", "ffllffffhh");
  const auto spans = anyMarkerStateSpans(tracks);
  REQUIRE(spans.size() == 3);
  CHECK((spans[0].first_frame == 1 && spans[0].last_frame == 1));
  CHECK(spans[0].state == ValueState::interpolated);
  CHECK((spans[1].first_frame == 2 && spans[1].last_frame == 3));
  CHECK(spans[1].state == ValueState::lost);
  CHECK((spans[2].first_frame == 8 && spans[2].last_frame == 9));
  CHECK(spans[2].state == ValueState::hidden);
}

TEST_CASE("next and previous jump from span to span, not frame by frame") {
  const Clip tracks = tracksOf("fllllfffll", "ffffffffff");
  const auto spans = markerStateSpans(tracks, 0);
  REQUIRE(spans.size() == 2);
  // Inside the first span (frame 2, 80 ms) Next goes to the second span's start, not frame 3.
  REQUIRE(nextSpan(spans, 80));
  CHECK(nextSpan(spans, 80)->start_ms == 320);
  CHECK_FALSE(nextSpan(spans, 320));
  // Previous from inside the second span goes to its start, from its start to the first's.
  CHECK(previousSpan(spans, 360)->start_ms == 320);
  CHECK(previousSpan(spans, 320)->start_ms == 40);
  CHECK_FALSE(previousSpan(spans, 40));
}
