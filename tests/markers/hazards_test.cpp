// Footage the tracker was not tuned to (issue 11): teeth rows beside the lower lip, the lip
// tucked behind the teeth, calibration at a wide-open maximum, a control marker off the
// template with a glint beside it, confidence on ambiguous frames, and the tracks CSV's
// confidence column.
#include <catch2/catch.hpp>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "ilme/markers/calibrate_video.hpp"
#include "ilme/markers/calibration.hpp"
#include "ilme/markers/detector.hpp"
#include "ilme/markers/tracker.hpp"
#include "ilme/model/clip_csv.hpp"
#include "marker_fixtures.hpp"

using namespace ilme;
using namespace ilme::markers;
using ilme::test::handMadeCalibration;
using ilme::test::placeFace;
using ilme::test::placement;

namespace {

Candidate blob(Point2d p, double area, double mean, double peak, double elongation = 1.2) {
  Candidate c;
  c.x = p.x;
  c.y = p.y;
  c.area_px2 = area;
  c.box_width = c.box_height = std::sqrt(area);
  c.mean_luma = mean;
  c.peak_luma = peak;
  c.elongation = elongation;
  return c;
}

// The face of handMadeCalibration with the jaw open by `jaw` (0..1: the lower lip and chin move
// down together, as they do on a jaw), in layout order.
std::vector<Candidate> jawFace(const MarkerLayout& layout, const Similarity2d& t, double jaw) {
  std::vector<Candidate> out;
  for (const auto& m : layout.markers) {
    double y = m.neutral_y;
    if (m.id == "lip_lower" || m.id == "chin") y += 0.2 * jaw;
    out.push_back(blob(t.apply({m.neutral_x, y}), 60, 240, 255, 1.1));
  }
  return out;
}

// A row of six teeth centred `lift_px` above `lip` (image up), 12 px apart, each about a tape
// piece's size, a little dimmer than tape.
void addTeethRow(std::vector<Candidate>& candidates, Point2d lip, double lift_px) {
  for (int k = 0; k < 6; ++k) {
    const Point2d p{lip.x + (k - 2.5) * 12.0, lip.y - lift_px + (k % 2 ? 1.0 : -1.0)};
    candidates.push_back(blob(p, 50.0 + 4.0 * k, 225.0, 248.0, 1.4));
  }
}

FrameCandidates frameOf(std::int64_t f, std::vector<Candidate> candidates) {
  return FrameCandidates{f, f * 33, std::move(candidates)};
}

}  // namespace

TEST_CASE("teeth beside the lower lip for 10 frames: the lower lip keeps its identity") {
  const MarkerLayout layout = test::thesisLayout();
  const Similarity2d t = placement(300, 0, false, 640, 200);
  Tracker tracker(handMadeCalibration(layout, t));
  const std::size_t lower = layout.indexOf("lip_lower"), chin = layout.indexOf("chin");
  int frame = 0;
  for (; frame < 10; ++frame) tracker.update(frameOf(frame, jawFace(layout, t, 0.0)));
  // The jaw opens fast (speech): the lower lip moves 9 px a frame while the lower teeth ride
  // 14 px above it.
  for (int k = 0; k < 10; ++k, ++frame) {
    INFO("teeth frame " << k);
    auto candidates = jawFace(layout, t, 0.03 * (k + 1));
    const Point2d lip{candidates[lower].x, candidates[lower].y};
    addTeethRow(candidates, lip, 14.0);
    const auto& obs = tracker.update(frameOf(frame, candidates));
    REQUIRE(obs[lower].found);
    CHECK(obs[lower].candidate == static_cast<std::int32_t>(lower));
    CHECK(obs[chin].candidate == static_cast<std::int32_t>(chin));
    CHECK(obs[lower].confidence >= 0.25);
  }
  CHECK(tracker.summary().rejected_teeth > 0);
}

TEST_CASE("the lower lip hidden behind the teeth is lost, never found on a tooth") {
  const MarkerLayout layout = test::thesisLayout();
  const Similarity2d t = placement(300, 0, false, 640, 200);
  const std::size_t lower = layout.indexOf("lip_lower");
  for (const bool single_tooth : {false, true}) {
    INFO((single_tooth ? "one tooth shows" : "a row of teeth shows"));
    Tracker tracker(handMadeCalibration(layout, t));
    int frame = 0;
    for (; frame < 10; ++frame) tracker.update(frameOf(frame, jawFace(layout, t, 0.1)));
    const Point2d lip = t.apply({0.0, 0.78 + 0.02});
    for (int k = 0; k < 8; ++k, ++frame) {
      auto candidates = jawFace(layout, t, 0.1);
      candidates.erase(candidates.begin() + static_cast<std::ptrdiff_t>(lower));  // tucked
      if (single_tooth) {
        candidates.push_back(blob({lip.x + 3.0, lip.y - 12.0}, 55, 228, 250, 1.3));
      } else {
        addTeethRow(candidates, lip, 12.0);
      }
      const auto& obs = tracker.update(frameOf(frame, candidates));
      CHECK_FALSE(obs[lower].found);
      CHECK(obs[lower].confidence == 0.0);
    }
    // The lip comes back and is found again.
    const auto& obs = tracker.update(frameOf(frame, jawFace(layout, t, 0.1)));
    CHECK(obs[lower].found);
  }
}

TEST_CASE("calibration identifies every marker at an open-mouth maximum showing the teeth") {
  const MarkerLayout layout = test::thesisLayout();
  const Similarity2d t = placement(300, 0, false, 640, 200);
  CalibrationInput input;
  input.layout = layout;
  input.video_width = 1280;
  input.video_height = 720;
  input.threshold_parameters = {{"block_size", 41}, {"offset", 30}};
  const std::size_t lower = layout.indexOf("lip_lower"), chin = layout.indexOf("chin");
  for (Expression e : kExpressions) {
    auto& frame = input.frames[static_cast<std::size_t>(e)];
    frame.time_ms = 1000 + 700 * static_cast<int>(e);
    frame.candidates = jawFace(layout, t, e == Expression::max ? 1.0 : 0.0);
  }
  // The maximum: jaw wide open (the lower lip 60 px down), both rows of teeth showing between
  // the lips, 24 bright regions in all.
  auto& max = input.frames[static_cast<std::size_t>(Expression::max)].candidates;
  const Point2d lip{max[lower].x, max[lower].y};
  addTeethRow(max, lip, 18.0);
  addTeethRow(max, lip, 52.0);
  REQUIRE(max.size() == 24);
  const Calibration c = calibrate(input);
  CHECK(c.marker(Expression::max, lower).x == Approx(lip.x));
  CHECK(c.marker(Expression::max, lower).y == Approx(lip.y));
  CHECK(c.marker(Expression::max, chin).y == Approx(max[chin].y));
}

TEST_CASE("a control marker 20 % off nominal with a glint beside it is identified at neutral") {
  const MarkerLayout layout = test::thesisLayout();
  const Similarity2d t = placement(300, 0, false, 640, 200);
  const std::size_t control = layout.indexOf("control");
  CalibrationInput input;
  input.layout = layout;
  input.video_width = 1280;
  input.video_height = 720;
  input.threshold_parameters = {{"block_size", 41}, {"offset", 30}};
  std::vector<Candidate> neutral = placeFace(layout, t, 0.03, 5);
  // On the nose rather than the bridge: 20 % of the control-to-chin distance lower.
  const Point2d placed = t.apply({0.0, 0.2});
  neutral[control].x = placed.x;
  neutral[control].y = placed.y;
  // A shiny nose tip 20 px beside it: softer and dimmer than tape, a little smaller.
  neutral.push_back(blob({placed.x + 14.0, placed.y + 14.0}, 40, 175, 235, 1.2));
  for (Expression e : kExpressions) {
    auto& frame = input.frames[static_cast<std::size_t>(e)];
    frame.time_ms = 1000 + 700 * static_cast<int>(e);
    frame.candidates = neutral;
  }
  const Calibration c = calibrate(input);
  CHECK(c.marker(Expression::neutral, control).x == Approx(placed.x));
  CHECK(c.marker(Expression::neutral, control).y == Approx(placed.y));
}

TEST_CASE("confidence is low on the frames where two regions could be the marker") {
  const MarkerLayout layout = test::thesisLayout();
  const Similarity2d t = placement(300, 0, false, 640, 200);
  Tracker tracker(handMadeCalibration(layout, t));
  const std::size_t cheek = layout.indexOf("cheek_left");
  double clear = 1.0, ambiguous = 1.0;
  for (int f = 0; f < 20; ++f) {
    auto candidates = jawFace(layout, t, 0.0);
    if (f >= 10) {
      // A second, equally tape-like region 4 px from the cheek marker, below it (not a row).
      Candidate twin = candidates[cheek];
      twin.y += 4.0;
      candidates[cheek].y -= 0.5;
      candidates.push_back(twin);
    }
    const auto& obs = tracker.update(frameOf(f, candidates));
    if (f >= 5 && f < 10) clear = std::min(clear, obs[cheek].confidence);
    if (f >= 10) ambiguous = std::min(ambiguous, obs[cheek].confidence);
  }
  CHECK(clear > 0.8);
  CHECK(ambiguous < 0.6);
}

TEST_CASE("the tracks CSV carries confidence as its last column and reads back by name") {
  const MarkerLayout layout = test::thesisLayout();
  const Similarity2d t = placement(300, 0, false, 640, 200);
  std::vector<FrameCandidates> frames;
  for (int f = 0; f < 5; ++f) frames.push_back(frameOf(f, jawFace(layout, t, 0.05 * f)));
  const Clip tracks = trackFrames(handMadeCalibration(layout, t), frames, {}, Progress{});
  REQUIRE(tracks[0].confidence.size() == layout.size());
  test::TempDir dir;
  writeTracksCsv(tracks, dir / "tracks.csv");
  const std::string text = test::readText(dir / "tracks.csv");
  // An older reader finds the same seven columns first, in the same order and words.
  CHECK(text.rfind("frame,time_ms,marker,x,y,area,state,confidence\n0,0,brow_right_a,", 0) == 0);
  CHECK(text.find(",found,") != std::string::npos);
  const Clip back = readTracksCsv(dir / "tracks.csv");
  REQUIRE(back.size() == tracks.size());
  for (std::size_t f = 0; f < back.size(); ++f) {
    CHECK(back[f].values == tracks[f].values);
    CHECK(back[f].states == tracks[f].states);
    CHECK(back[f].confidence == tracks[f].confidence);
  }
  // Columns are found by name: another order, and a file without confidence, read the same.
  test::writeText(dir / "reordered.csv",
                  "state,marker,frame,time_ms,x,y,area\nfound,a,0,0,1,2,3\nlost,a,1,33,1,2,3\n");
  const Clip reordered = readTracksCsv(dir / "reordered.csv");
  REQUIRE(reordered.size() == 2);
  CHECK(reordered[1].states[0] == ValueState::lost);
  CHECK(reordered[1].values[2] == 3.0);
  CHECK(reordered[0].confidence.empty());
  test::writeText(dir / "bad.csv",
                  "frame,time_ms,marker,x,y,area,state,confidence\n"
                  "0,0,a,1,2,3,found,1.5\n");
  CHECK_THROWS_WITH(readTracksCsv(dir / "bad.csv"),
                    Catch::Contains("bad.csv") && Catch::Contains("confidence"));
}

TEST_CASE("the lower lip's tape merged with a tooth is still found, with less confidence") {
  // A tooth touching the lower lip's tape makes one region: 2.5x the tape's area, its mean
  // diluted to 0.7 of the tape's (under the 0.75 asked of a lone candidate), but clipped (255).
  const MarkerLayout layout = test::thesisLayout();
  const Similarity2d t = placement(300, 0, false, 640, 200);
  Tracker tracker(handMadeCalibration(layout, t));
  const std::size_t lower = layout.indexOf("lip_lower");
  int frame = 0;
  for (; frame < 10; ++frame) tracker.update(frameOf(frame, jawFace(layout, t, 0.05)));
  for (int k = 0; k < 5; ++k, ++frame) {
    auto candidates = jawFace(layout, t, 0.05);
    Candidate& lip = candidates[lower];
    lip.area_px2 *= 2.5;
    lip.mean_luma *= 0.7;
    const auto& obs = tracker.update(frameOf(frame, candidates));
    REQUIRE(obs[lower].found);
    CHECK(obs[lower].candidate == static_cast<std::int32_t>(lower));
    CHECK(obs[lower].confidence < 0.9);
  }
  // The same region without the clip (a large dim blob: a tooth row's merge) is not taken.
  auto candidates = jawFace(layout, t, 0.05);
  candidates[lower].area_px2 *= 2.5;
  candidates[lower].mean_luma *= 0.7;
  candidates[lower].peak_luma = 230;
  const auto& obs = tracker.update(frameOf(frame, candidates));
  CHECK_FALSE(obs[lower].found);
}

namespace {

// A 1280x720 frame the detector sees: skin (luma 90, noise sigma 3), every marker a square of
// tape (9 px) whose light adds to what lies under it, clipped at 255; the lower lip's tape
// dimmer (its top at 235: a fast jaw smears it, it does not clip). Expressions as
// handMadeCalibration's (min: 8 % toward the control marker, max: 12 % out and the mouth open),
// `jaw` opens the mouth further (lower lip and chin down by 0.2 x jaw face units). With `teeth`,
// two lower teeth (opaque, luma 205 and 185, 12 x 6 px) touch the lower lip's tape at its top
// corners and merge with it into one region. `lip` gets the lower lip's true centre.
cv::Mat tapeFace(const MarkerLayout& layout, const Similarity2d& t, Expression expression,
                 double jaw, bool teeth, unsigned seed, Point2d* lip = nullptr) {
  cv::Mat luma(720, 1280, CV_8UC1, cv::Scalar(90));
  std::vector<std::pair<Point2d, double>> tape;  // centre, added light
  for (const auto& m : layout.markers) {
    double x = m.neutral_x, y = m.neutral_y;
    if (expression == Expression::min) {
      x *= 0.92;
      y *= 0.92;
    } else if (expression == Expression::max) {
      x *= 1.12;
      y *= 1.12;
      if (m.id == "lip_lower" || m.id == "chin") y += 0.15;
    }
    if (m.id == "lip_lower" || m.id == "chin") y += 0.2 * jaw;
    const Point2d p = t.apply({x, y});
    const bool lower = m.id == "lip_lower";
    if (lower && lip) *lip = p;
    if (lower && teeth) {
      cv::rectangle(luma, cv::Rect(cvRound(p.x - 4.5) - 11, cvRound(p.y - 4.5) - 6, 12, 6),
                    cv::Scalar(205), cv::FILLED);
      cv::rectangle(luma, cv::Rect(cvRound(p.x + 4.5) - 1, cvRound(p.y - 4.5) - 6, 12, 6),
                    cv::Scalar(185), cv::FILLED);
    }
    tape.push_back({p, lower ? 145.0 : 250.0});
  }
  for (const auto& [p, add] : tape) {
    for (int j = static_cast<int>(p.y) - 7; j <= static_cast<int>(p.y) + 7; ++j) {
      for (int i = static_cast<int>(p.x) - 7; i <= static_cast<int>(p.x) + 7; ++i) {
        // The pixel's share covered by the square, from 8x8 sub-samples.
        int inside = 0;
        for (int a = 0; a < 8; ++a) {
          for (int b = 0; b < 8; ++b) {
            inside += std::abs(i + (a + 0.5) / 8.0 - p.x) <= 4.5 &&
                      std::abs(j + (b + 0.5) / 8.0 - p.y) <= 4.5;
          }
        }
        auto& v = luma.at<std::uint8_t>(j, i);
        v = static_cast<std::uint8_t>(std::lround(std::min(255.0, v + add * inside / 64.0)));
      }
    }
  }
  std::mt19937 random(seed);
  std::normal_distribution<double> noise(0.0, 3.0);
  for (int j = 0; j < luma.rows; ++j) {
    for (auto* v = luma.ptr<std::uint8_t>(j); v != luma.ptr<std::uint8_t>(j) + luma.cols; ++v) {
      *v = static_cast<std::uint8_t>(std::clamp(std::lround(*v + noise(random)), 0L, 255L));
    }
  }
  return luma;
}

}  // namespace

TEST_CASE("a lower lip merged with two teeth keeps its true centre within 3 px, or is lost") {
  // Detection and tracking together, against the tape's true centre: the jaw opens for 30
  // frames; in 15 of them the lower teeth touch the lip's dim tape (it clips only where it lies
  // over a tooth's corner) and make one region with it, whose full intensity-weighted centre lies
  // over 3 px toward them.
  const MarkerLayout layout = test::thesisLayout();
  const Similarity2d t = placement(300, 0, false, 640, 200);
  MarkerDetector detector;
  CalibrationInput input;
  input.layout = layout;
  input.video_width = 1280;
  input.video_height = 720;
  input.video_file = "synthetic";
  input.threshold_parameters = detectorParameters(detector.options());
  for (Expression e : kExpressions) {
    input.frames[static_cast<std::size_t>(e)] = {
        1000 * static_cast<int>(e), detector.detect(tapeFace(layout, t, e, 0.0, false, 1))};
  }
  Tracker tracker(calibrate(input));
  const std::size_t lower = layout.indexOf("lip_lower");
  const double lip_area = tracker.calibration().marker(Expression::neutral, lower).area_px2;
  DetectorOptions full_centre;
  full_centre.centre = CentreMethod::kIntensityWeighted;
  MarkerDetector full(full_centre);
  int merged_found = 0;
  for (int f = 0; f < 30; ++f) {
    INFO("frame " << f);
    const bool teeth = f >= 10 && f < 25;
    Point2d truth;
    const cv::Mat luma = tapeFace(layout, t, Expression::neutral, 0.01 * f, teeth, 100 + f, &truth);
    const std::vector<Candidate> candidates = detector.detect(luma);
    const auto& obs = tracker.update(FrameCandidates{f, 33 * f, candidates});
    if (!teeth) {
      REQUIRE(obs[lower].found);
      CHECK(std::hypot(obs[lower].x - truth.x, obs[lower].y - truth.y) < 1.0);
      continue;
    }
    // The situation is the hard captures': one region, over twice the tape's area, whose full
    // centre is pulled more than 3 px off.
    const auto nearest = [&](const std::vector<Candidate>& cs) {
      return *std::min_element(cs.begin(), cs.end(), [&](const Candidate& a, const Candidate& b) {
        return std::hypot(a.x - truth.x, a.y - truth.y) < std::hypot(b.x - truth.x, b.y - truth.y);
      });
    };
    const Candidate pulled = nearest(full.detect(luma));
    REQUIRE(pulled.area_px2 > 2.0 * lip_area);
    REQUIRE(std::hypot(pulled.x - truth.x, pulled.y - truth.y) > 3.0);
    if (obs[lower].found) {
      ++merged_found;
      CHECK(std::hypot(obs[lower].x - truth.x, obs[lower].y - truth.y) <= 3.0);
    }
  }
  // Kept through the merge, not hidden as lost.
  CHECK(merged_found >= 10);
}
