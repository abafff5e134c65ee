// The detections file: every candidate of every frame, so identification and tracking can be
// re-run without decoding and detecting again (thesis §6). Format "ilme detections CSV", version 1
// (docs/formats.md, "Detections CSV"):
//
//   frame,time_ms,x,y,area,box_width,box_height,box_angle_deg,mean_luma,peak_luma,elongation
//
// One row per candidate, rows in frame order. A frame with no candidate has one row with only
// frame and time_ms filled (the other fields empty), so the file lists every decoded frame and its
// time. Pixel coordinates are in the displayed (rotation-applied) image, origin top-left.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "ilme/markers/candidate.hpp"
#include "ilme/model/atomic_file.hpp"
#include "ilme/model/csv.hpp"

namespace ilme::markers {

// The header row, in order.
const std::vector<std::string>& detectionsCsvColumns();

// Streams rows to a temporary file beside `path`; commit() renames it into place. If the writer is
// destroyed without commit() (an error, a cancel), nothing is left behind and an old file at
// `path` stays intact.
class DetectionsCsvWriter {
 public:
  explicit DetectionsCsvWriter(const std::filesystem::path& path);  // throws InputError
  // Frames must come in increasing frame order.
  void write(const FrameCandidates& frame);
  void commit();  // throws InputError if the disk failed
  std::int64_t frames() const { return frames_; }

 private:
  AtomicFile file_;
  std::int64_t frames_ = 0;
  std::optional<std::int64_t> last_frame_;
  std::string line_;
};

// Reads a detections CSV frame by frame. Errors are InputErrors naming file and line: missing
// columns, bad numbers, rows out of frame order, a frame whose rows disagree on time_ms.
class DetectionsCsvReader {
 public:
  explicit DetectionsCsvReader(const std::filesystem::path& path);
  // The same over the file's text in memory; `name` stands for the file in messages.
  DetectionsCsvReader(const std::string& text, const std::string& name);
  // The next frame with all its candidates, or nullopt at the end.
  std::optional<FrameCandidates> next();

 private:
  void findColumns();
  bool readRow();  // into pending_; false at the end
  CsvReader csv_;
  std::size_t col_[11];
  bool have_pending_ = false;
  bool pending_empty_ = false;  // the pending row is a frame without candidates
  std::int64_t pending_line_ = 0;
  FrameCandidates pending_;  // one row's frame, time and (at most one) candidate
  std::optional<std::int64_t> last_frame_;
};

std::vector<FrameCandidates> readDetectionsCsv(const std::filesystem::path& path);
std::vector<FrameCandidates> parseDetectionsCsv(const std::string& text, const std::string& name);
void writeDetectionsCsv(const std::filesystem::path& path,
                        const std::vector<FrameCandidates>& frames);

}  // namespace ilme::markers
