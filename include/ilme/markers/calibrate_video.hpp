// Calibration and tracking straight from a video file: the work behind `ilme calibrate` and
// `ilme track` (and the studio's calibration pane).
//
// calibrateVideo takes the frames shown at the three expression times (VideoSource::frameAt),
// detects their bright regions (MarkerDetector with the given threshold parameters), identifies
// them and builds the calibration (calibration.hpp), storing the threshold parameters so
// trackVideo detects the same way.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ilme/markers/calibration.hpp"
#include "ilme/markers/detect_video.hpp"
#include "ilme/markers/detector.hpp"
#include "ilme/markers/gap_fill.hpp"
#include "ilme/markers/tracker.hpp"
#include "ilme/model/clip.hpp"
#include "ilme/model/progress.hpp"

namespace ilme::markers {

// The detector's threshold parameters as the calibration file stores them, and back. Names:
// threshold_mode (0 adaptive, 1 global), block_size_px, offset, global_threshold, min_area_px2,
// max_area_px2, scale_area_with_resolution (0/1), centre_method (0 intensity-weighted, 1 thesis,
// 2 saturated core; a file without it: 0),
// and roi_x, roi_y, roi_width, roi_height when a region of interest is set. Unknown names are
// ignored; missing ones keep the detector's defaults.
std::map<std::string, double> detectorParameters(const DetectorOptions& options);
DetectorOptions detectorOptionsFrom(const std::map<std::string, double>& parameters);

struct CalibrateVideoOptions {
  MarkerLayout layout;       // the face's markers (default: the bundled thesis-12)
  DetectorOptions detector;  // threshold parameters for the three frames
  CalibrateOptions calibrate;
  std::array<std::int64_t, 3> times_ms{};  // neutral, min, max: presentation times
  HandMarkers hand;                        // positions given by hand, per expression
};

// Throws InputError naming the video and the expression for a time beyond the video's end, and
// with calibrate()'s message when an expression does not show the layout's markers.
Calibration calibrateVideo(const std::filesystem::path& video,
                           const CalibrateVideoOptions& options);

struct TrackVideoOptions {
  TrackerOptions tracker;
  bool fill_gaps = true;  // interpolate lost spans (gap_fill.hpp); false keeps them `lost`
  GapFillOptions gaps;
  int threads = 0;  // detection threads when there is no detections file (0 = all cores)
  // A detections CSV of this video (`ilme detect`): tracking then skips decoding and detection.
  std::optional<std::filesystem::path> detections;
  // Windowed detection (no detections file): detect only in windows around the markers'
  // predicted positions (last position + last motion), plus the threshold's block as margin. A
  // found marker's window is as wide as its prediction has recently been wrong (twice the
  // largest error, decaying by 3 % a frame) plus its region's size, at most 0.5 x the tracker's
  // max move + twice the last frame's motion; a lost marker's covers where the tracker searches
  // for it (Tracker::searchBox). A full-frame pass on the first frame, when the tracker finds the
  // face again (most markers lost), and every `full_frame_every` frames. A region counts only
  // when it lies wholly inside its window, detected as a full-frame pass detects it
  // (MarkerDetector::detectIn; a window that cuts a region is detected again, grown by half the
  // threshold's block), so the candidates the markers take are those of a full-frame pass.
  // Default on; off = every frame in full, on `threads` workers (detectVideo).
  bool windowed = true;
  // Frames between full-frame passes; default 0 = about one a second of video (the stream's
  // nominal frame rate: 30 frames at 30 fps, 60 at 60 fps), so a marker the windows lost is found
  // again as soon at any frame rate. Lower finds lost markers sooner at more cost.
  int full_frame_every = 0;
  // Hand every frame's candidates, exactly as the tracker saw them, out in the result (about
  // 1 KB per frame), so a later re-track (corrections.hpp) needs no decoding; default off.
  bool keep_candidates = false;
  // Both directions (TrackerOptions::both_directions): the backward pass runs over blocks of
  // this many frames (a fresh tracker from each block's last frame back to its first), so about
  // 1 kB a frame of one block is held however long the video is.
  std::int64_t both_directions_block_frames = 3600;
  // Streaming (ilme process on long takes): when set, each tracked frame (the tracks clip's
  // channels, confidence filled in) goes to on_frame as it is made, TrackVideoResult::tracks stays
  // empty and gaps are not filled (the caller fills them, pipeline/take_stream.hpp).
  std::function<void(Frame&&)> on_frame;
};

struct TrackVideoResult {
  Clip tracks;
  TrackSummary summary;  // interpolated counts filled in from gap filling
  GapFillSummary gaps;
  std::int64_t frames_detected = 0;  // 0 when the detections came from a file
  // With options.keep_candidates: frame i's candidates at [i], as the tracker saw them (windowed
  // detection: those of the windows). Empty otherwise.
  std::vector<FrameCandidates> candidates;
  // Windowed detection: frames detected over the whole image, and the share of all decoded
  // pixels the detector looked at (windows with their margins, and the full frames).
  std::int64_t frames_full = 0;
  double pixels_detected_share = 0.0;
};

// Checks the video's displayed size against the calibration, then tracks every frame (detecting
// with the calibration's threshold parameters, or reading `detections`) and fills the gaps.
TrackVideoResult trackVideo(const std::filesystem::path& video, const Calibration& calibration,
                            const TrackVideoOptions& options, const Progress& progress = {},
                            const std::string& calibration_source = "calibration");

}  // namespace ilme::markers
