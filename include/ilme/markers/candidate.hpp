// A candidate: one bright region found by the MarkerDetector in one frame (thesis §6). Candidates
// are what the detections CSV caches and what identification and tracking choose from.
#pragma once

#include <cstdint>
#include <vector>

namespace ilme::markers {

struct Candidate {
  double x = 0.0;  // centre in displayed-image pixels, origin top-left (sub-pixel; see detector)
  double y = 0.0;
  double area_px2 = 0.0;       // region area in pixels squared
  double box_width = 0.0;      // oriented bounding box (minAreaRect), pixels
  double box_height = 0.0;
  double box_angle_deg = 0.0;
  double mean_luma = 0.0;      // mean brightness inside the region, 0..255
  double peak_luma = 0.0;      // brightest pixel, 0..255
  double elongation = 1.0;     // long side / short side of the oriented box, >= 1
};

// All candidates of one video frame.
struct FrameCandidates {
  std::int64_t frame = 0;    // display-order index
  std::int64_t time_ms = 0;  // presentation time
  std::vector<Candidate> candidates;
};

}  // namespace ilme::markers
