#include "ilme/markers/detector.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>

#include "ilme/model/status.hpp"
#include "markers/detect_synthetic.hpp"

using namespace ilme;
using namespace ilme::markers;
using ilme::test::Blob;
using ilme::test::renderMarkers;
using ilme::test::SyntheticFrame;

namespace {

std::vector<Candidate> run(MarkerDetector& detector, const SyntheticFrame& frame) {
  return detector.detect(frame.luma.data(), frame.width, frame.height, frame.width);
}

// Index of the candidate nearest to (x, y) and its distance.
std::pair<std::size_t, double> nearest(const std::vector<Candidate>& candidates, double x,
                                       double y) {
  std::size_t best = 0;
  double distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const double d = std::hypot(candidates[i].x - x, candidates[i].y - y);
    if (d < distance) {
      distance = d;
      best = i;
    }
  }
  return {best, distance};
}

// Every marker matched to its own candidate within 1.5 px; returns the mean centre error.
double requireOneCandidatePerMarker(const std::vector<Candidate>& candidates,
                                    const SyntheticFrame& frame) {
  REQUIRE(candidates.size() == frame.markers.size());
  std::vector<bool> used(candidates.size(), false);
  double sum = 0.0;
  for (const Blob& marker : frame.markers) {
    const auto [index, distance] = nearest(candidates, marker.x, marker.y);
    INFO("marker at " << marker.x << ", " << marker.y);
    REQUIRE(distance < 1.5);
    REQUIRE_FALSE(used[index]);
    used[index] = true;
    sum += distance;
  }
  return sum / frame.markers.size();
}

}  // namespace

TEST_CASE("the detector finds every synthetic marker with a mean centre error under 0.3 px") {
  MarkerDetector detector;
  double worst_mean = 0.0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const SyntheticFrame frame = renderMarkers(1280, 720, 12, seed);
    const double mean_error = requireOneCandidatePerMarker(run(detector, frame), frame);
    worst_mean = std::max(worst_mean, mean_error);
  }
  CHECK(worst_mean <= 0.3);
}

TEST_CASE("the detector finds markers at 1080p with the same options") {
  MarkerDetector detector;
  const SyntheticFrame frame = renderMarkers(1920, 1080, 12, 11);
  CHECK(requireOneCandidatePerMarker(run(detector, frame), frame) <= 0.3);
}

TEST_CASE("the area filter drops glints that the threshold alone would keep") {
  const SyntheticFrame frame = renderMarkers(1280, 720, 12, 21, /*glints=*/8);
  DetectorOptions keep_all;
  keep_all.min_area_px2 = 0.0;
  MarkerDetector everything(keep_all);
  CHECK(run(everything, frame).size() == 20);  // the glints are bright enough to be found
  MarkerDetector detector;                     // 25 px² at 720p
  requireOneCandidatePerMarker(run(detector, frame), frame);
}

TEST_CASE("a frame with no markers gives no candidates") {
  const SyntheticFrame frame = renderMarkers(1280, 720, 0, 5);
  MarkerDetector detector;
  CHECK(run(detector, frame).empty());
  DetectorOptions global;
  global.threshold = ThresholdMode::kGlobal;
  global.global_threshold = 120;
  MarkerDetector global_detector(global);
  CHECK(run(global_detector, frame).empty());
}

TEST_CASE("the global threshold finds the same markers on an evenly lit frame") {
  const SyntheticFrame frame = renderMarkers(1280, 720, 12, 31);
  DetectorOptions global;
  global.threshold = ThresholdMode::kGlobal;
  global.global_threshold = 90;
  MarkerDetector detector(global);
  CHECK(requireOneCandidatePerMarker(run(detector, frame), frame) <= 0.3);
}

TEST_CASE("the region of interest ignores lights outside it and keeps full-image coordinates") {
  const SyntheticFrame frame = renderMarkers(1280, 720, 12, 41);
  DetectorOptions options;
  options.roi = RegionOfInterest{0, 0, 640, 720};
  MarkerDetector detector(options);
  const auto candidates = run(detector, frame);
  std::size_t inside = 0;
  for (const Blob& b : frame.markers) {
    // Markers well inside the left half are found at their full-image position.
    if (b.x < 620) {
      ++inside;
      CHECK(nearest(candidates, b.x, b.y).second < 1.0);
    }
  }
  for (const Candidate& c : candidates) CHECK(c.x < 640.0);
  CHECK(candidates.size() >= inside);
  CHECK(candidates.size() <= inside + 1);  // one straddling the edge may be cut in two
}

TEST_CASE("a region of interest outside the image gives no candidates") {
  const SyntheticFrame frame = renderMarkers(320, 240, 3, 2);
  DetectorOptions options;
  options.roi = RegionOfInterest{400, 300, 50, 50};
  MarkerDetector detector(options);
  CHECK(run(detector, frame).empty());
}

TEST_CASE("the thesis position is the region's rightmost pixel and the middle of its rows") {
  SyntheticFrame frame = renderMarkers(640, 480, 0, 3);
  // A hard-edged bright rectangle: columns 100..109, rows 50..55.
  for (int y = 50; y <= 55; ++y) {
    for (int x = 100; x <= 109; ++x) frame.luma[static_cast<std::size_t>(y) * 640 + x] = 230;
  }
  DetectorOptions options;
  options.centre = CentreMethod::kThesis;
  MarkerDetector thesis(options);
  const auto t = run(thesis, frame);
  REQUIRE(t.size() == 1);
  CHECK(t[0].x == 109.5);  // the centre of pixel column 109
  CHECK(t[0].y == Approx(53.0));
  MarkerDetector weighted;
  const auto w = run(weighted, frame);
  REQUIRE(w.size() == 1);
  CHECK(w[0].x == Approx(105.0).margin(0.05));  // columns 100..109 span x 100 to 110
  CHECK(w[0].y == Approx(53.0).margin(0.05));
  // Measurements of the rectangle: 60 pixels, box 10 x 6, all at 230.
  CHECK(w[0].area_px2 == 60.0);
  CHECK(std::max(w[0].box_width, w[0].box_height) == Approx(10.0));
  CHECK(std::min(w[0].box_width, w[0].box_height) == Approx(6.0));
  CHECK(w[0].elongation == Approx(10.0 / 6.0));
  CHECK(w[0].peak_luma == 230.0);
  CHECK(w[0].mean_luma == Approx(230.0));
}

TEST_CASE("elongation and brightness describe each candidate") {
  SyntheticFrame frame = renderMarkers(640, 480, 0, 9);
  std::vector<double> image(frame.luma.begin(), frame.luma.end());
  ilme::test::addBlob(image, 640, 480, Blob{200.3, 200.7, 3.0, 3.0, 180.0});
  ilme::test::addBlob(image, 640, 480, Blob{400.6, 300.2, 8.0, 2.5, 180.0});
  for (std::size_t i = 0; i < image.size(); ++i) {
    frame.luma[i] = static_cast<std::uint8_t>(std::min(255.0, image[i]));
  }
  MarkerDetector detector;
  const auto candidates = run(detector, frame);
  REQUIRE(candidates.size() == 2);
  const Candidate& round = candidates[0];  // ordered by y
  const Candidate& long_one = candidates[1];
  CHECK(round.x == Approx(200.3).margin(0.2));
  CHECK(round.elongation < 1.3);
  CHECK(long_one.elongation > 2.0);
  CHECK(round.peak_luma >= 180.0);
  CHECK(round.mean_luma < round.peak_luma);
  CHECK(round.mean_luma > 60.0);
}

TEST_CASE("the minimum area scales with the image's resolution") {
  DetectorOptions options;
  CHECK(options.minAreaFor(1280, 720) == Approx(25.0));
  CHECK(options.minAreaFor(1920, 1080) == Approx(56.25));
  CHECK(options.minAreaFor(720, 1280) == Approx(25.0));  // portrait: the shorter side counts
  options.scale_area_with_resolution = false;
  CHECK(options.minAreaFor(1920, 1080) == Approx(25.0));
  // A 6x7 = 42 px² square is kept at 720p and dropped at 1080p.
  for (const auto& [w, h, expected] : {std::tuple{1280, 720, 1}, std::tuple{1920, 1080, 0}}) {
    std::vector<std::uint8_t> luma(static_cast<std::size_t>(w) * h, 20);
    for (int y = 300; y < 307; ++y) {
      for (int x = 300; x < 306; ++x) luma[static_cast<std::size_t>(y) * w + x] = 220;
    }
    MarkerDetector detector;
    CHECK(detector.detect(luma.data(), w, h, w).size() == static_cast<std::size_t>(expected));
  }
}

TEST_CASE("detector options that make no sense are rejected with the field named") {
  DetectorOptions options;
  options.block_size_px = 40;
  CHECK_THAT(options.validate().message(), Catch::Contains("block_size_px"));
  options = {};
  options.offset = -1;
  CHECK_THAT(options.validate().message(), Catch::Contains("offset"));
  options = {};
  options.roi = RegionOfInterest{0, 0, 0, 10};
  CHECK_THAT(options.validate().message(), Catch::Contains("roi"));
  options = {};
  options.max_area_px2 = 10;
  CHECK_THAT(options.validate().message(), Catch::Contains("max_area_px2"));
  CHECK_THROWS_AS(MarkerDetector(options), InputError);
  CHECK(DetectorOptions{}.validate().isOk());
}

TEST_CASE("the adaptive threshold is luma > exact window mean + offset with replicated borders") {
  std::mt19937 random(12);
  std::uniform_int_distribution<int> value(0, 255);
  for (const auto& [width, height] : {std::pair{37, 23}, std::pair{64, 48}}) {
    cv::Mat luma(height, width, CV_8UC1);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) luma.at<std::uint8_t>(y, x) = std::uint8_t(value(random));
    }
    for (const int block : {3, 7, 41}) {
      for (const double offset : {0.0, 10.5, 30.0}) {
        DetectorOptions options;
        options.block_size_px = block;
        options.offset = offset;
        const cv::Mat binary = thresholdImage(luma, options);
        cv::Mat opencv;
        cv::adaptiveThreshold(luma, opencv, 255, cv::ADAPTIVE_THRESH_MEAN_C, cv::THRESH_BINARY,
                              block, -offset);
        int wrong = 0;
        int opencv_disagrees_clearly = 0;
        const int r = block / 2;
        for (int y = 0; y < height; ++y) {
          for (int x = 0; x < width; ++x) {
            double sum = 0.0;
            for (int dy = -r; dy <= r; ++dy) {
              for (int dx = -r; dx <= r; ++dx) {
                sum += luma.at<std::uint8_t>(std::clamp(y + dy, 0, height - 1),
                                             std::clamp(x + dx, 0, width - 1));
              }
            }
            const double mean = sum / (block * block);
            const double margin = luma.at<std::uint8_t>(y, x) - mean - offset;
            const bool expected = margin > 0.0;
            if ((binary.at<std::uint8_t>(y, x) == 255) != expected) ++wrong;
            // OpenCV rounds the mean first: it may differ only within one luma level.
            if (std::abs(margin) > 1.0 && (opencv.at<std::uint8_t>(y, x) == 255) != expected) {
              ++opencv_disagrees_clearly;
            }
          }
        }
        INFO(width << "x" << height << " block " << block << " offset " << offset);
        CHECK(wrong == 0);
        CHECK(opencv_disagrees_clearly == 0);
      }
    }
  }
}

namespace {

// A 720x720 frame (the centre's pull limit is given at 720p) on a background of luma 80.
cv::Mat plainFrame() { return cv::Mat(720, 720, CV_8UC1, cv::Scalar(80)); }

// The share of pixel (i, j) covered by a disc, from 8x8 sub-samples.
double discCoverage(int i, int j, double cx, double cy, double radius) {
  int inside = 0;
  for (int a = 0; a < 8; ++a) {
    for (int b = 0; b < 8; ++b) {
      const double x = i + (a + 0.5) / 8.0, y = j + (b + 0.5) / 8.0;
      if (std::hypot(x - cx, y - cy) <= radius) ++inside;
    }
  }
  return inside / 64.0;
}

// The intensity-weighted centre of the pixels above `threshold` (weight luma - threshold, pixel
// centres at integer + 0.5), worked out independently of the detector: the frame holds one region.
cv::Point2d weightedCentre(const cv::Mat& luma, int threshold) {
  double w = 0.0, wx = 0.0, wy = 0.0;
  for (int j = 0; j < luma.rows; ++j) {
    for (int i = 0; i < luma.cols; ++i) {
      const int l = luma.at<std::uint8_t>(j, i);
      if (l <= threshold) continue;
      w += l - threshold;
      wx += (l - threshold) * (i + 0.5);
      wy += (l - threshold) * (j + 0.5);
    }
  }
  return {wx / w, wy / w};
}

DetectorOptions globalAt(int threshold) {
  DetectorOptions options;
  options.threshold = ThresholdMode::kGlobal;
  options.global_threshold = threshold;
  return options;
}

}  // namespace

TEST_CASE("a tooth merged with saturated tape does not pull the tape's centre") {
  // A flat clipped tape disc (radius 6 px, centre known) with a tooth (luma 200, 10 x 8 px)
  // touching its top edge: one region. The plateau's centre is the disc's; the full weighted
  // centre is pulled toward the tooth.
  cv::Mat luma = plainFrame();
  const double cx = 300.3, cy = 300.7, radius = 6.0;
  cv::rectangle(luma, cv::Rect(296, 287, 10, 8), cv::Scalar(200), cv::FILLED);
  for (int j = 290; j < 312; ++j) {
    for (int i = 290; i < 312; ++i) {
      const double c = discCoverage(i, j, cx, cy, radius);
      if (c <= 0.0) continue;
      auto& p = luma.at<std::uint8_t>(j, i);
      p = static_cast<std::uint8_t>(std::lround(p + c * (255.0 - p)));
    }
  }
  const cv::Point2d full = weightedCentre(luma, 100);
  REQUIRE(std::hypot(full.x - cx, full.y - cy) > 2.0);  // what the full centre would give

  MarkerDetector detector(globalAt(100));
  const std::vector<Candidate> found = detector.detect(luma);
  REQUIRE(found.size() == 1);
  CHECK(found[0].x == Approx(cx).margin(0.1));
  CHECK(found[0].y == Approx(cy).margin(0.1));
}

TEST_CASE("a region that only grades up to saturation keeps its full intensity-weighted centre") {
  // A dimmed tape disc whose brightness rises from 200 on its left to 252 on its right (a
  // vignetting slope, no clipped plateau): fewer than 10 pixels reach 250, so its centre is the
  // full weighted one, not the centre of its brightest side.
  cv::Mat luma = plainFrame();
  const double cx = 400.4, cy = 200.6, radius = 7.0;
  for (int j = 190; j < 212; ++j) {
    for (int i = 390; i < 412; ++i) {
      const double c = discCoverage(i, j, cx, cy, radius);
      if (c <= 0.0) continue;
      const double top = 226.0 + 26.0 * (i + 0.5 - cx) / radius;
      auto& p = luma.at<std::uint8_t>(j, i);
      p = static_cast<std::uint8_t>(std::lround(p + c * (top - p)));
    }
  }
  int at_250 = 0;
  double bright_x = 0.0;
  int bright = 0;
  for (int j = 0; j < luma.rows; ++j) {
    for (int i = 0; i < luma.cols; ++i) {
      const int l = luma.at<std::uint8_t>(j, i);
      if (l >= 250) ++at_250;
      if (l >= 236) {
        bright_x += i + 0.5;
        ++bright;
      }
    }
  }
  REQUIRE(at_250 < 10);
  REQUIRE(bright >= 20);                  // the bright side, within 16 levels of the peak,
  REQUIRE(bright_x / bright - cx > 3.0);  // lies well right of the disc's centre
  const cv::Point2d full = weightedCentre(luma, 100);

  MarkerDetector detector(globalAt(100));
  const std::vector<Candidate> found = detector.detect(luma);
  REQUIRE(found.size() == 1);
  CHECK(found[0].x == Approx(full.x).margin(1e-9));
  CHECK(found[0].y == Approx(full.y).margin(1e-9));
}

TEST_CASE("a lone clipped tape piece keeps its full intensity-weighted centre") {
  // A Gaussian spot of amplitude 350 over the background, clipped at 255: a real plateau, but
  // nothing pulls the weighted centre off it, so the (more precise) full centre is given.
  cv::Mat luma = plainFrame();
  const double cx = 500.37, cy = 410.81, sigma = 4.0;
  for (int j = 390; j < 432; ++j) {
    for (int i = 480; i < 522; ++i) {
      const double r2 = (i + 0.5 - cx) * (i + 0.5 - cx) + (j + 0.5 - cy) * (j + 0.5 - cy);
      const double l = 80.0 + 350.0 * std::exp(-0.5 * r2 / (sigma * sigma));
      luma.at<std::uint8_t>(j, i) = static_cast<std::uint8_t>(std::lround(std::min(255.0, l)));
    }
  }
  const cv::Point2d full = weightedCentre(luma, 100);
  MarkerDetector detector(globalAt(100));
  const std::vector<Candidate> found = detector.detect(luma);
  REQUIRE(found.size() == 1);
  CHECK(found[0].peak_luma == 255);
  CHECK(found[0].x == Approx(full.x).margin(1e-9));
  CHECK(found[0].y == Approx(full.y).margin(1e-9));
  CHECK(found[0].x == Approx(cx).margin(0.05));
  CHECK(found[0].y == Approx(cy).margin(0.05));
}

namespace {

// The share of pixel (i, j) covered by an axis-aligned square of half side `half` centred at
// (cx, cy), from 8x8 sub-samples.
double squareCoverage(int i, int j, double cx, double cy, double half) {
  int inside = 0;
  for (int a = 0; a < 8; ++a) {
    for (int b = 0; b < 8; ++b) {
      const double x = i + (a + 0.5) / 8.0, y = j + (b + 0.5) / 8.0;
      if (std::abs(x - cx) <= half && std::abs(y - cy) <= half) ++inside;
    }
  }
  return inside / 64.0;
}

// Adds `amount` times the square's coverage to every pixel, clipped at 255 (tape's light adds
// to whatever lies under it).
void addSquare(cv::Mat& luma, double cx, double cy, double half, double amount) {
  for (int j = static_cast<int>(cy - half) - 2; j <= static_cast<int>(cy + half) + 2; ++j) {
    for (int i = static_cast<int>(cx - half) - 2; i <= static_cast<int>(cx + half) + 2; ++i) {
      const double c = squareCoverage(i, j, cx, cy, half);
      if (c <= 0.0) continue;
      auto& p = luma.at<std::uint8_t>(j, i);
      p = static_cast<std::uint8_t>(std::lround(std::min(255.0, p + amount * c)));
    }
  }
}

}  // namespace

TEST_CASE("teeth merged with tape that does not clip do not pull the tape's centre") {
  // The hard captures' lower lip: a tape square (9 px, its top at 235, nowhere clipped) with two
  // teeth (opaque, luma 195 and 170, 10 x 5 px) touching its top corners: one region, no
  // saturated plateau. The teeth's flat levels lie under the tape's top; the tape's centre is
  // that of the pixels above them.
  cv::Mat luma = plainFrame();
  const double cx = 300.3, cy = 300.0;
  cv::rectangle(luma, cv::Rect(288, 290, 10, 5), cv::Scalar(195), cv::FILLED);
  cv::rectangle(luma, cv::Rect(303, 290, 10, 5), cv::Scalar(170), cv::FILLED);
  addSquare(luma, cx, cy, 4.5, 155.0);
  const cv::Point2d full = weightedCentre(luma, 100);
  REQUIRE(std::hypot(full.x - cx, full.y - cy) > 3.0);  // what the full centre would give

  MarkerDetector detector(globalAt(100));
  const std::vector<Candidate> found = detector.detect(luma);
  REQUIRE(found.size() == 1);
  CHECK(found[0].peak_luma < 250);
  CHECK(found[0].area_px2 > 2.0 * 81.0);
  CHECK(found[0].x == Approx(cx).margin(0.5));
  CHECK(found[0].y == Approx(cy).margin(0.5));
}

TEST_CASE("a lone piece smeared unevenly by motion keeps its full intensity-weighted centre") {
  // A tape square moving down and slowing over the exposure (positions y0 + 14 (1 - (1 - s)^2)
  // for s evenly spread in [0, 1)): its light piles up at the slow end, a ramp up to about 240
  // with no flat level under its top. The full weighted centre is the mean of its positions (the
  // truth a tracker wants); the bright end's centre would lie several pixels down.
  cv::Mat luma = plainFrame();
  const double cx = 400.4, y0 = 200.2;
  const int samples = 200;
  std::vector<double> sums(static_cast<std::size_t>(luma.rows) * luma.cols, 0.0);
  for (int k = 0; k < samples; ++k) {
    const double s = (k + 0.5) / samples;
    const double y = y0 + 14.0 * (1.0 - (1.0 - s) * (1.0 - s));
    for (int j = static_cast<int>(y) - 7; j <= static_cast<int>(y) + 7; ++j) {
      for (int i = static_cast<int>(cx) - 7; i <= static_cast<int>(cx) + 7; ++i) {
        sums[static_cast<std::size_t>(j) * luma.cols + i] +=
            squareCoverage(i, j, cx, y, 4.5) * 200.0 / samples;
      }
    }
  }
  std::mt19937 random(11);
  std::normal_distribution<double> noise(0.0, 4.0);  // sensor noise, as on the hard captures
  for (int j = 0; j < luma.rows; ++j) {
    for (int i = 0; i < luma.cols; ++i) {
      const double l = 80.0 + sums[static_cast<std::size_t>(j) * luma.cols + i] + noise(random);
      luma.at<std::uint8_t>(j, i) = static_cast<std::uint8_t>(std::lround(std::min(255.0, l)));
    }
  }
  double peak = 0.0;
  for (int j = 0; j < luma.rows; ++j) {
    for (int i = 0; i < luma.cols; ++i) peak = std::max<double>(peak, luma.at<std::uint8_t>(j, i));
  }
  REQUIRE(peak < 250.0);
  const cv::Point2d full = weightedCentre(luma, 100);

  MarkerDetector detector(globalAt(100));
  const std::vector<Candidate> found = detector.detect(luma);
  REQUIRE(found.size() == 1);
  CHECK(found[0].x == Approx(full.x).margin(1e-9));
  CHECK(found[0].y == Approx(full.y).margin(1e-9));
}

namespace {
bool sameCandidate(const Candidate& a, const Candidate& b) {
  return a.x == b.x && a.y == b.y && a.area_px2 == b.area_px2 && a.box_width == b.box_width &&
         a.box_height == b.box_height && a.box_angle_deg == b.box_angle_deg &&
         a.mean_luma == b.mean_luma && a.peak_luma == b.peak_luma;
}
}  // namespace

TEST_CASE("a window gives exactly the full frame's regions that lie wholly inside it") {
  // Dense markers, glints and bright bars on the image's edges; windows of every size, cut by
  // the image's edges and cutting through regions.
  SyntheticFrame frame = renderMarkers(640, 360, 40, 21, 30);
  for (int y = 150; y < 158; ++y) {
    for (int x = 0; x < 6; ++x) frame.luma[static_cast<std::size_t>(y) * 640 + x] = 250;
    for (int x = 634; x < 640; ++x) frame.luma[static_cast<std::size_t>(y) * 640 + x] = 240;
  }
  media::VideoFrame video;
  video.width = frame.width;
  video.height = frame.height;
  video.luma = frame.luma;
  for (const bool with_roi : {false, true}) {
    DetectorOptions options;
    if (with_roi) options.roi = RegionOfInterest{0, 20, 600, 330};
    MarkerDetector detector(options);
    const std::vector<Candidate> full = detector.detect(video);
    REQUIRE(full.size() >= 40);
    std::mt19937 random(5);
    std::uniform_int_distribution<int> corner(-40, 640), size(8, 240);
    std::size_t kept = 0, cut = 0;
    for (int trial = 0; trial < 300; ++trial) {
      const RegionOfInterest window{corner(random), corner(random) * 360 / 640, size(random),
                                    size(random)};
      INFO("roi " << with_roi << ", window " << window.x << "," << window.y << " " << window.width
                  << "x" << window.height);
      const std::vector<Candidate> part = detector.detectIn(video, window);
      // Every region given is one of the full frame's, to the last bit.
      for (const Candidate& c : part) {
        const bool found = std::any_of(full.begin(), full.end(),
                                       [&](const Candidate& f) { return sameCandidate(c, f); });
        CHECK(found);
      }
      // Every full-frame region well inside the window (or its part of the image) is given.
      const int x0 = std::max(window.x, options.roi ? options.roi->x : 0);
      const int y0 = std::max(window.y, options.roi ? options.roi->y : 0);
      const int x1 = std::min(
          {window.x + window.width, 640, options.roi ? options.roi->x + options.roi->width : 640});
      const int y1 = std::min({window.y + window.height, 360,
                               options.roi ? options.roi->y + options.roi->height : 360});
      for (const Candidate& f : full) {
        const double reach = std::max(f.box_width, f.box_height) + 2.0;
        const bool inside = (f.x - reach >= x0 || x0 <= 0) && (f.y - reach >= y0 || y0 <= 0) &&
                            (f.x + reach <= x1 || x1 >= 640) && (f.y + reach <= y1 || y1 >= 360);
        const bool outside =
            f.x + reach < x0 || f.x - reach > x1 || f.y + reach < y0 || f.y - reach > y1;
        const bool given = std::any_of(part.begin(), part.end(),
                                       [&](const Candidate& c) { return sameCandidate(c, f); });
        if (inside) CHECK(given);
        if (inside) ++kept;
        if (!inside && !outside && !given) ++cut;
        if (outside) CHECK_FALSE(given);
      }
    }
    CHECK(kept > 100);
    CHECK(cut > 20);  // windows did cut through regions, and those were left out
  }
}
