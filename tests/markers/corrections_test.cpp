#include "ilme/markers/corrections.hpp"

#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>

#include "ilme/markers/gap_fill.hpp"
#include "ilme/model/clip_csv.hpp"
#include "marker_fixtures.hpp"
#include "test_support.hpp"

using namespace ilme;
using namespace ilme::markers;
using ilme::test::handMadeCalibration;
using ilme::test::placement;

namespace {

// A speaking face (lower lip and chin ride on the jaw, 4 Hz at 30 fps) with a tooth riding 12 px
// above the lower lip from frame 30 on, dimmer and larger than tape (the tracker leaves it): the
// clip's true lower-lip positions and its candidates.
struct SpeakingFace {
  MarkerLayout layout = test::thesisLayout();
  Similarity2d t = placement(300, 0, false, 640, 200);
  Calibration calibration = handMadeCalibration(layout, t);
  std::size_t lower = layout.indexOf("lip_lower");
  std::vector<FrameCandidates> frames;
  std::vector<Point2d> lip;  // truth, per frame

  explicit SpeakingFace(int count = 120) {
    for (int f = 0; f < count; ++f) {
      const double opening = 0.5 - 0.5 * std::cos(f * 2.0 * 3.14159265 * 4.0 / 30.0);
      std::vector<Candidate> candidates;
      for (const auto& m : layout.markers) {
        double y = m.neutral_y;
        if (m.id == "lip_lower") y += 0.15 * opening;
        if (m.id == "chin") y += 0.12 * opening;
        const Point2d p = t.apply({m.neutral_x, y});
        Candidate c;
        c.x = p.x;
        c.y = p.y;
        c.area_px2 = 60;
        c.mean_luma = 240;
        c.peak_luma = 255;
        c.elongation = 1.1;
        candidates.push_back(c);
      }
      lip.push_back({candidates[lower].x, candidates[lower].y});
      if (f >= 30) {
        Candidate tooth = candidates[lower];
        tooth.y -= 12.0;
        tooth.area_px2 = 90;
        tooth.mean_luma = 150;
        tooth.peak_luma = 190;
        candidates.push_back(tooth);
      }
      frames.push_back(FrameCandidates{f, f * 33, std::move(candidates)});
    }
  }

  Clip track() const { return trackFrames(calibration, frames, TrackerOptions{}, Progress{}); }
};

std::size_t channel(const Clip& tracks, const std::string& name) {
  return *tracks.channels().find(name);
}

}  // namespace

TEST_CASE("a corrections file reads back what was written, sorted by frame and marker") {
  test::TempDir dir;
  Corrections corrections;
  corrections.set({12, "lip_lower", false, 640.25, 470.5});
  corrections.set({3, "chin", true, 0, 0});
  corrections.set({12, "chin", false, 641, 520});
  corrections.set({12, "lip_lower", false, 639.75, 471});  // replaces the first
  writeCorrectionsCsv(corrections, dir / "corrections.csv");
  CHECK(test::readText(dir / "corrections.csv") ==
        "frame,marker,x,y,state\n3,chin,,,hidden\n12,chin,641,520,found\n"
        "12,lip_lower,639.75,471,found\n");
  const Corrections back = readCorrectionsCsv(dir / "corrections.csv", test::thesisLayout(), 100);
  REQUIRE(back.size() == 3);
  CHECK(back.items()[0].hidden);
  CHECK(back.find(12, "lip_lower")->x == 639.75);
  CHECK(back.find(12, "lip_upper") == nullptr);
}

TEST_CASE("a bad corrections file is refused with its name, line and what is wrong") {
  test::TempDir dir;
  const MarkerLayout layout = test::thesisLayout();
  auto refused = [&](const std::string& text) {
    test::writeText(dir / "c.csv", text);
    try {
      readCorrectionsCsv(dir / "c.csv", layout, 100);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string header = "frame,marker,x,y,state\n";
  CHECK_THAT(
      refused(header + "1,lip_lower,1,2,found\n2,nose_tip,1,2,found\n"),
      Catch::Contains("c.csv:3") && Catch::Contains("marker 'nose_tip' is not in the layout"));
  CHECK_THAT(refused(header + "100,chin,1,2,found\n"),
             Catch::Contains("c.csv:2") && Catch::Contains("beyond the video"));
  CHECK_THAT(refused(header + "-1,chin,1,2,found\n"), Catch::Contains("before the first frame"));
  CHECK_THAT(refused(header + "5,chin,nan,2,found\n"), Catch::Contains("c.csv:2"));
  CHECK_THAT(refused(header + "5,chin,1,2,gone\n"), Catch::Contains("neither 'found' nor"));
  CHECK_THAT(refused(header + "5,chin,1,2,found\n5,chin,3,4,found\n"),
             Catch::Contains("c.csv:3") && Catch::Contains("first is on line 2"));
  CHECK_THAT(refused("frame,marker,x,y\n5,chin,1,2\n"), Catch::Contains("state"));
  CHECK_THAT(refused(""), Catch::Contains("c.csv"));
  CHECK_THROWS_WITH(readCorrectionsCsv(dir / "none.csv", layout), Catch::Contains("none.csv"));
}

TEST_CASE("one correction moves a marker off a tooth and the re-track rejoins the old track") {
  const SpeakingFace face;
  Clip tracks = face.track();
  const std::size_t x = channel(tracks, "lip_lower.x"), y = channel(tracks, "lip_lower.y");
  // The tracker kept the lip; make frames 40..59 a wrong run on the tooth, as harder footage
  // would have it.
  for (std::size_t f = 40; f < 60; ++f) {
    REQUIRE(std::hypot(tracks[f].values[x] - face.lip[f].x, tracks[f].values[y] - face.lip[f].y) <
            0.5);
    tracks.frameAt(f).values[y] -= 12.0;
  }
  const Clip before = tracks;

  Corrections corrections;
  corrections.set({40, "lip_lower", false, face.lip[40].x, face.lip[40].y});
  CandidateList candidates(face.frames);
  const RetrackSummary summary =
      applyCorrections(tracks, face.calibration, corrections, candidates);
  CHECK(summary.applied == 1);
  CHECK(summary.unfit.empty());
  CHECK(summary.frames_changed == 20);
  CHECK(tracks[40].values[x] == face.lip[40].x);
  CHECK(tracks[40].values[y] == face.lip[40].y);
  for (std::size_t f = 40; f < 60; ++f) {
    INFO("frame " << f);
    CHECK(std::hypot(tracks[f].values[x] - face.lip[f].x, tracks[f].values[y] - face.lip[f].y) <
          0.5);
    CHECK(tracks[f].states[x] == ValueState::observed);
  }
  // Outside the wrong run, and for every other marker, nothing changed.
  for (std::size_t f = 0; f < tracks.size(); ++f) {
    for (std::size_t c = 0; c < tracks.channelCount(); ++c) {
      if ((c == x || c == y) && f >= 40 && f < 60) continue;
      if (tracks[f].values[c] != before[f].values[c]) FAIL("frame " << f << " channel " << c);
    }
  }
}

TEST_CASE("a marker corrected as hidden is lost there and gap filling covers it") {
  const SpeakingFace face;
  Clip tracks = face.track();
  Corrections corrections;
  corrections.set({50, "lip_lower", true, 0, 0});
  CandidateList candidates(face.frames);
  applyCorrections(tracks, face.calibration, corrections, candidates);
  const std::size_t x = channel(tracks, "lip_lower.x");
  CHECK(tracks[50].states[x] == ValueState::lost);
  CHECK(tracks[51].states[x] == ValueState::observed);  // the re-track found the lip again
  fillGaps(tracks);
  CHECK(tracks[50].states[x] == ValueState::interpolated);
}

TEST_CASE("corrections that no longer fit the layout or the image are reported, not applied") {
  const SpeakingFace face(40);
  Clip tracks = face.track();
  const Clip before = tracks;
  Corrections corrections;
  corrections.set({5, "brow_third", false, 600, 100});
  corrections.set({7, "chin", false, 1300, 100});  // the image is 1280 wide
  corrections.set({99, "chin", false, 600, 500});  // the tracks have 40 frames
  CandidateList candidates(face.frames);
  const RetrackSummary summary =
      applyCorrections(tracks, face.calibration, corrections, candidates);
  CHECK(summary.applied == 0);
  REQUIRE(summary.unfit.size() == 3);
  CHECK_THAT(summary.unfit[0], Catch::Contains("brow_third") && Catch::Contains("no such marker"));
  CHECK_THAT(summary.unfit[1], Catch::Contains("outside the 1280x720 image"));
  CHECK_THAT(summary.unfit[2], Catch::Contains("beyond the tracks' 40 frames"));
  CHECK(tracks[7].values == before[7].values);
}

TEST_CASE("re-tracking on detections of another video is refused, and a cancel changes nothing") {
  const SpeakingFace face(60);
  Clip tracks = face.track();
  const Clip before = tracks;
  Corrections corrections;
  corrections.set({20, "lip_lower", false, face.lip[20].x, face.lip[20].y + 3});
  std::vector<FrameCandidates> shifted = face.frames;
  for (auto& frame : shifted) frame.time_ms += 5;
  CandidateList other(shifted);
  CHECK_THROWS_WITH(applyCorrections(tracks, face.calibration, corrections, other),
                    Catch::Contains("different videos"));
  CHECK(tracks[20].values == before[20].values);

  CandidateList candidates(face.frames);
  std::atomic<bool> cancel{true};
  Progress progress;
  progress.cancel = &cancel;
  CHECK_THROWS_AS(applyCorrections(tracks, face.calibration, corrections, candidates, {}, progress),
                  CancelledError);
  CHECK(tracks[20].values == before[20].values);
}
