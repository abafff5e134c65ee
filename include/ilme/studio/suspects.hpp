// Suspects: stretches of the tracks worth a second look (issue 14, "Finding the errors").
//
// A tracker can be confidently wrong (the lower lip on a tooth), so the review list gathers, per
// marker, the spans a person should check: lost and filled-in spans (the tracker says so), a
// jump the other markers do not share (a frame-to-frame move much larger than theirs and than
// each of its two nearest neighbours' moves, so markers riding on the jaw together are no
// jump; up to the jump back), and a marker whose distances to both its nearest anatomical
// neighbours leave the range the calibration's three expressions showed; the tracker's own doubt
// (its per marker-frame confidence under `low_confidence`); a second candidate blob as likely as
// the one the marker took (from the candidates the tracking pass kept); and two markers exchanging
// places (a swap).
#pragma once

#include <QString>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ilme/markers/calibration.hpp"
#include "ilme/markers/candidate.hpp"
#include "ilme/model/clip.hpp"

namespace ilme::studio {

enum class SuspectReason { lost, filled, jump, neighbours, low_confidence, close_second, swap };

struct SuspectSpan {
  std::size_t marker = 0;  // layout index (the tracks' marker order)
  std::size_t first_frame = 0;
  std::size_t last_frame = 0;  // inclusive
  std::int64_t start_ms = 0;   // the first frame's time
  std::int64_t end_ms = 0;     // the last frame's time
  SuspectReason reason = SuspectReason::lost;
};

struct SuspectOptions {
  // A move between two frames this much larger than the median move of the other markers, px;
  // default 6; lower finds smaller slips and more false alarms.
  double jump_px = 6.0;
  // The jump back that ends a wrong run is looked for this many frames at most; default 30.
  std::size_t max_jump_run = 30;
  // Neighbour distances may leave the calibration's min..max by this fraction and these pixels
  // (head motion and distance to the camera change them too); defaults 0.25 and 3.
  double neighbour_margin = 0.25;
  double neighbour_margin_px = 3.0;
  // A found marker whose confidence (Frame::confidence) is under this is suspect; default 0.5
  // (the tracker reports a marker under 0.25 lost); 0 = off.
  double low_confidence = 0.5;
  // Close second: a blob no marker took, with an area within this factor of the taken one's,
  // no farther from the marker's previous place than the taken one plus close_second_px (and
  // within 4 x close_second_px of the taken blob); defaults 2 and 3 px (at 720p, scaled with
  // the height). 0 px = off.
  double close_second_area = 2.0;
  double close_second_px = 3.0;
  // Swap: both markers move more than jump_px and each lands within this share of its move from
  // where the other was; default 0.35.
  double swap_share = 0.35;
};

// The suspects of `tracks` (M.x, M.y, M.area per marker), sorted by start, then marker. Without
// a calibration (null) there are no neighbour suspects.
// With `candidates` (frame i's at [i], as the tracking pass kept them), close seconds too.
std::vector<SuspectSpan> findSuspects(
    const Clip& tracks, const markers::Calibration* calibration, const SuspectOptions& options = {},
    const std::vector<markers::FrameCandidates>* candidates = nullptr);

// The candidate marker `marker` sits on in `frame` of the tracks (its position within 1e-6 px),
// or -1 when it is not found there or on none of them.
int takenCandidate(const Clip& tracks, std::size_t frame, std::size_t marker,
                   const std::vector<markers::Candidate>& candidates);

// How each candidate fits a marker (the Track pane's hover): the distance from the marker's
// place on the previous frame, the area over the marker's neutral area, the thesis weight (3.2)
// against the calibration (lower is better) and its rank among the frame's candidates (1 = the
// lowest weight).
struct CandidateScore {
  double distance_px = 0.0;
  double area_ratio = 0.0;
  double weight = 0.0;
  std::size_t rank = 0;
};
std::vector<CandidateScore> scoreCandidates(const markers::Calibration& calibration,
                                            std::size_t marker, markers::Point2d previous,
                                            const std::vector<markers::Candidate>& candidates);

// "lost", "filled in", "a jump the others do not share", "too far from or near its neighbours",
// "low tracking confidence", "another blob as likely", "swapped with another marker".
QString describeSuspect(SuspectReason reason);

}  // namespace ilme::studio
