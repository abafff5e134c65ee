// Marker identification: which candidate point is which marker of the layout (thesis §5).
//
// Two procedures:
//  - `IdentifyMethod::similarity` (default): fits a similarity transform (scale, any rotation,
//    optional mirroring, translation) between a reference point set and the candidates, and
//    assigns markers to candidates optimally (minCostAssignment) under that fit. It works for any
//    layout and any orientation of the face in the image, tolerates missing markers and extra
//    bright regions (teeth, glints), and says which markers it could not find. The reference is
//    either the layout's nominal neutral positions (face units; first calibration expression) or
//    a calibration's measured neutral (pixels; later expressions and re-identification).
//  - `IdentifyMethod::thesis`: the thesis's procedure generalized to any layout: the control
//    marker is the point nearest the mean (generalized: nearest where the layout puts the
//    control marker relative to the mean, which is the same for a centred control marker); the
//    points are split into upper and lower face at the midpoint of their extent along the face's
//    "up"; upper markers are ordered by the angle (3.1) of P - C, lower markers by distance from C
//    (nearest = first, farthest = last) and the rest by their coordinate across the face. The
//    layout's own nominal positions, ordered the same way, say which marker each rank is. It needs
//    exactly one point per marker and the face's orientation (from calibration, or upright).
//
// Mirroring: a layout that is left-right symmetric looks the same mirrored, so geometry alone
// cannot tell a mirrored image (a front camera's selfie view) from a normal one. `mirror` says
// which to assume; `automatic` picks mirroring only when it fits clearly better (asymmetric
// layouts). Once calibration has identified the neutral expression, its pixel positions carry the
// orientation and mirroring for everything after.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "ilme/markers/candidate.hpp"
#include "ilme/markers/geometry.hpp"
#include "ilme/markers/layout.hpp"
#include "ilme/model/status.hpp"

namespace ilme::markers {

enum class IdentifyMethod { similarity, thesis };
enum class MirrorMode { no, yes, automatic };

struct IdentifyOptions {
  IdentifyMethod method = IdentifyMethod::similarity;
  // Whether the image may be mirrored (default no: the camera sees the actor as another person
  // would). Use `yes` for a front camera's mirrored preview; `automatic` only for asymmetric
  // layouts.
  MirrorMode mirror = MirrorMode::no;
  // A marker farther than this from its fitted position counts as not found, as a fraction of
  // the reference's size (RMS distance of its points from their centre). Default 0.35; raise it
  // for expressions far from the reference (calibration's min and max use 0.9).
  double outlier_fraction = 0.35;
  // Largest rotation of the fit away from the reference, degrees (default 180 = any). Use ~30
  // when the reference is a calibration of the same camera.
  double max_rotation_deg = 180.0;
  // Allowed scale of the fit (image units per reference unit). Defaults allow a face from 20 px
  // to 20,000 px tall when the reference is in face units; use ~0.7..1.4 against a calibration.
  double min_scale = 20.0;
  double max_scale = 20000.0;
  // Thesis method only: the image direction of the face's "up" and its mirroring. Identity =
  // upright, not mirrored. Calibration stores the one it learned.
  Similarity2d image_from_face;

  Status validate() const;
};

// Identification against the actor's own neutral expression (a calibration of the same camera):
// the face may have turned a little (25 degrees) and moved nearer or farther (0.75..1.33x), never
// mirrored. `expression`: calibration's minimum and maximum, and the studio's overlay of them (a
// marker may be far from neutral: outliers up to 0.9 of the face's size); `refind`: the tracker
// finding the face again after losing most markers (0.6).
enum class AgainstNeutral { expression, refind };
IdentifyOptions identifyAgainstNeutral(AgainstNeutral purpose);

struct Identification {
  // Per layout marker (layout order), the index of its candidate, or nullopt when not found.
  std::vector<std::optional<std::size_t>> candidate_of_marker;
  // Candidates that are no marker (teeth, glints), by index.
  std::vector<std::size_t> extra_candidates;
  // The fitted transform from reference units to image pixels (similarity method), or the
  // orientation used (thesis method).
  Similarity2d image_from_reference;
  // RMS distance between found markers and their fitted positions, in reference units.
  double rms_residual = 0.0;
  // Why identification failed, if it did (thesis method: wrong count, regions do not split).
  std::string problem;

  std::size_t foundCount() const;
  bool complete() const { return foundCount() == candidate_of_marker.size() && problem.empty(); }
  std::vector<std::size_t> missingMarkers() const;
};

// Identifies `points` against `reference` (one point per marker, layout order). `layout` is
// needed by the thesis method (regions, control marker); the similarity method uses only the
// reference points. Throws InputError for invalid options.
Identification identifyPoints(const MarkerLayout& layout, const std::vector<Point2d>& reference,
                              const std::vector<Point2d>& points, const IdentifyOptions& options);

// The layout's nominal neutral positions (face units) as reference points.
std::vector<Point2d> nominalPositions(const MarkerLayout& layout);
// The candidates' centres.
std::vector<Point2d> centres(const std::vector<Candidate>& candidates);

// Shorthand: identify candidates against the layout's nominal positions.
Identification identifyCandidates(const MarkerLayout& layout,
                                  const std::vector<Candidate>& candidates,
                                  const IdentifyOptions& options = {});

}  // namespace ilme::markers
