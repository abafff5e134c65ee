#include "ilme/markers/detector.hpp"

#include <opencv2/core/core_c.h>
#include <opencv2/imgproc/imgproc_c.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

namespace ilme::markers {

namespace {
constexpr int kSaturated = 250;  // luma from which a pixel counts as clipped (saturated tape)
constexpr int kCoreDepth = 16;   // a plateau's core: the pixels within this many levels of the peak
// The core centre replaces the full intensity-weighted one only when the two are this far apart
// (pixels at 720p, scaled with the image): on a lone tape piece they agree to noise (about 0.1 px)
// and the full centre, from more pixels, is the more precise; a tooth or glint merged into the
// region pulls the full centre by several pixels and the core, on the tape alone, stays.
constexpr double kCorePullPx = 0.6;
// A dim plateau (coreCentreOf): a histogram window this many levels wide holding at least this
// share of the region's pixels and twice the window above it, at least kPlateauGap levels under
// the region's peak; the core's floor lies kNoiseMargin above it (about 1.5 sigma of the hard
// captures' noise, 5 levels).
constexpr int kModeWidth = 10;
constexpr double kModeShare = 0.12;
constexpr int kPlateauGap = 30;
constexpr int kNoiseMargin = 8;
// ... and at least this share of the peak: teeth are lit by the phone's light as the tape is (150
// to 200 under tape at 230 to 255 on the hard captures); the dim tail of a smeared piece lies
// lower.
constexpr double kModeLumaRatio = 0.6;

// The centre of a region's core, weight luma - floor over the mask pixels brighter than the
// floor, in image pixel indices, when it lies more than pull_px from `full`, the region's full
// weighted centre (something dimmer merged into the region pulls it); false otherwise (the full
// centre stands). The core is, by the first that applies:
//  1. above a dim plateau: tape merged with a tooth (an opaque, flat, dimmer blob: luma 150..200
//     on the hard captures, with the tape's top at 230..255) shows as a flat level in the
//     region's histogram: a window of kModeWidth levels holding at least kModeShare of its
//     pixels and at least twice the window above it, at least kPlateauGap under the peak and at
//     least kModeLumaRatio of it. The floor is kNoiseMargin above the brightest such window, so
//     every tooth (there may be two at different levels) stays out and the tape, with the part
//     of it that lies over the tooth, stays in; the pixels over it must be at least kModeShare
//     of the region too. A lone piece has no such level under its top: its rim, a slope across
//     it (uneven light) or a smear (motion, slowing: brighter at one end) grade evenly up to its
//     brightest pixels, and its full centre is the right one.
//  2. a clipped plateau's core, the pixels within kCoreDepth of the peak, when the region holds a
//     real plateau: at least 10 pixels at >= kSaturated and 10 % of the region (fewer: a few
//     noisy pixels touching 250 on unsaturated tape, or a dimmed tape whose brightness merely
//     grades up to 250: its "core" would be the brighter side of a slope, not the tape's
//     middle).
// Measured on the hard bench captures (bench/README.md): the wrong lower-lip frames were tape
// merged with one or two teeth, whose area hid the plateau (17 to 39 pixels, under 10 % of a
// region of 340 to 400) or whose tape did not clip at all (seed 4). (A floor at the clip level, 249, would
// keep the brightest teeth out of the core, but a tape piece dimmed by vignetting to about 255
// clips on its brighter side only, and that floor puts its centre there, 3 to 4 px off; keeping
// only the core's connected part that clips most did not help either.)
bool coreCentreOf(const cv::Mat& src, const cv::Mat& mask, const cv::Rect& box, cv::Point origin,
                  int peak, const Candidate& full, double pull_px, Candidate& c) {
  std::array<std::int64_t, 257> histogram{};
  std::int64_t count = 0, plateau = 0;
  for (int y = 0; y < box.height; ++y) {
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    const std::uint8_t* l = src.ptr<std::uint8_t>(box.y + y) + box.x;
    for (int x = 0; x < box.width; ++x) {
      if (m[x] == 0) continue;
      ++histogram[l[x]];
      ++count;
      if (l[x] >= kSaturated) ++plateau;
    }
  }
  // 1. The brightest dim mode (window [v, v + kModeWidth)), at least kPlateauGap under the peak.
  int floor_luma = -1;
  std::int64_t window = 0;
  const int lowest = static_cast<int>(std::ceil(kModeLumaRatio * peak));
  for (int v = 0; v + kModeWidth <= peak - kPlateauGap + 1; ++v) {
    if (v == 0) {
      for (int k = 0; k < kModeWidth; ++k) window += histogram[k];
    } else {
      window += histogram[v + kModeWidth - 1] - histogram[v - 1];
    }
    // A flat level ends in a drop: the window above holds at most half as many.
    std::int64_t above = 0;
    for (int k = v + kModeWidth; k < std::min(256, v + 2 * kModeWidth); ++k) above += histogram[k];
    if (v >= lowest && static_cast<double>(window) >= kModeShare * static_cast<double>(count) &&
        2 * above <= window) {
      floor_luma = v + kModeWidth - 1 + kNoiseMargin;
    }
  }
  // The weighted centre of the pixels over `floor`, and how many they are.
  auto centreOver = [&](int floor) {
    double w_sum = 0.0, wx = 0.0, wy = 0.0;
    std::int64_t core = 0;
    for (int y = 0; y < box.height; ++y) {
      const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
      const std::uint8_t* l = src.ptr<std::uint8_t>(box.y + y) + box.x;
      for (int x = 0; x < box.width; ++x) {
        if (m[x] == 0 || l[x] <= floor) continue;
        const double w = l[x] - floor;
        ++core;
        w_sum += w;
        wx += w * (origin.x + box.x + x);
        wy += w * (origin.y + box.y + y);
      }
    }
    if (w_sum > 0.0) {
      c.x = wx / w_sum;  // image pixel indices
      c.y = wy / w_sum;
    }
    return w_sum > 0.0 ? core : std::int64_t{0};
  };
  // Above a dim plateau, the core must itself be a mode's worth of the region: the brighter end
  // of a piece smeared unevenly by motion is a few pixels over a broad top, not tape.
  bool found =
      floor_luma >= 0 && peak - floor_luma >= kCoreDepth &&
      static_cast<double>(centreOver(floor_luma)) >= kModeShare * static_cast<double>(count);
  if (!found && peak >= kSaturated && plateau >= 10 && 10 * plateau >= count) {
    found = centreOver(peak - kCoreDepth) > 0;  // 2. a real clipped plateau
  }
  if (!found) return false;
  return std::hypot(c.x - full.x, c.y - full.y) > pull_px;
}
}  // namespace

namespace {
std::string number(double value) {
  std::string text = std::to_string(value);
  while (!text.empty() && text.back() == '0') text.pop_back();
  if (!text.empty() && text.back() == '.') text.pop_back();
  return text;
}
}  // namespace

Status DetectorOptions::validate() const {
  if (block_size_px < 3 || block_size_px % 2 == 0 || block_size_px > 1001) {
    return Status::invalid("block_size_px = " + std::to_string(block_size_px) +
                           ": must be odd, 3 to 1001 (try 41)");
  }
  if (!(offset >= 0.0 && offset <= 255.0)) {
    return Status::invalid("offset = " + number(offset) + ": must be 0 to 255 (try 30)");
  }
  if (global_threshold < 0 || global_threshold > 254) {
    return Status::invalid("global_threshold = " + std::to_string(global_threshold) +
                           ": must be 0 to 254 (try 200)");
  }
  if (!(min_area_px2 >= 0.0) || !std::isfinite(min_area_px2)) {
    return Status::invalid("min_area_px2 = " + number(min_area_px2) + ": must be >= 0 (try 25)");
  }
  if (!(max_area_px2 >= 0.0) || !std::isfinite(max_area_px2) ||
      (max_area_px2 > 0.0 && max_area_px2 < min_area_px2)) {
    return Status::invalid("max_area_px2 = " + number(max_area_px2) +
                           ": must be 0 (no limit) or at least min_area_px2");
  }
  if (roi && (roi->width <= 0 || roi->height <= 0 || roi->x < 0 || roi->y < 0)) {
    return Status::invalid("roi = " + std::to_string(roi->x) + "," + std::to_string(roi->y) + "," +
                           std::to_string(roi->width) + "," + std::to_string(roi->height) +
                           ": needs x, y >= 0 and a positive width and height");
  }
  return Status::ok();
}

namespace {
// One row of the adaptive threshold: window sums from the prefix, the exact integer decision and
// the excess over the rounded mean. Restrict pointers let the compiler vectorise it.
__attribute__((optimize("O3"), target_clones("avx2", "default"))) void windowRow(
    const std::uint8_t* __restrict in, const std::uint32_t* __restrict left,
    const std::uint32_t* __restrict right, std::uint32_t n, std::uint32_t k, float inverse_n,
    std::uint8_t* __restrict out, std::uint8_t* __restrict ex, int width) {
  for (int x = 0; x < width; ++x) {
    const std::uint32_t sum = right[x] - left[x];
    const std::uint32_t luma = in[x];
    out[x] = luma * n >= sum + k ? 255 : 0;
    const int mean = static_cast<int>(static_cast<float>(static_cast<int>(sum)) * inverse_n + 0.5f);
    const int e = static_cast<int>(luma) - mean;
    ex[x] = static_cast<std::uint8_t>(e > 0 ? e : 0);
  }
}

__attribute__((optimize("O3"), target_clones("avx2", "default"))) void slideColumns(
    std::uint32_t* __restrict sums, const std::uint8_t* __restrict add,
    const std::uint8_t* __restrict drop, int width) {
  for (int x = 0; x < width; ++x) sums[x] = sums[x] + add[x] - drop[x];
}

// The adaptive threshold in one pass, about twice as fast as boxFilter + subtract + threshold:
// foreground (255) where luma > mean + offset, with mean the exact average of the block x block
// window around the pixel (borders replicated, as adaptiveThreshold's BORDER_REPLICATE). Running
// column sums slide down the image; each row's window sums come from a prefix sum of the column
// sums. The decision is made in integers (luma * N >= sum + K), so it is exact; `excess` gets
// luma - round(mean), saturated at 0, for the centre weights. Only `area` of `src` is written
// (binary and excess are area-sized), its means taken over src's pixels around it: the values are
// those of a pass over the whole of src.
__attribute__((optimize("O3"))) void adaptiveMeanBinary(const cv::Mat& src, const cv::Rect& area,
                                                        int block, double offset,
                                                        std::vector<std::uint32_t>& column_sums,
                                                        std::vector<std::uint32_t>& prefix,
                                                        cv::Mat& binary, cv::Mat& excess) {
  const int width = src.cols;
  const int height = src.rows;
  const int r = block / 2;
  const auto n = static_cast<std::uint32_t>(block * block);
  // luma * N > sum + offset * N  <=>  luma * N >= sum + floor(offset * N) + 1.
  const auto k = static_cast<std::uint32_t>(std::floor(offset * n)) + 1u;
  const float inverse_n = 1.0f / static_cast<float>(n);
  binary.create(area.height, area.width, CV_8UC1);
  excess.create(area.height, area.width, CV_8UC1);
  // The columns the windows reach, within the image; beyond it the edge column is replicated.
  const int c0 = std::max(0, area.x - r);
  const int c1 = std::min(width, area.x + area.width + r);
  const int columns = c1 - c0;
  const int left = c0 - (area.x - r);
  const int right = (area.x + area.width + r) - c1;
  column_sums.assign(columns, 0);
  prefix.resize(static_cast<std::size_t>(area.width) + 2 * r + 1);
  auto row = [&](int y) { return src.ptr<std::uint8_t>(std::clamp(y, 0, height - 1)) + c0; };
  std::uint32_t* sums = column_sums.data();
  for (int dy = -r; dy <= r; ++dy) {
    const std::uint8_t* in = row(area.y + dy);
    for (int x = 0; x < columns; ++x) sums[x] += in[x];
  }
  std::uint32_t* p = prefix.data();
  for (int y = 0; y < area.height; ++y) {
    // Prefix over the area's row extended by r columns on each side (replicated beyond the image).
    std::uint32_t acc = 0;
    p[0] = 0;
    std::uint32_t* q = p + 1;
    for (int i = 0; i < left; ++i) *q++ = acc += sums[0];
    for (int x = 0; x < columns; ++x) *q++ = acc += sums[x];
    for (int i = 0; i < right; ++i) *q++ = acc += sums[columns - 1];
    windowRow(src.ptr<std::uint8_t>(area.y + y) + area.x, p, p + 2 * r + 1, n, k, inverse_n,
              binary.ptr<std::uint8_t>(y), excess.ptr<std::uint8_t>(y), area.width);
    // Slide the column sums down one row.
    if (y + 1 < area.height) {
      slideColumns(sums, row(area.y + y + 1 + r), row(area.y + y - r), columns);
    }
  }
}

double areaScale(const DetectorOptions& options, int width, int height) {
  if (!options.scale_area_with_resolution) return 1.0;
  const double side = std::min(width, height) / 720.0;
  return side * side;
}
}  // namespace

double DetectorOptions::minAreaFor(int width, int height) const {
  return min_area_px2 * areaScale(*this, width, height);
}

double DetectorOptions::maxAreaFor(int width, int height) const {
  return max_area_px2 * areaScale(*this, width, height);
}

cv::Mat thresholdImage(const cv::Mat& luma, const DetectorOptions& options) {
  CV_Assert(luma.type() == CV_8UC1);
  throwIfInvalid(options.validate(), "detector options");
  cv::Mat binary;
  cv::Mat excess;
  if (options.threshold == ThresholdMode::kAdaptiveMean) {
    std::vector<std::uint32_t> sums;
    std::vector<std::uint32_t> prefix;
    adaptiveMeanBinary(luma, cv::Rect(0, 0, luma.cols, luma.rows), options.block_size_px,
                       options.offset, sums, prefix, binary, excess);
  } else {
    cv::threshold(luma, binary, options.global_threshold, 255, cv::THRESH_BINARY);
  }
  return binary;
}

void MarkerDetector::ContourStorage::Release::operator()(CvMemStorage* storage) const {
  cvReleaseMemStorage(&storage);
}

MarkerDetector::ContourStorage::ContourStorage() : storage(cvCreateMemStorage(0)) {}

MarkerDetector::MarkerDetector(DetectorOptions options) : options_(std::move(options)) {
  throwIfInvalid(options_.validate(), "detector options");
}

namespace {
// A width x height 8-bit image over `buffer`, grown when too small and never shrunk.
cv::Mat scratchImage(std::vector<std::uint8_t>& buffer, int width, int height) {
  const std::size_t size = static_cast<std::size_t>(width) * height;
  if (buffer.size() < size) buffer.resize(size);
  return cv::Mat(height, width, CV_8UC1, buffer.data());
}
}  // namespace

// The outer contours of binary_'s regions into contours_[0 .. contour_count_), as
// cv::findContours(RETR_EXTERNAL, CHAIN_APPROX_SIMPLE) gives them, scanning bordered_ in place.
void MarkerDetector::findRegions(int width, int height) {
  CvMemStorage* storage = contour_storage_.storage.get();
  cvClearMemStorage(storage);
  CvMat image = cvMat(height + 2, width + 2, CV_8UC1, bordered_.data());
  CvSeq* first = nullptr;
  // The scanner zeroes the image's outermost pixels (our border) and marks the regions in place;
  // the offset takes the border off the points.
  cvFindContours(&image, storage, &first, sizeof(CvContour), CV_RETR_EXTERNAL,
                 CV_CHAIN_APPROX_SIMPLE, cvPoint(-1, -1));
  contour_count_ = 0;
  for (CvSeq* c = first; c != nullptr; c = c->h_next) {
    if (contours_.size() <= contour_count_) contours_.emplace_back();
    std::vector<cv::Point>& points = contours_[contour_count_++];
    points.resize(static_cast<std::size_t>(c->total));
    cvCvtSeqToArray(c, points.data());
  }
}

std::vector<Candidate> MarkerDetector::detect(const media::VideoFrame& frame) {
  return detect(frame.luma.data(), frame.width, frame.height, frame.width);
}

std::vector<Candidate> MarkerDetector::detectIn(const media::VideoFrame& frame,
                                                const RegionOfInterest& window, int* regions_cut) {
  int cut = 0;
  if (regions_cut == nullptr) regions_cut = &cut;
  if (frame.width <= 0 || frame.height <= 0) return {};
  const cv::Mat image(frame.height, frame.width, CV_8UC1,
                      const_cast<std::uint8_t*>(frame.luma.data()),
                      static_cast<std::size_t>(frame.width));
  const cv::Rect base = lookedAt(frame.width, frame.height);
  if (base.empty()) return {};
  // The window within the part a full pass looks at, in that part's coordinates.
  const cv::Rect area =
      (cv::Rect(window.x, window.y, window.width, window.height) & base) - base.tl();
  if (area.empty()) return {};
  return detectArea(image(base), base.tl(), area, regions_cut, frame.width, frame.height);
}

std::vector<Candidate> MarkerDetector::detect(const cv::Mat& luma) {
  CV_Assert(luma.type() == CV_8UC1);
  return detect(luma.data, luma.cols, luma.rows, static_cast<std::ptrdiff_t>(luma.step));
}

cv::Rect MarkerDetector::lookedAt(int width, int height) const {
  cv::Rect area(0, 0, width, height);
  if (options_.roi) {
    area &= cv::Rect(options_.roi->x, options_.roi->y, options_.roi->width, options_.roi->height);
  }
  return area;
}

std::vector<Candidate> MarkerDetector::detect(const std::uint8_t* luma, int width, int height,
                                              std::ptrdiff_t stride) {
  if (width <= 0 || height <= 0) return {};
  const cv::Mat image(height, width, CV_8UC1, const_cast<std::uint8_t*>(luma),
                      static_cast<std::size_t>(stride));
  const cv::Rect base = lookedAt(width, height);
  if (base.empty()) return {};
  return detectArea(image(base), base.tl(), cv::Rect(0, 0, base.width, base.height), nullptr, width,
                    height);
}

std::vector<Candidate> MarkerDetector::detectArea(const cv::Mat& base, cv::Point base_origin,
                                                  const cv::Rect& area, int* regions_cut, int width,
                                                  int height) {
  std::vector<Candidate> out;
  const cv::Mat src = base(area);
  // Image coordinates of src's top-left pixel.
  const cv::Point origin = base_origin + area.tl();
  const double min_area = options_.minAreaFor(width, height);
  const double max_area = options_.maxAreaFor(width, height);
  const double pull_px = kCorePullPx * std::min(width, height) / 720.0;

  // excess = luma - local mean or global threshold (saturated at 0); foreground: excess > cut.
  excess_ = scratchImage(excess_buffer_, src.cols, src.rows);
  binary_ = scratchImage(bordered_, src.cols + 2, src.rows + 2)(cv::Rect(1, 1, src.cols, src.rows));
  double cut = 0.0;
  if (options_.threshold == ThresholdMode::kAdaptiveMean) {
    adaptiveMeanBinary(base, area, options_.block_size_px, options_.offset, column_sums_, prefix_,
                       binary_, excess_);
    cut = options_.offset;
  } else {
    cv::subtract(src, cv::Scalar(options_.global_threshold), excess_);
    cv::threshold(excess_, binary_, 0, 255, cv::THRESH_BINARY);
  }
  findRegions(src.cols, src.rows);

  for (std::size_t i = 0; i < contour_count_; ++i) {
    const std::vector<cv::Point>& contour = contours_[i];
    const cv::Rect box = cv::boundingRect(contour);
    // A region touching the area's edge may go on beyond it (unless that edge is the base's).
    if (regions_cut != nullptr &&
        ((box.x == 0 && area.x > 0) || (box.y == 0 && area.y > 0) ||
         (box.x + box.width == area.width && area.x + area.width < base.cols) ||
         (box.y + box.height == area.height && area.y + area.height < base.rows))) {
      ++*regions_cut;
      continue;
    }
    // A region holds at most its bounding box's pixels: most noise specks stop here.
    if (static_cast<double>(box.area()) < min_area) continue;
    mask_ = scratchImage(mask_buffer_, box.width, box.height);
    mask_.setTo(0);
    const cv::Point* points[] = {contour.data()};
    const int counts[] = {static_cast<int>(contour.size())};
    // As drawContours(FILLED) of one contour: the region with any holes filled.
    cv::fillPoly(mask_, points, counts, 1, cv::Scalar(255), cv::LINE_8, 0, -box.tl());

    std::int64_t count = 0;
    double sum_luma = 0.0;
    int peak = 0;
    double sum_w = 0.0;
    double sum_wx = 0.0;
    double sum_wy = 0.0;
    double sum_x = 0.0;
    double sum_y = 0.0;
    int max_x = box.x;
    for (int y = 0; y < box.height; ++y) {
      const std::uint8_t* m = mask_.ptr<std::uint8_t>(y);
      const std::uint8_t* l = src.ptr<std::uint8_t>(box.y + y) + box.x;
      const std::uint8_t* e = excess_.ptr<std::uint8_t>(box.y + y) + box.x;
      for (int x = 0; x < box.width; ++x) {
        if (m[x] == 0) continue;
        ++count;
        sum_luma += l[x];
        peak = std::max<int>(peak, l[x]);
        const double w = std::max(0.0, e[x] - cut);
        sum_w += w;
        // Image (not window) coordinates: a window gives the same sums as the full frame.
        sum_wx += w * (origin.x + box.x + x);
        sum_wy += w * (origin.y + box.y + y);
        sum_x += box.x + x;
        sum_y += box.y + y;
        max_x = std::max(max_x, box.x + x);
      }
    }
    const double area_px2 = static_cast<double>(count);
    if (count == 0 || area_px2 < min_area || (max_area > 0.0 && area_px2 > max_area)) continue;

    Candidate c;
    // The centre in image pixel indices (sums in image coordinates, so a window gives exactly
    // the full frame's values).
    if (options_.centre == CentreMethod::kThesis) {
      c.x = origin.x + max_x;
      c.y = origin.y + box.y + (box.height - 1) / 2.0;
    } else {
      if (sum_w > 0.0) {
        c.x = sum_wx / sum_w;
        c.y = sum_wy / sum_w;
      } else {
        c.x = origin.x + sum_x / count;
        c.y = origin.y + sum_y / count;
      }
      Candidate core;
      // A region whose full centre is pulled off its bright core (a tooth merged with the lower
      // lip's tape) is centred on the core.
      if (options_.centre == CentreMethod::kSaturatedCore &&
          coreCentreOf(src, mask_, box, origin, peak, c, pull_px, core)) {
        c.x = core.x;
        c.y = core.y;
      }
    }
    // From pixel indices to image coordinates (docs/formats.md: pixel centres at integer + 0.5).
    c.x += 0.5;
    c.y += 0.5;
    c.area_px2 = area_px2;
    // minAreaRect passes through the outer pixel centres; grow it by one pixel to cover them.
    const cv::RotatedRect rotated = cv::minAreaRect(contour);
    c.box_width = rotated.size.width + 1.0;
    c.box_height = rotated.size.height + 1.0;
    c.box_angle_deg = rotated.angle;
    c.mean_luma = sum_luma / count;
    c.peak_luma = peak;
    c.elongation = std::max(c.box_width, c.box_height) / std::min(c.box_width, c.box_height);
    out.push_back(c);
  }
  std::sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) {
    return a.y != b.y ? a.y < b.y : a.x < b.x;
  });
  return out;
}

}  // namespace ilme::markers
