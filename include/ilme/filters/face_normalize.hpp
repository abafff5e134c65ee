// FaceNormalizeFilter (thesis §9, "FaceNormalize"): marker tracks in image pixels become
// camera-independent face motion, 0 at the neutral expression and about 1 at the calibration's
// extreme expressions, which is what the rig's ControlSticks expect (inner ring 1.0).
//
// Input: a tracks clip (channels MARKER.x, MARKER.y, MARKER.area per marker, image pixels of the
// displayed image, origin top-left, y down; include/ilme/model/clip_csv.hpp). Per frame and marker
// M, with C the control marker:
//   1. d = P_M - P_C                       relative to the control marker (cancels camera shake)
//   2. r = d - n_M                         relative to the marker's neutral offset n_M = d at the
//                                          neutral expression (cancels camera placement)
//   3. out = (r.x / s_M, -r.y / s_M)       divided by the marker's calibration scale s_M (cancels
//                                          camera distance), image y flipped to +y up
// Output axes (the face frame): +x = image right = the actor's left (a camera facing the actor,
// not mirrored; the same as the head frame's +X), +y = up (toward the forehead). Units: the
// marker's own calibration scale, so 1.0 = as far as the marker went in the min / max expressions.
//
// The calibration scale s_M is the largest displacement from neutral in the calibration
// expressions, measured in the same control-relative frame: s_M = max(|r_min|, |r_max|).
// We use that *length* for both axes (FaceScale::length, the default), not a per-axis maximum:
// most markers move along one direction (the chin down, the mouth corners sideways), so a per-axis
// scale would divide the other axis by a near-zero number and blow its noise up; one length keeps
// the motion's direction and makes the output a 2D vector whose length is "how far toward the
// extreme", exactly what a ControlStick shows. FaceScale::per_axis is offered for rigs that want
// each axis to reach 1 on its own; each axis's scale is then floored at `min_axis_fraction` of the
// length scale.
//
// Two control markers (`control_markers` of size 2, C1 then C2) also cancel camera roll and
// distance wobble (the thesis's own suggestion): each frame's positions are first mapped by the 2D
// similarity (rotation + uniform scale about C1) that brings the frame's C1->C2 vector onto the
// neutral expression's C1->C2 vector, then steps 1 to 3 run with C = C1. The calibration scales
// are measured the same way.
//
// Values and states: area channels are kept unchanged (px^2); the control markers' own x, y
// become 0. A marker's x, y are real only when the marker and every control marker are real in
// that frame; otherwise they take the first unreal state found (the marker's, else a control's),
// their value still computed so lost spans stay continuous. Times and layout are unchanged.
#pragma once

#include <glm/vec2.hpp>
#include <map>
#include <string>
#include <vector>

#include "ilme/model/clip.hpp"
#include "ilme/model/status.hpp"

namespace ilme::filters {

enum class FaceScale {
  length,    // one scale per marker: its largest displacement length (default, see above)
  per_axis,  // x and y scaled separately by their largest displacement on that axis
};

// One marker's positions in the three calibration expressions, in image pixels of the displayed
// image (absolute, as a calibration stores them; not relative to the control marker).
struct MarkerExpressions {
  glm::dvec2 neutral_px{0.0};
  glm::dvec2 min_px{0.0};
  glm::dvec2 max_px{0.0};
};

struct FaceNormalizeOptions {
  // The control marker(s): one (thesis) or two (also cancels roll and distance wobble, see above);
  // default {"control"}, the thesis-12 layout's nose-bridge marker.
  std::vector<std::string> control_markers = {"control"};
  // Every marker of the tracks, control markers included, by marker id. The pipeline fills it from
  // the calibration file.
  std::map<std::string, MarkerExpressions> calibration;
  // How the calibration scale divides; default length (see above).
  FaceScale scale = FaceScale::length;
  // per_axis only: an axis's scale is at least this fraction of the length scale; default 0.25.
  // Lower lets a barely moving axis reach larger values (and more noise).
  double min_axis_fraction = 0.25;
  // A marker whose largest calibration displacement is below this is refused, px; default 2.0. It
  // means the min / max frames show no expression for that marker: pick other frames.
  double min_scale_px = 2.0;

  Status validate() const;
};

// The per-marker constants the filter derives from the options (exposed for the studio and tests).
struct MarkerNormalization {
  glm::dvec2 neutral_offset_px{0.0};  // n_M: neutral position relative to the control (image axes)
  glm::dvec2 scale_px{1.0};           // divisor per axis (equal in FaceScale::length)
};

class FaceNormalizeFilter : public IFilter {
 public:
  // Throws InputError (prefix "face normalize") if the options are invalid.
  explicit FaceNormalizeFilter(FaceNormalizeOptions options);

  // Throws InputError when the clip is not a tracks clip, lacks a control marker, or has a marker
  // the calibration does not have (say which and what to do).
  std::vector<Frame> run(const std::vector<Frame>& frames,
                         const ChannelLayout& layout) const override;
  std::string name() const override;

  // The constants of one marker (its id must be in the calibration).
  const MarkerNormalization& normalization(const std::string& marker) const {
    return normalization_.at(marker);
  }
  const FaceNormalizeOptions& options() const { return options_; }

 private:
  FaceNormalizeOptions options_;
  std::map<std::string, MarkerNormalization> normalization_;
};

}  // namespace ilme::filters
