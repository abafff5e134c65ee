// Windowed detection (issue 11): `ilme track` detects only around the markers' predicted
// positions; the tracks must be those of a full-frame pass.
#include <catch2/catch.hpp>
#include <cmath>

#include "ilme/markers/calibrate_video.hpp"
#include "ilme/synth/capture.hpp"
#include "test_support.hpp"

using namespace ilme;
using namespace ilme::markers;

namespace {

void checkWindowedMatchesFullFrame(synth::Hazards hazards, std::uint64_t seed) {
  test::TempDir dir;
  synth::CaptureOptions capture;
  capture.seed = seed;
  capture.duration_s = 6.0;
  capture.audio = false;
  capture.sensors = false;
  synth::applyHazardPreset(capture, hazards);
  const synth::CaptureSummary summary = synth::generateCapture(capture, dir / "capture");
  const auto video = dir / "capture" / "capture.mp4";
  CalibrateVideoOptions cal;
  cal.layout = defaultMarkerLayout();
  for (std::size_t k = 0; k < 3; ++k) {
    cal.times_ms[k] = static_cast<std::int64_t>(std::lround(summary.calibration[k].time_s * 1000));
  }
  const Calibration calibration = calibrateVideo(video, cal);

  TrackVideoOptions full;
  full.windowed = false;
  full.fill_gaps = false;
  TrackVideoOptions windowed = full;
  windowed.windowed = true;
  const TrackVideoResult a = trackVideo(video, calibration, full, {}, "calibration.json");
  const TrackVideoResult b = trackVideo(video, calibration, windowed, {}, "calibration.json");
  REQUIRE(a.tracks.size() == b.tracks.size());
  REQUIRE(b.frames_detected == a.frames_detected);
  std::size_t differing = 0;
  for (std::size_t f = 0; f < a.tracks.size(); ++f) {
    // The same regions; centres summed in window coordinates may differ in the last bits.
    bool same = a.tracks[f].states == b.tracks[f].states;
    for (std::size_t c = 0; c < a.tracks[f].size(); ++c) {
      same = same && std::abs(a.tracks[f].values[c] - b.tracks[f].values[c]) < 1e-6;
    }
    if (!same) ++differing;
  }
  CHECK(differing == 0);
  CHECK(b.summary.found() == a.summary.found());
}

}  // namespace

TEST_CASE("windowed detection gives the same tracks as full-frame detection on a bench capture") {
  checkWindowedMatchesFullFrame(synth::Hazards::none, 2);
}

TEST_CASE("windowed detection gives the same tracks as full-frame detection with hazards") {
  checkWindowedMatchesFullFrame(synth::Hazards::normal, 3);
}

TEST_CASE("both directions in short blocks track as one block does, and count what they give") {
  test::TempDir dir;
  synth::CaptureOptions capture;
  capture.seed = 4;
  capture.duration_s = 6.0;
  capture.audio = false;
  capture.sensors = false;
  synth::applyHazardPreset(capture, synth::Hazards::normal);
  const synth::CaptureSummary summary = synth::generateCapture(capture, dir / "capture");
  const auto video = dir / "capture" / "capture.mp4";
  CalibrateVideoOptions cal;
  cal.layout = defaultMarkerLayout();
  for (std::size_t k = 0; k < 3; ++k) {
    cal.times_ms[k] = static_cast<std::int64_t>(std::lround(summary.calibration[k].time_s * 1000));
  }
  const Calibration calibration = calibrateVideo(video, cal);

  TrackVideoOptions whole;
  whole.fill_gaps = false;
  TrackVideoOptions blocks = whole;
  blocks.both_directions_block_frames = 40;  // 180 frames: four full blocks and a short one
  const TrackVideoResult a = trackVideo(video, calibration, whole, {}, "calibration.json");
  const TrackVideoResult b = trackVideo(video, calibration, blocks, {}, "calibration.json");
  REQUIRE(a.tracks.size() == b.tracks.size());
  REQUIRE(b.tracks.size() > 160);
  const std::size_t markers = calibration.layout.ids().size();
  std::size_t same = 0, total = 0;
  std::vector<std::int64_t> found(markers, 0), lost(markers, 0);
  for (std::size_t f = 0; f < b.tracks.size(); ++f) {
    for (std::size_t i = 0; i < markers; ++i) {
      const bool got = b.tracks[f].states[i * 3] == ValueState::observed;
      ++(got ? found[i] : lost[i]);
      const bool agree =
          a.tracks[f].states[i * 3] == b.tracks[f].states[i * 3] &&
          std::abs(a.tracks[f].values[i * 3] - b.tracks[f].values[i * 3]) < 1e-6 &&
          std::abs(a.tracks[f].values[i * 3 + 1] - b.tracks[f].values[i * 3 + 1]) < 1e-6;
      same += agree ? 1 : 0;
      ++total;
    }
  }
  CHECK(static_cast<double>(same) >= 0.98 * static_cast<double>(total));
  REQUIRE(b.summary.markers.size() == markers);
  for (std::size_t i = 0; i < markers; ++i) {
    CHECK(b.summary.markers[i].found == found[i]);
    CHECK(b.summary.markers[i].lost == lost[i]);
  }
}
