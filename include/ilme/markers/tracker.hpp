// Tracker: follows every marker of a calibration through a video's candidates (thesis §7), so
// each marker keeps its name frame after frame.
//
// Per frame, for every marker M and candidate P:
//  - the thesis weight (3.2), `thesisWeight`:
//        calibDistSq = min(distSq(seg(min_M, neutral_M), P), distSq(seg(neutral_M, max_M), P))
//        w = (2 * calibDistSq + distSq(M_prev, P)) * |M_area_neutral - P_area|
//  - the maximum move: P farther than `max_move_px_at_720p` (75 px at 720p, scaled with the
//    video's height) from M's previous position is not considered.
//
// Two assignment methods:
//  - `thesis`: the thesis's loop: each marker takes its lowest-weight candidate; when two markers
//    take the same one, the one whose previous position is closer keeps it (final) and the other
//    looks again; then the frame's result is identified again (thesis §5) and reordered if the
//    identification disagrees.
//  - `optimal` (default): better than the thesis in four ways:
//    1. prediction: each marker is expected at its previous position plus (damped) its last
//       velocity; a lost marker is expected where it was, moved with the face;
//    2. plausibility: a candidate cannot take a marker's identity when its area is far from the
//       areas calibration measured for that marker, it is much dimmer than that marker was, it
//       is far more elongated, or it lies far outside the marker's calibration envelope (the
//       segments min-neutral-max, moved with the face as the control marker(s) move). Teeth,
//       glints and eyebrow markers blooming under poor light fail these tests;
//    3. one assignment for all markers at once (minCostAssignment), minimising the sum of a cost
//       built from the prediction distance, the calibration distance of (3.2) and the log area
//       ratio, where each marker may also be "lost" at a fixed cost;
//    4. recovery: a lost marker's search radius grows with the frames it has been lost, bounded by
//       its calibration envelope, so it is found again when it reappears; it never takes a
//       candidate that a tracked marker's prediction explains (within two move sigmas).
//    A final swap check re-identifies the result: two found markers whose candidates fit each
//    other's calibration envelopes far better are swapped (counted as swaps resolved).
//    Then what tells tape from teeth (issue 11):
//    5. the teeth's signature: a candidate with a neighbour of similar area beside it along the
//       face's across axis (closer than `teeth_row_face`, and never closer than 0.6 x the
//       layout's own smallest such spacing) is a tooth in a row and takes no marker's identity;
//    6. articulation: the markers that ride on the jaw (calibration moves them down the face by
//       more than 0.1 face units from neutral to max, e.g. lower lip and chin) keep their offset
//       from the jaw's anchor (the rider farthest from the control marker, the chin): a follower
//       is taken only within `articulation_sigma_face` of anchor + its last offset, and that
//       offset stays within the calibration's offsets; anything else leaves it lost;
//    7. confidence (0..1) per marker and frame, from the candidate's cost against lost_cost, the
//       margin to the next best candidate, and the articulation residual; a found marker under
//       `min_confidence` is reported lost rather than found on a doubtful region.
// A lost marker keeps its previous position and is flagged `lost`; gap filling (gap_fill.hpp) is
// a separate step.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ilme/markers/calibration.hpp"
#include "ilme/markers/candidate.hpp"
#include "ilme/model/clip.hpp"
#include "ilme/model/progress.hpp"

namespace ilme::markers {

enum class AssignmentMethod { thesis, optimal };

struct TrackerOptions {
  AssignmentMethod method = AssignmentMethod::optimal;
  // Largest move of a marker between frames, pixels at 720p (scaled by height / 720). Default 75
  // (thesis). Raise for very fast motion at low frame rates.
  double max_move_px_at_720p = 75.0;

  // --- optimal method only ---
  // Prediction from recent motion: the share of the last frame's velocity added to the previous
  // position. Default 0.8; 0 = no prediction (the thesis's previous position).
  double velocity_gain = 0.8;
  // Cost scales, in face units (1 = control-to-chin distance at neutral). Smaller = stricter.
  double move_sigma_face = 0.04;      // prediction error that costs 1. Default 0.04
  double envelope_sigma_face = 0.04;  // distance from the calibration segments that costs 1/2
  double area_sigma_log = 0.6;        // |ln(area / expected area)| that costs 1. Default 0.6
  // Cost of declaring a marker lost (vs taking a poor candidate). Default 30; lower it to prefer
  // `lost` over doubtful identities.
  double lost_cost = 30.0;
  // Plausibility (a candidate failing one can never take the marker's identity):
  // candidate area over the marker's largest calibrated area; default 3. Blooming brows, teeth.
  double max_area_ratio = 3.0;
  // candidate area under the marker's smallest calibrated area; default 0.15 (lips shrink a lot).
  double min_area_ratio = 0.15;
  // candidate mean brightness under this share of the marker's calibrated mean brightness;
  // default 0.75 (teeth and skin glints are dimmer than retro-reflective tape). 0 = off.
  double min_luma_ratio = 0.75;
  // candidate peak brightness under this share of the marker's calibrated peak; default 0.8
  // (tape saturates; teeth and skin do not). 0 = off.
  double min_peak_ratio = 0.8;
  // candidate elongation (long / short side) over max(this, 1.5 x calibrated); default 3.
  double max_elongation = 3.0;
  // distance beyond the marker's calibration segments (moved with the face), face units; default
  // 0.2. Raise for actors who exceed their calibration expressions.
  double envelope_margin_face = 0.2;
  // A lost marker's search radius grows by this many max moves per lost frame; default 0.5.
  double lost_growth = 0.5;
  // Re-identification: swap two found markers when that lowers their calibration distance by
  // more than this much, face units squared. Default 0.01.
  double swap_gain_face_sq = 0.01;
  // Teeth signature: largest gap between two blobs of a row, face units; default 0.075; 0 = off.
  double teeth_row_face = 0.075;
  // Articulation: a jaw follower's largest distance from anchor + offset, face units; default
  // 0.022 (8 px at 720p with a 360 px face: teeth sit 10..25 px above the lower-lip tape);
  // 0 = off.
  double articulation_face = 0.022;
  // A found marker whose confidence is under this is reported lost; default 0.25; 0 = off.
  double min_confidence = 0.25;
  // A candidate over 1.8x the tape's area alone (neutral, min) and under 0.88x its brightness is
  // tape merged with something dimmer (a tooth): its fit is multiplied by this; default 0.6
  // (the detector centres saturated tape on its core, so the centre holds; the confidence
  // says less sure); 1 = off. A region cut by the image's edge: fit x 0.2 (lost).
  double merged_doubt = 0.6;
  // trackFrames / trackVideo: track the clip a second time, backward from its last frame, and
  // combine the two passes (combineDirections). Default true; false = the forward pass alone.
  bool both_directions = true;

  Status validate() const;
  // The tuning settings above by their field name ("max_area_ratio", ...), for `ilme track
  // --tune NAME=VALUE` and a project's "tracking" object. Unknown name: invalid, listing the
  // names. The value is checked by validate().
  Status set(const std::string& name, double value);
  std::optional<double> get(const std::string& name) const;  // nullopt: no such setting
  static std::vector<std::string> tunableNames();
};

// The weight (3.2) of candidate P (`p`, `p_area_px2`) for marker M. Lower is better.
double thesisWeight(Point2d m_min, Point2d m_neutral, Point2d m_max, double m_area_neutral_px2,
                    Point2d m_prev, Point2d p, double p_area_px2);

struct MarkerTrackCounts {
  std::string id;
  std::int64_t found = 0;
  std::int64_t lost = 0;
  std::int64_t interpolated = 0;  // filled in by gap filling (0 until then)
  std::int64_t reacquired = 0;    // times found again after being lost
};

struct TrackSummary {
  std::int64_t frames = 0;
  std::vector<MarkerTrackCounts> markers;
  std::int64_t swaps_resolved =
      0;  // duplicates resolved (thesis) / swaps fixed by re-identification
  // Candidates near a marker's prediction that could not take it, by the first test failed.
  std::int64_t rejected_area = 0;
  std::int64_t rejected_brightness = 0;
  std::int64_t rejected_shape = 0;
  std::int64_t rejected_envelope = 0;
  std::int64_t rejected_teeth = 0;         // candidates in a row of teeth (signature)
  std::int64_t rejected_articulation = 0;  // jaw followers away from anchor + offset
  std::int64_t rejected_confidence = 0;    // found markers reported lost for low confidence
  std::int64_t unassigned_candidates = 0;  // candidates that no marker took (teeth, glints, ...)
  // Both directions (combineDirections): marker-frames where the passes took different regions
  // (reported lost), and where only the backward pass found the marker (reported found).
  std::int64_t directions_disagreed = 0;
  std::int64_t found_backward = 0;

  std::int64_t found() const;
  std::int64_t lost() const;
  std::int64_t interpolated() const;
  // "3000 frames, 35982 found, 18 lost (0.05 %), 18 interpolated, 2 swaps resolved, rejected:
  //  area 310, brightness 1200, shape 40, envelope 5"
  std::string brief() const;
  // One line per marker: "lip_lower  found 2990  lost 10  interpolated 10  reacquired 2".
  std::string perMarker() const;
};

// One frame's result, layout order.
struct MarkerObservation {
  double x = 0.0;
  double y = 0.0;
  double area_px2 = 0.0;
  bool found = false;
  std::int32_t candidate = -1;  // index into the frame's candidates when found
  double confidence = 0.0;      // 0..1; 0 when lost
};

// Which candidates look like teeth: rows of similar blobs across the face. `across` is the
// face's across axis in the image (unit vector), `max_gap_px` the largest gap within a row.
std::vector<char> toothLike(const std::vector<Candidate>& candidates, Point2d across,
                            double max_gap_px);

class Tracker {
 public:
  // Throws InputError for invalid options or calibration.
  Tracker(Calibration calibration, TrackerOptions options = {});

  // Tracks one frame; frames must come in time order.
  const std::vector<MarkerObservation>& update(const FrameCandidates& frame);
  void reset();
  // Restarts from known positions (a re-track from a correction, corrections.hpp): marker i's
  // state becomes observations[i] (a found one at its position, a lost one searched for around
  // it), with no velocity. Frames may then come in either time direction.
  void restartFrom(const std::vector<MarkerObservation>& observations);
  // Sets one marker of the current frame to where the animator says it is (found) or to not
  // visible, as if the tracker had decided so; the next update goes on from there.
  void place(std::size_t marker, const MarkerObservation& observation);
  // Where the next update() can take marker i's candidate from, image pixels (x0, y0) to
  // (x1, y1) (windowed detection, calibrate_video.hpp): a found marker's prediction +- the max
  // move; a lost one's search area around where the face puts it, bounded by its calibration
  // envelope (moved with the face) and the envelope margin. `refind` is true when the next
  // update identifies the whole frame again (the start, or most markers lost): then any
  // candidate may matter.
  struct SearchBox {
    double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
  };
  SearchBox searchBox(std::size_t marker) const;
  bool refindsNext() const;
  const std::vector<MarkerObservation>& current() const { return current_; }
  const TrackSummary& summary() const { return summary_; }
  const Calibration& calibration() const { return calibration_; }
  const TrackerOptions& options() const { return options_; }

 private:
  struct MarkerState {
    Point2d position;       // last known
    Point2d velocity;       // px per frame, 0 unless found in the last two frames
    Point2d face_relative;  // position mapped back to the neutral face (for lost markers)
    double area_px2 = 0.0;
    bool found = false;
    std::int64_t frames_lost = 0;
    Point2d anchor_offset;  // jaw followers: position - anchor's position (image px)
    bool offset_known = false;
  };
  void initialise();
  void updateOptimal(const FrameCandidates& frame);
  void updateThesis(const FrameCandidates& frame);
  void updateFaceMotion();
  void commit(const FrameCandidates& frame, const std::vector<std::int32_t>& choice,
              const std::vector<double>& confidence);

  Calibration calibration_;
  TrackerOptions options_;
  double max_move_px_ = 75.0;
  double face_px_ = 1.0;
  std::vector<MarkerState> state_;
  std::vector<MarkerObservation> current_;
  std::vector<std::size_t> controls_;
  Similarity2d face_motion_;  // neutral image position -> current image position
  bool started_ = false;
  TrackSummary summary_;
  // Per marker, precomputed from calibration.
  struct Envelope {
    Point2d min, neutral, max;
    double area_min = 0, area_max = 0, area_neutral = 0;
    double luma = 0, peak = 0, elongation = 1;
    double area_at_min = 0, area_at_max = 0;
    double clean_area = 0, clean_luma = 0;  // the tape alone (neutral, min)
  };
  std::vector<Envelope> envelope_;
  std::vector<double> cost_;
  // Teeth and articulation (see the header comment).
  Point2d across_{1.0, 0.0};  // the face's across axis in the image at calibration
  double teeth_gap_px_ = 0.0;
  std::int64_t anchor_ = -1;  // the jaw's anchor marker, -1 = none
  std::vector<std::size_t> followers_;
  // Per marker: calibrated offsets from the anchor (neutral, min, max), image px.
  std::vector<std::array<Point2d, 3>> anchor_offsets_;
};

// Combines a forward pass and a backward pass over the same frames (each `observations[f]` in
// layout order, candidates indexing frames[f]) into one, per marker and frame:
//  - found by both on the same region (or regions within 1.5 px): found, the higher confidence;
//  - found by both on different regions: lost (one of them followed something else; a wrong
//    identity is worse than a gap), counted in directions_disagreed;
//  - found by one pass only: found as that pass says (a backward find only when no other marker
//    took its region in this frame), counted in found_backward when it was the backward pass.
// `summary` gets the counts, and its per-marker found / lost counts are recomputed.
std::vector<std::vector<MarkerObservation>> combineDirections(
    const std::vector<FrameCandidates>& frames,
    const std::vector<std::vector<MarkerObservation>>& forward,
    const std::vector<std::vector<MarkerObservation>>& backward, TrackSummary& summary);

// One frame of the tracks clip from one observation per layout marker: M.x, M.y, M.area, observed
// when found, lost otherwise (holding the previous position), and each marker's confidence.
Frame tracksFrame(std::int64_t time_ms, const std::vector<MarkerObservation>& observations);

// Tracks every frame and returns the tracks clip (channels M.x, M.y, M.area per layout marker;
// found = ValueState::observed, lost = ValueState::lost holding the previous position; each
// frame's `confidence` holds one value per marker). With options.both_directions (optimal
// method), the clip is tracked forward and backward and the passes combined (combineDirections).
// Reports progress as "track" and honours cancel.
Clip trackFrames(const Calibration& calibration, const std::vector<FrameCandidates>& frames,
                 const TrackerOptions& options, const Progress& progress,
                 TrackSummary* summary = nullptr);

}  // namespace ilme::markers
