// Corrections: the animator's fixes to the tracks, as data (docs/formats.md, "Corrections").
//
// A correction says where a marker truly is on one video frame (image pixels, the same as the
// tracks CSV) or that it is hidden there. The tracks honour it exactly, and the tracker re-tracks
// from each correction forward and backward until its new result rejoins the previous track, so
// the rest of the clip is unchanged. The command line (`ilme track --corrections`, `ilme process`)
// and the studio call the same applyCorrections, so batch and studio agree.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ilme/markers/calibrate_video.hpp"
#include "ilme/markers/calibration.hpp"
#include "ilme/markers/candidate.hpp"
#include "ilme/markers/tracker.hpp"
#include "ilme/model/clip.hpp"
#include "ilme/model/progress.hpp"

namespace ilme::markers {

struct Correction {
  std::int64_t frame = 0;  // display-order video frame index, 0 = the first frame
  std::string marker;      // layout id
  bool hidden = false;     // true: the marker is not visible on this frame (x, y unused)
  double x = 0.0;          // true centre in image pixels, origin top-left
  double y = 0.0;
};

// The corrections of one clip, at most one per (frame, marker), kept sorted by frame, then marker.
class Corrections {
 public:
  const std::vector<Correction>& items() const { return items_; }
  bool empty() const { return items_.empty(); }
  std::size_t size() const { return items_.size(); }

  // Adds the correction, replacing one of the same frame and marker.
  void set(const Correction& correction);
  // Removes the correction of that frame and marker; false if there was none.
  bool remove(std::int64_t frame, const std::string& marker);
  const Correction* find(std::int64_t frame, const std::string& marker) const;

 private:
  std::vector<Correction> items_;
};

// Reads `frame,marker,x,y,state` (columns found by name, extra columns ignored; state `found` or
// `hidden`; x and y may be empty on hidden rows). Throws InputError naming the file and line for a
// missing column, an unknown state, a marker not in `layout`, NaN or a non-number, a frame below 0
// or at/after `frame_count` (when frame_count > 0), and a second row for the same frame and marker.
Corrections readCorrectionsCsv(const std::filesystem::path& path, const MarkerLayout& layout,
                               std::int64_t frame_count = 0);
// The same from the file's text in memory; `name` stands for the file in messages.
Corrections parseCorrectionsCsv(const std::string& text, const std::string& name,
                                const MarkerLayout& layout, std::int64_t frame_count);
// Writes the corrections atomically in that format.
void writeCorrectionsCsv(const Corrections& corrections, const std::filesystem::path& path);

// The candidates of a video frame, by display-order index, for re-tracking. Frames are asked for in
// runs (forward or backward), so an implementation may decode sequentially and cache.
class CandidateSource {
 public:
  virtual ~CandidateSource() = default;
  virtual std::int64_t frameCount() const = 0;
  // nullopt: the frame cannot be had (past the end); the re-track stops there.
  virtual std::optional<FrameCandidates> at(std::int64_t frame) = 0;
};

// All candidates in memory (a detections CSV, or detections kept from a tracking pass).
class CandidateList : public CandidateSource {
 public:
  explicit CandidateList(std::vector<FrameCandidates> frames);
  // Reads a detections CSV (detections_csv.hpp); throws InputError naming the file.
  static CandidateList fromDetectionsCsv(const std::filesystem::path& path);
  std::int64_t frameCount() const override;
  std::optional<FrameCandidates> at(std::int64_t frame) override;

 private:
  std::vector<FrameCandidates> frames_;  // frames_[i].frame == i
};

// Candidates detected on demand from the video with the calibration's threshold parameters;
// decoded frames of the current run are cached, so a backward run decodes each frame once.
std::unique_ptr<CandidateSource> videoCandidates(const std::filesystem::path& video,
                                                 const Calibration& calibration);

struct RetrackOptions {
  TrackerOptions tracker;     // the settings the tracks were made with
  double rejoin_px = 1.0;     // a re-tracked position this close to the previous one agrees
  int rejoin_frames = 5;      // the re-track stops after this many agreeing frames in a row
  std::int64_t max_span = 0;  // frames per direction at most; default 0 = up to the clip's end
  Status validate() const;
};

struct RetrackSummary {
  std::int64_t applied = 0;         // corrections honoured
  std::int64_t frames_changed = 0;  // marker-frames whose value or state changed (corrections too)
  std::int64_t frames_retracked = 0;  // frames the tracker ran over, both directions
  // Corrections left out because they no longer fit (a marker the layout does not have, a frame
  // beyond the tracks, a position outside the image), each in words with its frame and marker.
  std::vector<std::string> unfit;
  std::string brief() const;
};

// Applies `corrections` to `tracks` (channels M.x, M.y, M.area per layout marker, one frame per
// video frame in display order; as trackVideo returns them): each corrected marker-frame becomes
// exactly the given position (`observed`) or `lost` when hidden, and the tracker re-tracks that
// marker from it forward and backward until the result agrees with the previous track for
// rejoin_frames frames, the marker's next (previous) correction, or the clip's end. Re-tracked
// frames where the marker is not found become `lost`; call fillGaps afterwards to fill them.
// Cancel is honoured; nothing is changed unless it returns.
RetrackSummary applyCorrections(Clip& tracks, const Calibration& calibration,
                                const Corrections& corrections, CandidateSource& candidates,
                                const RetrackOptions& options = {}, const Progress& progress = {});

struct CorrectedTrackResult {
  TrackVideoResult tracked;  // its tracks and counts are the corrected ones, gaps filled after
  RetrackSummary corrections;
};

// What `ilme track --corrections` and `ilme process` run: trackVideo without gap filling, the
// corrections (re-tracking on the detections file when options name one, else on frames decoded
// from the video around each correction), then gap filling as options say. Found and lost counts
// are those of the corrected tracks.
CorrectedTrackResult trackVideoCorrected(const std::filesystem::path& video,
                                         const Calibration& calibration,
                                         const TrackVideoOptions& options,
                                         const Corrections& corrections,
                                         const Progress& progress = {},
                                         const std::string& calibration_source = "calibration");

}  // namespace ilme::markers
