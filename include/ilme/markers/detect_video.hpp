// Detection over a whole video, in parallel (the thesis suggests it: frames are independent, and
// detection was 99 % of its running time, §12).
//
// One thread decodes (VideoSource, luma only) and feeds `threads` detection workers, each with its
// own MarkerDetector; the calling thread receives the results in frame order through a callback.
// At most `queue_frames` frames are in flight (decoded and not yet delivered), so memory stays
// flat however long the clip is. Results do not depend on the thread count.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "ilme/markers/candidate.hpp"
#include "ilme/markers/detector.hpp"
#include "ilme/model/progress.hpp"
#include "ilme/model/status.hpp"

namespace ilme::markers {

struct DetectVideoOptions {
  DetectorOptions detector;
  int threads = 0;          // detection workers; default 0 = one per core; 1 still decodes on
                            // its own thread, so decoding and detection overlap
  int decoder_threads = 2;  // libavcodec's threads; default 2 (fastest on 2 cores); 0 = FFmpeg's
  int queue_frames = 0;     // frames in flight; default 0 = 2 x threads + 4; more only smooths
                            // uneven frames, and each costs one luma image of memory
  bool allow_truncated = false;  // a file cut short mid-stream: false fails (nothing written),
                                 // true keeps the frames before the cut (summary says so)
  Status validate() const;
};

struct DetectVideoSummary {
  std::int64_t frames = 0;
  std::int64_t candidates = 0;
  std::int64_t frames_without_candidates = 0;
  std::int64_t decode_errors = 0;  // corrupt packets and damaged frames (decoding went on)
  bool truncated = false;          // the file ended early (only with allow_truncated)
  int threads = 0;                 // detection workers used
  double seconds = 0.0;            // wall time of decode + detect
  std::int64_t first_time_ms = 0;
  std::int64_t last_time_ms = 0;

  double candidatesPerFrame() const { return frames > 0 ? double(candidates) / frames : 0.0; }
  double fps() const { return seconds > 0.0 ? frames / seconds : 0.0; }
  // "1200 frames, 12.0 candidates per frame, 0 decode errors, 250 fps (2 threads)"
  std::string brief() const;
};

// Decodes `video` and detects markers in every frame, calling `on_frame` on the calling thread in
// frame order. Throws InputError for a video that cannot be opened (see VideoSource) or, unless
// allow_truncated, that ends early; CancelledError when progress's cancel flag is set. An exception
// from on_frame stops the work and is rethrown.
DetectVideoSummary detectVideo(const std::filesystem::path& video,
                               const DetectVideoOptions& options,
                               const std::function<void(FrameCandidates&&)>& on_frame,
                               const Progress& progress = {});

// detectVideo into a detections CSV (docs/formats.md), written atomically: on any failure the
// file at `csv` is left as it was.
DetectVideoSummary detectVideoToCsv(const std::filesystem::path& video,
                                    const std::filesystem::path& csv,
                                    const DetectVideoOptions& options,
                                    const Progress& progress = {});

}  // namespace ilme::markers
