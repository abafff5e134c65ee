// Both directions (issue 11): combineDirections, hand-worked; and the teeth signature's rule that
// blobs in a row are alike (clipped tape beside unclipped teeth is not a tooth).
#include <catch2/catch.hpp>

#include "ilme/markers/tracker.hpp"

using namespace ilme;
using namespace ilme::markers;

namespace {

Candidate region(double x, double y, double area, double peak) {
  Candidate c;
  c.x = x;
  c.y = y;
  c.area_px2 = area;
  c.mean_luma = peak - 15.0;
  c.peak_luma = peak;
  return c;
}

MarkerObservation found(const Candidate& c, std::int32_t index, double confidence) {
  return {c.x, c.y, c.area_px2, true, index, confidence};
}

MarkerObservation lost(double x, double y) { return {x, y, 50.0, false, -1, 0.0}; }

TrackSummary twoMarkers() {
  TrackSummary s;
  s.markers = {MarkerTrackCounts{"a"}, MarkerTrackCounts{"b"}};
  return s;
}

}  // namespace

TEST_CASE("both directions on the same region stay found with the higher confidence") {
  const std::vector<FrameCandidates> frames = {
      {0, 0, {region(10, 10, 50, 255), region(40, 10, 50, 255)}}};
  const auto& c = frames[0].candidates;
  const std::vector<std::vector<MarkerObservation>> forward = {
      {found(c[0], 0, 0.6), found(c[1], 1, 0.9)}};
  const std::vector<std::vector<MarkerObservation>> backward = {
      {found(c[0], 0, 0.8), found(c[1], 1, 0.7)}};
  TrackSummary summary = twoMarkers();
  const auto out = combineDirections(frames, forward, backward, summary);
  REQUIRE(out.size() == 1);
  CHECK(out[0][0].found);
  CHECK(out[0][0].candidate == 0);
  CHECK(out[0][0].confidence == Approx(0.8));
  CHECK(out[0][1].confidence == Approx(0.9));
  CHECK(summary.directions_disagreed == 0);
  CHECK(summary.found_backward == 0);
  CHECK(summary.markers[0].found == 1);
  CHECK(summary.markers[0].lost == 0);
}

TEST_CASE("passes that took different regions leave the marker lost at its previous position") {
  // Frame 0: both agree on region 0 at (10, 10). Frame 1: forward took the tape (12, 11),
  // backward a tooth 20 px above it.
  const std::vector<FrameCandidates> frames = {
      {0, 0, {region(10, 10, 50, 255)}},
      {1, 33, {region(12, -9, 50, 230), region(12, 11, 50, 255)}}};
  const std::vector<std::vector<MarkerObservation>> forward = {
      {found(frames[0].candidates[0], 0, 0.9)}, {found(frames[1].candidates[1], 1, 0.7)}};
  const std::vector<std::vector<MarkerObservation>> backward = {
      {found(frames[0].candidates[0], 0, 0.9)}, {found(frames[1].candidates[0], 0, 0.5)}};
  TrackSummary summary;
  summary.markers = {MarkerTrackCounts{"lip_lower"}};
  const auto out = combineDirections(frames, forward, backward, summary);
  CHECK(out[0][0].found);
  CHECK_FALSE(out[1][0].found);
  CHECK(out[1][0].confidence == 0.0);
  CHECK(out[1][0].x == Approx(10.0));  // the previous frame's position
  CHECK(out[1][0].y == Approx(10.0));
  CHECK(summary.directions_disagreed == 1);
  CHECK(summary.markers[0].found == 1);
  CHECK(summary.markers[0].lost == 1);
}

TEST_CASE("a marker found only backward is found, unless another marker took its region") {
  // Frame 0: marker a lost forward, found backward on region 0, which nobody else took: found.
  // Frame 1: marker a lost forward, found backward on region 1, which marker b took forward:
  // stays lost.
  const std::vector<FrameCandidates> frames = {
      {0, 0, {region(10, 10, 50, 255), region(40, 10, 50, 255)}},
      {1, 33, {region(10, 11, 50, 255), region(40, 11, 50, 255)}}};
  const auto& c0 = frames[0].candidates;
  const auto& c1 = frames[1].candidates;
  const std::vector<std::vector<MarkerObservation>> forward = {{lost(9, 9), found(c0[1], 1, 0.9)},
                                                               {lost(9, 9), found(c1[1], 1, 0.9)}};
  const std::vector<std::vector<MarkerObservation>> backward = {
      {found(c0[0], 0, 0.7), found(c0[1], 1, 0.9)}, {found(c1[1], 1, 0.6), lost(40, 11)}};
  TrackSummary summary = twoMarkers();
  const auto out = combineDirections(frames, forward, backward, summary);
  CHECK(out[0][0].found);
  CHECK(out[0][0].candidate == 0);
  CHECK(out[0][0].x == Approx(10.0));
  CHECK(out[0][0].confidence == Approx(0.7));
  CHECK_FALSE(out[1][0].found);
  CHECK(out[1][1].found);  // b keeps its forward find although backward lost it
  CHECK(summary.found_backward == 1);
  CHECK(summary.markers[0].found == 1);
  CHECK(summary.markers[0].lost == 1);
  CHECK(summary.markers[1].found == 2);
}

TEST_CASE("combining passes of different lengths is a programmer error") {
  const std::vector<FrameCandidates> frames(2);
  const std::vector<std::vector<MarkerObservation>> one(1), two(2);
  TrackSummary summary;
  CHECK_THROWS_AS(combineDirections(frames, one, two, summary), std::invalid_argument);
}

TEST_CASE("clipped tape beside unclipped teeth is not part of the teeth's row") {
  // Along the image's x axis: the lower lip's tape (clipped, 255) 14 px beside a tooth, and two
  // more teeth 14 px apart; all of similar size. Without the brightness rule the tape would
  // pair with the first tooth.
  const std::vector<Candidate> candidates = {region(100, 100, 150, 255), region(114, 101, 140, 215),
                                             region(128, 100, 130, 205)};
  const std::vector<char> tooth = toothLike(candidates, {1.0, 0.0}, 20.0);
  CHECK(tooth[0] == 0);
  CHECK(tooth[1] == 1);
  CHECK(tooth[2] == 1);
  // Two clipped blobs side by side are alike (e.g. teeth that clip on an overexposed frame).
  const std::vector<Candidate> both_clipped = {region(100, 100, 150, 255),
                                               region(114, 101, 140, 252)};
  const std::vector<char> pair = toothLike(both_clipped, {1.0, 0.0}, 20.0);
  CHECK(pair[0] == 1);
  CHECK(pair[1] == 1);
}
