// Calibration (thesis §4): three expressions of the actor (neutral, minimum, maximum), each with
// every marker's position and area, plus the threshold parameters, the layout and the video's
// size and rotation. The tracker's weight (3.2) uses the segments min-neutral and neutral-max of
// each marker; the plausibility checks use the areas and brightness measured here.
//
// The calibration file (JSON, docs/formats.md "Calibration file"): format "ilme-calibration",
// version 1. Written atomically; the reader refuses with the file name and what to do: another
// format or version, a marker count that differs from the embedded layout, a layout mismatch
// (against the layout the user asked for), a video of another size.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ilme/markers/candidate.hpp"
#include "ilme/markers/geometry.hpp"
#include "ilme/markers/identify.hpp"
#include "ilme/markers/layout.hpp"

namespace ilme::markers {

enum class Expression { neutral = 0, min = 1, max = 2 };
inline constexpr std::array<Expression, 3> kExpressions = {Expression::neutral, Expression::min,
                                                           Expression::max};
// "neutral", "min", "max" (the file's and the command line's words).
std::string_view toString(Expression expression);

// One marker in one calibration expression.
struct CalibratedMarker {
  double x = 0.0;  // displayed-image pixels, origin top-left
  double y = 0.0;
  double area_px2 = 0.0;
  double mean_luma = 0.0;   // 0..255; 0 when unknown (given by hand without a region)
  double peak_luma = 0.0;   // brightest pixel 0..255; 0 when unknown
  double elongation = 1.0;  // >= 1
  bool by_hand = false;     // the position was given by the user, not detected
  Point2d position() const { return {x, y}; }
};

struct ExpressionCalibration {
  std::int64_t time_ms = 0;               // the frame's presentation time
  std::vector<CalibratedMarker> markers;  // layout order
};

struct Calibration {
  MarkerLayout layout;
  // The detector's threshold parameters by name (block_size, offset, min_area_px2, ...), stored
  // so `ilme track` detects the same way calibration did.
  std::map<std::string, double> threshold_parameters;
  int video_width = 0;  // displayed size, pixels
  int video_height = 0;
  int video_rotation_deg = 0;  // the display rotation the video carries (0, 90, 180, 270)
  std::string video_file;      // informational: the file calibrated on
  // Learned from the neutral expression: face units (layout) -> image pixels. Its rotation is the
  // face's "up" in the image, `mirrored` whether the image shows the actor mirrored.
  Similarity2d image_from_face;
  std::array<ExpressionCalibration, 3> expressions;  // indexed by Expression

  const ExpressionCalibration& at(Expression e) const {
    return expressions[static_cast<std::size_t>(e)];
  }
  ExpressionCalibration& at(Expression e) { return expressions[static_cast<std::size_t>(e)]; }
  const CalibratedMarker& marker(Expression e, std::size_t index) const {
    return at(e).markers[index];
  }
  std::vector<Point2d> positions(Expression e) const;
  // The face's size in pixels: image_from_face's scale (control-to-chin distance at neutral).
  double faceScalePx() const { return image_from_face.scale(); }

  // Marker counts match the layout, sizes positive, positions finite.
  Status validate() const;
};

// Writes the calibration file atomically.
void writeCalibration(const Calibration& calibration, const std::filesystem::path& path);
// Reads and validates it; throws InputError naming the file and what is wrong.
Calibration readCalibration(const std::filesystem::path& path);
std::string calibrationToJson(const Calibration& calibration);
Calibration parseCalibration(const std::string& json, const std::string& source);

// Throws InputError unless the calibration was made on a video of this displayed size.
void checkVideoSize(const Calibration& calibration, int width, int height,
                    const std::string& calibration_source, const std::string& video_source);
// Throws InputError unless the calibration's layout has the same name and marker ids.
void checkLayout(const Calibration& calibration, const MarkerLayout& layout,
                 const std::string& calibration_source);

// Marker positions given by hand (the studio's double-click, or `--markers FILE.json`): per
// expression, marker id -> position (and optionally area).
struct HandMarker {
  double x = 0.0;
  double y = 0.0;
  std::optional<double> area_px2;
};
using HandMarkers = std::map<Expression, std::map<std::string, HandMarker>>;
// {"neutral": {"lip_lower": [x, y] or [x, y, area], ...}, "max": {...}} ; `format` optional.
HandMarkers readHandMarkers(const std::filesystem::path& path, const MarkerLayout& layout);
HandMarkers parseHandMarkers(const std::string& json, const std::string& source,
                             const MarkerLayout& layout);

struct CalibrateOptions {
  IdentifyOptions identify;  // for the neutral expression (against the layout's nominal shape)
  // A hand-given marker takes the area (and brightness) of a detected region whose centre is
  // within this distance, pixels at 720p (scaled with the height). Default 12.
  double hand_snap_px_at_720p = 12.0;
  // Regions whose peak brightness is under this share of the markers' typical peak are not
  // markers (teeth, skin glints: retro-reflective tape saturates, they do not). Default 0.8;
  // 0 = off. In the neutral frame the typical peak is the median of all regions, later the
  // median of the neutral markers.
  double min_peak_ratio = 0.8;
  Status validate() const;
};

// The frames chosen for the three expressions, with their candidates.
struct ExpressionFrame {
  std::int64_t time_ms = 0;
  std::vector<Candidate> candidates;
};

struct CalibrationInput {
  MarkerLayout layout;
  int video_width = 0;
  int video_height = 0;
  int video_rotation_deg = 0;
  std::string video_file;
  std::map<std::string, double> threshold_parameters;
  std::array<ExpressionFrame, 3> frames;  // indexed by Expression
  HandMarkers hand;
};

// Identifies the markers in each expression (neutral against the layout's nominal shape, min and
// max against the neutral just measured) and builds the calibration. Throws InputError when an
// expression does not show exactly the layout's markers, saying how many bright regions it shows,
// where, which markers are missing, and what to do (pick another frame, tune the threshold, or
// give the marker by hand).
Calibration calibrate(const CalibrationInput& input, const CalibrateOptions& options = {});

}  // namespace ilme::markers

namespace ilme::markers {

// Throws InputError naming the option (`--neutral`, ...) when an expression time lies beyond the
// video's end (or is negative): the command checks this before seeking.
void checkExpressionTimes(const std::array<std::int64_t, 3>& times_ms, std::int64_t duration_ms,
                          const std::string& video_source);

}  // namespace ilme::markers
