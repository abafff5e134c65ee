#include "ilme/markers/detections_csv.hpp"

#include "ilme/model/status.hpp"

namespace ilme::markers {

namespace fs = std::filesystem;

const std::vector<std::string>& detectionsCsvColumns() {
  static const std::vector<std::string> columns = {
      "frame",      "time_ms",       "x",         "y",         "area",      "box_width",
      "box_height", "box_angle_deg", "mean_luma", "peak_luma", "elongation"};
  return columns;
}

DetectionsCsvWriter::DetectionsCsvWriter(const fs::path& path) : file_(path) {
  std::ostream& out = file_.stream();
  const auto& columns = detectionsCsvColumns();
  for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
  out << '\n';
}

void DetectionsCsvWriter::write(const FrameCandidates& frame) {
  if (last_frame_ && frame.frame <= *last_frame_) {
    throw std::logic_error("DetectionsCsvWriter: frame " + std::to_string(frame.frame) +
                           " written after frame " + std::to_string(*last_frame_));
  }
  last_frame_ = frame.frame;
  ++frames_;
  const std::string prefix = std::to_string(frame.frame) + "," + std::to_string(frame.time_ms);
  std::ostream& out = file_.stream();
  if (frame.candidates.empty()) {
    out << prefix << ",,,,,,,,,\n";
    return;
  }
  for (const Candidate& c : frame.candidates) {
    line_ = prefix;
    line_ += ',' + formatFixed(c.x, 3);
    line_ += ',' + formatFixed(c.y, 3);
    line_ += ',' + formatFixed(c.area_px2, 2);
    line_ += ',' + formatFixed(c.box_width, 3);
    line_ += ',' + formatFixed(c.box_height, 3);
    line_ += ',' + formatFixed(c.box_angle_deg, 3);
    line_ += ',' + formatFixed(c.mean_luma, 2);
    line_ += ',' + formatFixed(c.peak_luma, 2);
    line_ += ',' + formatFixed(c.elongation, 3);
    line_ += '\n';
    out << line_;
  }
}

void DetectionsCsvWriter::commit() { file_.commit(); }

DetectionsCsvReader::DetectionsCsvReader(const fs::path& path) : csv_(path) { findColumns(); }

DetectionsCsvReader::DetectionsCsvReader(const std::string& text, const std::string& name)
    : csv_(name, text) {
  findColumns();
}

void DetectionsCsvReader::findColumns() {
  const auto& columns = detectionsCsvColumns();
  for (std::size_t i = 0; i < columns.size(); ++i) col_[i] = csv_.requireColumn(columns[i]);
}

bool DetectionsCsvReader::readRow() {
  if (!csv_.next()) return false;
  pending_line_ = csv_.lineNumber();
  pending_.frame = csv_.integer(col_[0]);
  pending_.time_ms = csv_.integer(col_[1]);
  pending_.candidates.clear();
  if (pending_.frame < 0) csv_.fail("frame " + std::to_string(pending_.frame) + " is negative");
  std::size_t empty = 0;
  for (std::size_t i = 2; i < 11; ++i) empty += csv_.isEmpty(col_[i]) ? 1 : 0;
  pending_empty_ = empty == 9;
  if (empty != 0 && empty != 9) {
    csv_.fail(
        "a candidate row needs every field (x to elongation); a frame without candidates "
        "leaves all of them empty. Re-run ilme detect to rebuild the file");
  }
  if (!pending_empty_) {
    Candidate c;
    c.x = csv_.number(col_[2]);
    c.y = csv_.number(col_[3]);
    c.area_px2 = csv_.number(col_[4]);
    c.box_width = csv_.number(col_[5]);
    c.box_height = csv_.number(col_[6]);
    c.box_angle_deg = csv_.number(col_[7]);
    c.mean_luma = csv_.number(col_[8]);
    c.peak_luma = csv_.number(col_[9]);
    c.elongation = csv_.number(col_[10]);
    if (c.area_px2 < 0) csv_.fail("area " + std::string(csv_.field(col_[4])) + " is negative");
    pending_.candidates.push_back(c);
  }
  have_pending_ = true;
  return true;
}

std::optional<FrameCandidates> DetectionsCsvReader::next() {
  if (!have_pending_ && !readRow()) return std::nullopt;
  FrameCandidates frame = std::move(pending_);
  const bool frame_empty = pending_empty_;
  have_pending_ = false;
  if (last_frame_ && frame.frame <= *last_frame_) {
    csv_.fail("frame " + std::to_string(frame.frame) + " comes after frame " +
              std::to_string(*last_frame_) +
              "; rows must be in frame order with each frame's rows together");
  }
  last_frame_ = frame.frame;
  while (readRow()) {
    if (pending_.frame != frame.frame) break;
    if (pending_.time_ms != frame.time_ms) {
      csv_.fail("frame " + std::to_string(frame.frame) + " has time_ms " +
                std::to_string(pending_.time_ms) + " here but " + std::to_string(frame.time_ms) +
                " on its first row");
    }
    if (frame_empty || pending_empty_) {
      csv_.fail("frame " + std::to_string(frame.frame) +
                " has both a no-candidate row and candidate rows");
    }
    frame.candidates.push_back(pending_.candidates.front());
    have_pending_ = false;
  }
  return frame;
}

std::vector<FrameCandidates> readDetectionsCsv(const fs::path& path) {
  DetectionsCsvReader reader(path);
  std::vector<FrameCandidates> frames;
  while (auto frame = reader.next()) frames.push_back(std::move(*frame));
  return frames;
}

std::vector<FrameCandidates> parseDetectionsCsv(const std::string& text, const std::string& name) {
  DetectionsCsvReader reader(text, name);
  std::vector<FrameCandidates> frames;
  while (auto frame = reader.next()) frames.push_back(std::move(*frame));
  return frames;
}

void writeDetectionsCsv(const fs::path& path, const std::vector<FrameCandidates>& frames) {
  DetectionsCsvWriter writer(path);
  for (const FrameCandidates& frame : frames) writer.write(frame);
  writer.commit();
}

}  // namespace ilme::markers
