#include "ilme/markers/corrections.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <ostream>
#include <set>
#include <utility>

#include "ilme/markers/calibrate_video.hpp"
#include "ilme/markers/detections_csv.hpp"
#include "ilme/markers/detector.hpp"
#include "ilme/markers/gap_fill.hpp"
#include "ilme/media/video_source.hpp"
#include "ilme/model/atomic_file.hpp"
#include "ilme/model/csv.hpp"
#include "ilme/model/status.hpp"

namespace ilme::markers {

namespace {

bool before(const Correction& a, std::int64_t frame, const std::string& marker) {
  return a.frame != frame ? a.frame < frame : a.marker < marker;
}

std::string describe(const Correction& c) {
  return "frame " + std::to_string(c.frame) + " " + c.marker;
}

}  // namespace

void Corrections::set(const Correction& correction) {
  auto at = std::lower_bound(
      items_.begin(), items_.end(), correction,
      [](const Correction& a, const Correction& b) { return before(a, b.frame, b.marker); });
  if (at != items_.end() && at->frame == correction.frame && at->marker == correction.marker) {
    *at = correction;
  } else {
    items_.insert(at, correction);
  }
}

bool Corrections::remove(std::int64_t frame, const std::string& marker) {
  auto at = std::find_if(items_.begin(), items_.end(), [&](const Correction& c) {
    return c.frame == frame && c.marker == marker;
  });
  if (at == items_.end()) return false;
  items_.erase(at);
  return true;
}

const Correction* Corrections::find(std::int64_t frame, const std::string& marker) const {
  for (const Correction& c : items_) {
    if (c.frame == frame && c.marker == marker) return &c;
  }
  return nullptr;
}

namespace {

Corrections readCorrectionsFrom(CsvReader& csv, const MarkerLayout& layout,
                                std::int64_t frame_count) {
  const std::size_t frame_col = csv.requireColumn("frame");
  const std::size_t marker_col = csv.requireColumn("marker");
  const std::size_t x_col = csv.requireColumn("x");
  const std::size_t y_col = csv.requireColumn("y");
  const std::size_t state_col = csv.requireColumn("state");
  Corrections corrections;
  std::map<std::pair<std::int64_t, std::string>, std::int64_t> lines;
  while (csv.next()) {
    Correction c;
    c.frame = csv.integer(frame_col);
    if (c.frame < 0)
      csv.fail("frame " + std::to_string(c.frame) + " is before the first frame (0)");
    if (frame_count > 0 && c.frame >= frame_count) {
      csv.fail("frame " + std::to_string(c.frame) + " is beyond the video, which has " +
               std::to_string(frame_count) + " frames (0 to " + std::to_string(frame_count - 1) +
               ")");
    }
    c.marker = std::string(csv.field(marker_col));
    if (!layout.find(c.marker)) {
      std::string known;
      for (const std::string& id : layout.ids()) known += (known.empty() ? "" : ", ") + id;
      csv.fail("marker '" + c.marker + "' is not in the layout (" + known + ")");
    }
    const std::string_view state = csv.field(state_col);
    if (state == "hidden") {
      c.hidden = true;
      if (!csv.isEmpty(x_col)) c.x = csv.number(x_col);
      if (!csv.isEmpty(y_col)) c.y = csv.number(y_col);
    } else if (state == "found") {
      c.x = csv.number(x_col);
      c.y = csv.number(y_col);
    } else {
      csv.fail("state '" + std::string(state) + "' is neither 'found' nor 'hidden'");
    }
    const auto key = std::make_pair(c.frame, c.marker);
    if (auto seen = lines.find(key); seen != lines.end()) {
      csv.fail("a second correction of " + describe(c) + " (the first is on line " +
               std::to_string(seen->second) + ")");
    }
    lines[key] = csv.lineNumber();
    corrections.set(c);
  }
  return corrections;
}

}  // namespace

Corrections readCorrectionsCsv(const std::filesystem::path& path, const MarkerLayout& layout,
                               std::int64_t frame_count) {
  CsvReader csv(path);
  return readCorrectionsFrom(csv, layout, frame_count);
}

Corrections parseCorrectionsCsv(const std::string& text, const std::string& name,
                                const MarkerLayout& layout, std::int64_t frame_count) {
  CsvReader csv(name, text);
  return readCorrectionsFrom(csv, layout, frame_count);
}

void writeCorrectionsCsv(const Corrections& corrections, const std::filesystem::path& path) {
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "frame,marker,x,y,state\n";
    for (const Correction& c : corrections.items()) {
      out << c.frame << ',' << c.marker << ',';
      if (c.hidden) {
        out << ",,hidden\n";
      } else {
        out << formatFixed(c.x, 3) << ',' << formatFixed(c.y, 3) << ",found\n";
      }
    }
  });
}

CandidateList::CandidateList(std::vector<FrameCandidates> frames) : frames_(std::move(frames)) {
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    if (frames_[i].frame != static_cast<std::int64_t>(i)) {
      throw InputError("detections: frame " + std::to_string(frames_[i].frame) + " is row " +
                       std::to_string(i) + " of the frames; every frame must be there, in order");
    }
  }
}

CandidateList CandidateList::fromDetectionsCsv(const std::filesystem::path& path) {
  DetectionsCsvReader reader(path);
  std::vector<FrameCandidates> frames;
  while (auto frame = reader.next()) frames.push_back(std::move(*frame));
  try {
    return CandidateList(std::move(frames));
  } catch (const InputError& e) {
    throw InputError(path.string() + ": " + e.what() + "; run 'ilme detect' again");
  }
}

std::int64_t CandidateList::frameCount() const { return static_cast<std::int64_t>(frames_.size()); }

std::optional<FrameCandidates> CandidateList::at(std::int64_t frame) {
  if (frame < 0 || frame >= frameCount()) return std::nullopt;
  return frames_[static_cast<std::size_t>(frame)];
}

namespace {

// Decodes blocks of frames around the asked one, in the direction of travel, and keeps one block.
class VideoCandidates : public CandidateSource {
 public:
  VideoCandidates(const std::filesystem::path& video, const Calibration& calibration)
      : source_(video), detector_(detectorOptionsFrom(calibration.threshold_parameters)) {
    times_ = source_.frameTimesMs();
  }

  std::int64_t frameCount() const override { return static_cast<std::int64_t>(times_.size()); }

  std::optional<FrameCandidates> at(std::int64_t frame) override {
    if (frame < 0 || frame >= frameCount()) return std::nullopt;
    if (auto hit = block_.find(frame); hit != block_.end()) {
      last_ = frame;
      return hit->second;
    }
    const bool backward = frame < last_;
    const std::int64_t first = backward ? std::max<std::int64_t>(0, frame - kBlock + 1) : frame;
    const std::int64_t last = std::min(frameCount() - 1, first + kBlock - 1);
    block_.clear();
    media::VideoFrame picture = source_.frameAt(times_[static_cast<std::size_t>(first)]);
    for (std::int64_t f = first;; ++f) {
      FrameCandidates candidates;
      candidates.frame = f;
      candidates.time_ms = picture.time_ms;
      candidates.candidates = detector_.detect(picture);
      block_[f] = std::move(candidates);
      if (f == last || !source_.next(picture)) break;
    }
    last_ = frame;
    auto hit = block_.find(frame);
    if (hit == block_.end()) return std::nullopt;
    return hit->second;
  }

 private:
  static constexpr std::int64_t kBlock = 64;  // frames decoded per seek (about 2 s at 30 fps)
  media::VideoSource source_;
  MarkerDetector detector_;
  std::vector<std::int64_t> times_;
  std::map<std::int64_t, FrameCandidates> block_;
  std::int64_t last_ = -1;
};

struct MarkerChannels {
  std::size_t x = 0, y = 0, area = 0;
};

}  // namespace

std::unique_ptr<CandidateSource> videoCandidates(const std::filesystem::path& video,
                                                 const Calibration& calibration) {
  return std::make_unique<VideoCandidates>(video, calibration);
}

Status RetrackOptions::validate() const {
  if (!(rejoin_px > 0.0) || !std::isfinite(rejoin_px)) {
    return Status::invalid("rejoin_px must be a positive distance in pixels");
  }
  if (rejoin_frames < 1) return Status::invalid("rejoin_frames must be at least 1");
  if (max_span < 0) return Status::invalid("max_span must be 0 (no limit) or a frame count");
  return tracker.validate();
}

std::string RetrackSummary::brief() const {
  std::string text = std::to_string(applied) + " correction" + (applied == 1 ? "" : "s") +
                     " applied, " + std::to_string(frames_changed) + " marker-frame" +
                     (frames_changed == 1 ? "" : "s") + " changed";
  if (!unfit.empty()) text += ", " + std::to_string(unfit.size()) + " left out (no longer fit)";
  return text;
}

RetrackSummary applyCorrections(Clip& tracks, const Calibration& calibration,
                                const Corrections& corrections, CandidateSource& candidates,
                                const RetrackOptions& options, const Progress& progress) {
  throwIfInvalid(options.validate(), "re-track options");
  RetrackSummary summary;
  const std::vector<std::string> ids = calibration.layout.ids();
  std::vector<MarkerChannels> channels(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const ChannelLayout& layout = tracks.channels();
    const auto x = layout.find(ids[i] + ".x");
    const auto y = layout.find(ids[i] + ".y");
    const auto area = layout.find(ids[i] + ".area");
    if (!x || !y || !area) {
      throw InputError("the tracks have no channels for marker '" + ids[i] +
                       "' of the calibration's layout; track the video with this calibration");
    }
    channels[i] = {*x, *y, *area};
  }
  const auto frames = static_cast<std::int64_t>(tracks.size());

  // The corrections that fit, per marker index, in frame order.
  std::vector<std::vector<Correction>> per_marker(ids.size());
  for (const Correction& c : corrections.items()) {
    const auto marker = calibration.layout.find(c.marker);
    if (!marker) {
      summary.unfit.push_back(describe(c) + ": the layout has no such marker");
    } else if (c.frame < 0 || c.frame >= frames) {
      summary.unfit.push_back(describe(c) + ": beyond the tracks' " + std::to_string(frames) +
                              " frames");
    } else if (!c.hidden && (!std::isfinite(c.x) || !std::isfinite(c.y) || c.x < 0 || c.y < 0 ||
                             c.x >= calibration.video_width || c.y >= calibration.video_height)) {
      summary.unfit.push_back(describe(c) + ": position outside the " +
                              std::to_string(calibration.video_width) + "x" +
                              std::to_string(calibration.video_height) + " image");
    } else {
      per_marker[*marker].push_back(c);
    }
  }

  const Clip original = tracks;
  Clip result = tracks;
  // Corrections of any marker by frame, so a re-track run honours the others it passes.
  std::map<std::int64_t, std::vector<std::pair<std::size_t, const Correction*>>> by_frame;
  for (std::size_t m = 0; m < ids.size(); ++m) {
    for (const Correction& c : per_marker[m]) by_frame[c.frame].push_back({m, &c});
  }

  auto observationOf = [&](const Correction& c, std::size_t m, const Frame& at) {
    MarkerObservation o;
    o.found = !c.hidden;
    o.x = c.hidden ? at.values[channels[m].x] : c.x;
    o.y = c.hidden ? at.values[channels[m].y] : c.y;
    o.area_px2 = at.values[channels[m].area];
    o.confidence = c.hidden ? 0.0 : 1.0;  // the animator's word
    return o;
  };
  auto write = [&](std::int64_t f, std::size_t m, const MarkerObservation& o) {
    Frame& frame = result.frameAt(static_cast<std::size_t>(f));
    const ValueState state = o.found ? ValueState::observed : ValueState::lost;
    const MarkerChannels& ch = channels[m];
    const bool changed = frame.states[ch.x] != state || std::abs(frame.values[ch.x] - o.x) > 1e-9 ||
                         std::abs(frame.values[ch.y] - o.y) > 1e-9;
    frame.set(ch.x, o.x, state);
    frame.set(ch.y, o.y, state);
    frame.set(ch.area, o.found ? o.area_px2 : frame.values[ch.area], state);
    if (m < frame.confidence.size()) {
      frame.confidence[m] = o.found ? static_cast<float>(o.confidence) : 0.0f;
    }
    if (changed) ++summary.frames_changed;
  };
  auto observationsAt = [&](std::int64_t f) {
    const Frame& frame = result[static_cast<std::size_t>(f)];
    std::vector<MarkerObservation> all(ids.size());
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const MarkerChannels& ch = channels[i];
      all[i] = {frame.values[ch.x], frame.values[ch.y], frame.values[ch.area],
                frame.states[ch.x] == ValueState::observed, -1};
    }
    return all;
  };
  auto candidatesAt = [&](std::int64_t f) -> std::optional<FrameCandidates> {
    std::optional<FrameCandidates> frame = candidates.at(f);
    if (frame && frame->time_ms != result[static_cast<std::size_t>(f)].time_ms) {
      throw InputError("the detections of frame " + std::to_string(f) + " are at " +
                       std::to_string(frame->time_ms) + " ms but the tracks' frame is at " +
                       std::to_string(result[static_cast<std::size_t>(f)].time_ms) +
                       " ms; they come from different videos");
    }
    return frame;
  };

  // One run from a correction of marker m at frame `from`, towards `limit` (exclusive) by `step`.
  auto run = [&](std::size_t m, std::int64_t from, std::int64_t limit, int step) {
    progress.checkCancelled();
    Tracker tracker(calibration, options.tracker);
    tracker.restartFrom(observationsAt(from));
    int agreeing = 0;
    std::int64_t ran = 0;
    for (std::int64_t f = from + step; f != limit; f += step) {
      if (options.max_span > 0 && ++ran > options.max_span) break;
      if ((++summary.frames_retracked & 63) == 0) progress.checkCancelled();
      const std::optional<FrameCandidates> frame = candidatesAt(f);
      if (!frame) break;
      MarkerObservation now = tracker.update(*frame)[m];
      if (auto others = by_frame.find(f); others != by_frame.end()) {
        for (const auto& [other, c] : others->second) {
          tracker.place(other, observationOf(*c, other, result[static_cast<std::size_t>(f)]));
        }
      }
      const Frame& old = original[static_cast<std::size_t>(f)];
      const MarkerChannels& ch = channels[m];
      const bool old_found = old.states[ch.x] == ValueState::observed;
      const bool agrees =
          now.found ? old_found && std::hypot(now.x - old.values[ch.x], now.y - old.values[ch.y]) <=
                                       options.rejoin_px
                    : !old_found;
      if (agrees) {
        // Leave the previous track as it was (a lost span keeps its filled values).
        if (++agreeing >= options.rejoin_frames) break;
      } else {
        agreeing = 0;
        write(f, m, now);
      }
    }
  };

  for (std::size_t m = 0; m < ids.size(); ++m) {
    for (const Correction& c : per_marker[m]) {
      write(c.frame, m, observationOf(c, m, result[static_cast<std::size_t>(c.frame)]));
      ++summary.applied;
    }
  }
  for (std::size_t m = 0; m < ids.size(); ++m) {
    const std::vector<Correction>& list = per_marker[m];
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::int64_t next = k + 1 < list.size() ? list[k + 1].frame : frames;
      const std::int64_t previous = k > 0 ? list[k - 1].frame : -1;
      run(m, list[k].frame, next, +1);
      run(m, list[k].frame, previous, -1);
      progress.report(static_cast<std::int64_t>(k + 1), static_cast<std::int64_t>(list.size()),
                      "re-track " + ids[m]);
    }
  }
  tracks = std::move(result);
  return summary;
}

CorrectedTrackResult trackVideoCorrected(const std::filesystem::path& video,
                                         const Calibration& calibration,
                                         const TrackVideoOptions& options,
                                         const Corrections& corrections, const Progress& progress,
                                         const std::string& calibration_source) {
  TrackVideoOptions raw = options;
  raw.fill_gaps = false;
  CorrectedTrackResult result;
  result.tracked = trackVideo(video, calibration, raw, progress, calibration_source);
  TrackVideoResult& tracked = result.tracked;
  if (!corrections.empty()) {
    // The candidates the tracking pass kept, else the detections file, else decoding.
    std::unique_ptr<CandidateSource> candidates =
        options.keep_candidates ? std::make_unique<CandidateList>(tracked.candidates)
        : options.detections
            ? std::make_unique<CandidateList>(CandidateList::fromDetectionsCsv(*options.detections))
            : videoCandidates(video, calibration);
    RetrackOptions retrack;
    retrack.tracker = options.tracker;
    result.corrections =
        applyCorrections(tracked.tracks, calibration, corrections, *candidates, retrack, progress);
  }
  // The counts of the corrected tracks.
  const std::vector<std::string> ids = calibration.layout.ids();
  for (std::size_t i = 0; i < ids.size() && i < tracked.summary.markers.size(); ++i) {
    const std::size_t x = tracked.tracks.channels().index(ids[i] + ".x");
    MarkerTrackCounts& counts = tracked.summary.markers[i];
    counts.found = counts.lost = 0;
    for (const Frame& frame : tracked.tracks.frames()) {
      (frame.states[x] == ValueState::observed ? counts.found : counts.lost) += 1;
    }
  }
  if (options.fill_gaps) {
    tracked.gaps = fillGaps(tracked.tracks, options.gaps);
    for (std::size_t i = 0; i < tracked.summary.markers.size(); ++i) {
      tracked.summary.markers[i].interpolated = tracked.gaps.filled[i];
    }
  }
  return result;
}

}  // namespace ilme::markers
