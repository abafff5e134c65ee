// Suspects: stretches of the tracks worth a second look (issue 14, "Finding the errors").
//
// A tracker can be confidently wrong (the lower lip on a tooth), so the review list gathers, per
// marker, the spans a person should check: lost and filled-in spans (the tracker says so), a
// jump the other markers do not share (a frame-to-frame move much larger than theirs, up to the
// jump back), and a marker whose distances to both its nearest anatomical neighbours leave the
// range the calibration's three expressions showed. The tracks carry no per marker-frame
// confidence yet; when they do, it belongs here as one more reason.
#pragma once

#include <QString>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ilme/markers/calibration.hpp"
#include "ilme/model/clip.hpp"

namespace ilme::studio {

enum class SuspectReason { lost, filled, jump, neighbours };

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
};

// The suspects of `tracks` (M.x, M.y, M.area per marker), sorted by start, then marker. Without
// a calibration (null) there are no neighbour suspects.
std::vector<SuspectSpan> findSuspects(const Clip& tracks, const markers::Calibration* calibration,
                                      const SuspectOptions& options = {});

// "lost", "filled in", "a jump the others do not share", "too far from or near its neighbours".
QString describeSuspect(SuspectReason reason);

}  // namespace ilme::studio
