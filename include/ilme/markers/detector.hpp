// MarkerDetector: the bright regions of one luma image, as marker candidates (thesis §6, [3.4.4]).
//
// Retro-reflective markers lit by the phone's light are the brightest spots of the image. The
// detector
//   1. binarises the luma image: by default with a local (adaptive) threshold, a pixel is
//      foreground when luma > mean of the block_size_px x block_size_px window around it + offset
//      (OpenCV's adaptiveThreshold, ADAPTIVE_THRESH_MEAN_C, with C = -offset and borders
//      replicated; computed in one pass with the exact mean, where OpenCV first rounds the mean
//      to an integer), which tolerates uneven lighting; or with one global threshold,
//      luma > global_threshold;
//   2. finds the outer contours of the foreground regions (findContours) and their oriented boxes
//      (minAreaRect);
//   3. drops regions smaller than the minimum area (25 px² at 720p in the thesis: glints in eyes
//      and glasses), scaled with the image so the same option works at 1080p;
//   4. measures each region: centre, area, oriented box, mean and peak luma, elongation.
//
// Coordinates are in the image given (the displayed, rotation-applied video frame), origin at the
// top-left corner, with pixel centres at integer + 0.5 (docs/formats.md): the top-left pixel's
// centre is (0.5, 0.5), so subtract 0.5 to index pixels (OpenCV's convention). The default centre
// is intensity weighted: sum(w * p) / sum(w) over the region's pixels p with
// w = luma(p) - threshold(p), so the faint rim counts little and the result is sub-pixel; a
// region whose bright core is pulled off by something dimmer merged into it (tape beside teeth)
// is centred on that core (CentreMethod). The
// thesis's position (the centre of the region's rightmost pixel column, and the middle of its
// rows) is an option.
//
// A detector keeps scratch buffers between calls (grown to the largest image seen, never shrunk,
// so windowed tracking's mix of small windows and full frames allocates nothing per call): use one
// per thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <vector>

#include "ilme/markers/candidate.hpp"
#include "ilme/media/video_source.hpp"
#include "ilme/model/status.hpp"

struct CvMemStorage;

namespace ilme::markers {

enum class ThresholdMode {
  kAdaptiveMean,  // luma > local mean + offset (thesis default)
  kGlobal,        // luma > global_threshold
};

enum class CentreMethod {
  kIntensityWeighted,  // sub-pixel, weight luma - threshold (default)
  kThesis,             // the thesis's: largest x of the region, middle of its rows
  kSaturatedCore,      // default: intensity weighted, but a region whose weighted centre lies
                       // more than 0.6 px (720p, scaled) off its core's is centred on the core,
                       // weight luma - floor. The core: the pixels above a dim flat level (a
                       // histogram window of 10 levels holding 12 % of the region and twice the
                       // window above it, 30 levels or more under the peak and at least 0.6 of
                       // it: a tooth merged with the tape beside it), the floor 8 levels over
                       // that window, when the core is 12 % of the region or more; else, in a
                       // region with a clipped plateau (at least 10 pixels and 10 % of it at
                       // luma >= 250), the pixels within 16 levels of the peak. Teeth merged
                       // with the lower lip's tape do not pull its centre, clipped or not, and a
                       // lone piece (a slope, a smear) keeps the full centre
};

// A rectangle of the image, pixels, origin top-left. Parts outside the image are ignored.
struct RegionOfInterest {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;
};

struct DetectorOptions {
  ThresholdMode threshold = ThresholdMode::kAdaptiveMean;
  int block_size_px = 41;      // adaptive: window side for the local mean, pixels, odd >= 3;
                               // default 41; keep it at least twice the largest marker's size
  double offset = 30.0;        // adaptive: how far above the local mean a marker pixel is, luma
                               // 0..255; default 30; lower finds dim markers, raises noise
  int global_threshold = 200;  // global: foreground when luma > this, 0..254; default 200
  double min_area_px2 = 25.0;  // smallest region kept, pixels² at 720p (the thesis's 25), scaled
                               // by (shorter image side / 720)²; raise if glints get through
  double max_area_px2 = 0.0;   // largest region kept, pixels² at 720p, scaled the same way;
                               // 0 = no limit; set it to reject lamps and windows
  bool scale_area_with_resolution = true;  // false: the areas are absolute pixels²
  CentreMethod centre = CentreMethod::kSaturatedCore;
  std::optional<RegionOfInterest> roi;  // only look inside this (lights behind the actor)

  Status validate() const;
  // The area limits in pixels² for an image of this size (after scaling).
  double minAreaFor(int width, int height) const;
  double maxAreaFor(int width, int height) const;
};

// The binary image the detector finds regions in (255 = foreground), for the whole image (the ROI
// is not applied): what the calibration view shows while the user tunes the threshold.
cv::Mat thresholdImage(const cv::Mat& luma, const DetectorOptions& options);

class MarkerDetector {
 public:
  // Throws InputError when the options do not validate.
  explicit MarkerDetector(DetectorOptions options = {});

  const DetectorOptions& options() const { return options_; }

  // Candidates of one 8-bit luma image, ordered by y then x (see the header comment).
  std::vector<Candidate> detect(const std::uint8_t* luma, int width, int height,
                                std::ptrdiff_t stride);
  std::vector<Candidate> detect(const cv::Mat& luma);  // CV_8UC1
  std::vector<Candidate> detect(const media::VideoFrame& frame);
  // The regions lying wholly inside `window` (intersected with options().roi when that is set),
  // exactly as a pass over the whole frame finds them: the threshold's local means are taken
  // over the pixels around the window, and a region touching the window's edge (other than the
  // image's or the ROI's) is left out, as it may go on beyond it; `regions_cut`, when given, is
  // increased by the number left out. Windowed tracking (calibrate_video.hpp) looks only at
  // windows around the markers.
  std::vector<Candidate> detectIn(const media::VideoFrame& frame, const RegionOfInterest& window,
                                  int* regions_cut = nullptr);

 private:
  // OpenCV's contour storage, kept between calls; a copied detector gets its own.
  struct ContourStorage {
    struct Release {
      void operator()(CvMemStorage* storage) const;
    };
    std::unique_ptr<CvMemStorage, Release> storage;
    ContourStorage();
    ContourStorage(const ContourStorage&) : ContourStorage() {}
    ContourStorage& operator=(const ContourStorage&) { return *this; }
    ContourStorage(ContourStorage&&) noexcept = default;
    ContourStorage& operator=(ContourStorage&&) noexcept = default;
  };
  void findRegions(int width, int height);
  // The part of a width x height image a pass looks at (the ROI, or all of it).
  cv::Rect lookedAt(int width, int height) const;
  // The candidates of `area` (in `base`'s coordinates) of `base`, the image part a full pass
  // thresholds (its top-left at base_origin in the width x height image); with regions_cut,
  // regions touching area's edge inside base are left out and counted there.
  std::vector<Candidate> detectArea(const cv::Mat& base, cv::Point base_origin,
                                    const cv::Rect& area, int* regions_cut, int width, int height);

  DetectorOptions options_;
  std::vector<std::uint32_t> column_sums_;  // adaptive threshold: running window column sums
  std::vector<std::uint32_t> prefix_;
  // The binary image (255 = foreground) inside a one-pixel zero border, as OpenCV's contour
  // scanner needs it (cv::findContours would copy the image into a fresh bordered one per call).
  std::vector<std::uint8_t> bordered_;
  std::vector<std::uint8_t> excess_buffer_;  // backs excess_
  std::vector<std::uint8_t> mask_buffer_;    // backs mask_
  cv::Mat excess_;  // luma - local mean (or - global threshold), saturated at 0
  cv::Mat binary_;  // the interior of bordered_
  cv::Mat mask_;
  ContourStorage contour_storage_;
  std::vector<std::vector<cv::Point>> contours_;
  std::size_t contour_count_ = 0;  // contours_[0 .. contour_count_) are this call's
};

}  // namespace ilme::markers
