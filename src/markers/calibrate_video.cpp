#include "ilme/markers/calibrate_video.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <limits>
#include <mutex>
#include <opencv2/core.hpp>
#include <thread>

#include "ilme/markers/detections_csv.hpp"
#include "ilme/media/video_source.hpp"
#include "ilme/model/clip_csv.hpp"

namespace ilme::markers {

std::map<std::string, double> detectorParameters(const DetectorOptions& o) {
  std::map<std::string, double> p;
  p["threshold_mode"] = o.threshold == ThresholdMode::kGlobal ? 1.0 : 0.0;
  p["block_size_px"] = o.block_size_px;
  p["offset"] = o.offset;
  p["global_threshold"] = o.global_threshold;
  p["min_area_px2"] = o.min_area_px2;
  p["max_area_px2"] = o.max_area_px2;
  p["scale_area_with_resolution"] = o.scale_area_with_resolution ? 1.0 : 0.0;
  p["centre_method"] = o.centre == CentreMethod::kThesis          ? 1.0
                       : o.centre == CentreMethod::kSaturatedCore ? 2.0
                                                                  : 0.0;
  if (o.roi) {
    p["roi_x"] = o.roi->x;
    p["roi_y"] = o.roi->y;
    p["roi_width"] = o.roi->width;
    p["roi_height"] = o.roi->height;
  }
  return p;
}

DetectorOptions detectorOptionsFrom(const std::map<std::string, double>& p) {
  DetectorOptions o;
  auto get = [&](const char* name, double fallback) {
    const auto it = p.find(name);
    return it == p.end() ? fallback : it->second;
  };
  o.threshold =
      get("threshold_mode", 0.0) == 1.0 ? ThresholdMode::kGlobal : ThresholdMode::kAdaptiveMean;
  o.block_size_px = static_cast<int>(std::lround(get("block_size_px", o.block_size_px)));
  o.offset = get("offset", o.offset);
  o.global_threshold = static_cast<int>(std::lround(get("global_threshold", o.global_threshold)));
  o.min_area_px2 = get("min_area_px2", o.min_area_px2);
  o.max_area_px2 = get("max_area_px2", o.max_area_px2);
  o.scale_area_with_resolution = get("scale_area_with_resolution", 1.0) != 0.0;
  o.centre = get("centre_method", 0.0) == 1.0   ? CentreMethod::kThesis
             : get("centre_method", 0.0) == 2.0 ? CentreMethod::kSaturatedCore
                                                : CentreMethod::kIntensityWeighted;
  if (p.count("roi_x") && p.count("roi_y") && p.count("roi_width") && p.count("roi_height")) {
    o.roi =
        RegionOfInterest{static_cast<int>(p.at("roi_x")), static_cast<int>(p.at("roi_y")),
                         static_cast<int>(p.at("roi_width")), static_cast<int>(p.at("roi_height"))};
  }
  return o;
}

Calibration calibrateVideo(const std::filesystem::path& video,
                           const CalibrateVideoOptions& options) {
  throwIfInvalid(options.detector.validate(), "threshold options");
  media::VideoSource source(video);
  const media::VideoInfo& info = source.info();
  checkExpressionTimes(options.times_ms, info.duration_ms, video.string());
  CalibrationInput input;
  input.layout = options.layout;
  input.video_width = info.width;
  input.video_height = info.height;
  input.video_rotation_deg = info.rotation_deg;
  input.video_file = video.filename().string();
  input.threshold_parameters = detectorParameters(options.detector);
  input.hand = options.hand;
  MarkerDetector detector(options.detector);
  std::array<std::int64_t, 3> frame_index{};
  for (Expression e : kExpressions) {
    const std::size_t k = static_cast<std::size_t>(e);
    const media::VideoFrame frame = source.frameAt(options.times_ms[k]);
    frame_index[k] = frame.index;
    for (Expression earlier : kExpressions) {
      const std::size_t j = static_cast<std::size_t>(earlier);
      if (j >= k || frame_index[j] != frame.index) continue;
      // Two expressions on one frame cannot span the face's range (the studio's pane asks the
      // same): the normalization would divide by zero.
      throw InputError("--" + std::string(toString(earlier)) + " and --" +
                       std::string(toString(e)) + " show the same frame of " + video.string() +
                       " (frame " + std::to_string(frame.index) + " at " +
                       std::to_string(frame.time_ms) +
                       " ms); pick three different frames, one per expression");
    }
    input.frames[k].time_ms = frame.time_ms;
    input.frames[k].candidates = detector.detect(frame);
  }
  return calibrate(input, options.calibrate);
}

namespace {

// Decodes on its own thread (a bounded queue of frames), detects on the calling thread in
// windows around the markers' predicted positions, and tracks. Returns the frames decoded.
template <typename Track>
std::int64_t trackWindowed(media::VideoSource source, const Calibration& calibration,
                           const TrackVideoOptions& options, const Progress& progress,
                           Tracker& tracker, Track&& track, std::int64_t& frames_full,
                           double& pixels_detected) {
  const DetectorOptions detector_options = detectorOptionsFrom(calibration.threshold_parameters);
  throwIfInvalid(detector_options.validate(), "the calibration's threshold parameters");
  MarkerDetector detector(detector_options);

  std::mutex mutex;
  std::condition_variable changed;
  std::deque<media::VideoFrame> queue;
  // A fixed set of frames, decoded into again once detection hands them back: no 1 to 3 MB
  // allocation (and its zero fill and page faults) per frame. The decoder waits for a spare
  // one; with detection the slower side, a fresh frame per picture is what it would get.
  constexpr std::size_t kFrames = 3;  // one detected, one waiting, one being decoded into
  std::vector<media::VideoFrame> spare(kFrames);
  bool finished = false, stop = false;
  std::exception_ptr failure;
  std::thread decoder([&] {
    try {
      for (;;) {
        media::VideoFrame frame;
        {
          std::unique_lock lock(mutex);
          changed.wait(lock, [&] { return stop || !spare.empty(); });
          if (stop) break;
          frame = std::move(spare.back());
          spare.pop_back();
        }
        if (!source.next(frame)) break;
        std::lock_guard lock(mutex);
        queue.push_back(std::move(frame));
        changed.notify_all();
      }
    } catch (...) {
      std::lock_guard lock(mutex);
      failure = std::current_exception();
    }
    std::lock_guard lock(mutex);
    finished = true;
    changed.notify_all();
  });
  struct JoinOnExit {
    std::thread& thread;
    std::mutex& mutex;
    std::condition_variable& changed;
    bool& stop;
    ~JoinOnExit() {
      {
        std::lock_guard lock(mutex);
        stop = true;
      }
      changed.notify_all();
      if (thread.joinable()) thread.join();
    }
  } join_on_exit{decoder, mutex, changed, stop};

  const std::size_t m = calibration.layout.size();
  const double max_move = options.tracker.max_move_px_at_720p * calibration.video_height / 720.0;
  const double res = calibration.video_height / 720.0;
  // Frames between full-frame passes: by default about one a second of video, so recovery takes
  // as long at 60 fps as at 30 (30 frames when the frame rate is unknown).
  const double fps = source.info().nominal_fps;
  const std::int64_t every =
      options.full_frame_every > 0
          ? options.full_frame_every
          : std::max<std::int64_t>(1, fps > 0.0 ? std::llround(fps) : std::int64_t{30});
  // Around a window that cut a region, px: as far as the threshold's block reaches.
  const int margin = detector_options.block_size_px / 2 + 2;
  constexpr double kUnknown = std::numeric_limits<double>::infinity();
  std::vector<Point2d> previous(m);
  std::vector<char> had_previous(m, 0);
  // Each marker's recent prediction error (a maximum decaying by kSpreadDecay per frame), px:
  // sizes its window. Unknown (the widest window) until a prediction has been checked.
  constexpr double kSpreadDecay = 0.97;
  std::vector<double> spread(m, kUnknown);
  std::vector<Point2d> predicted(m);
  std::vector<char> was_predicted(m, 0);
  std::int64_t frames = 0;
  while (true) {
    media::VideoFrame frame;
    {
      std::unique_lock lock(mutex);
      changed.wait(lock, [&] { return finished || !queue.empty(); });
      if (queue.empty()) {
        if (failure) std::rethrow_exception(failure);
        break;
      }
      frame = std::move(queue.front());
      queue.pop_front();
    }
    progress.checkCancelled();
    const auto& now = tracker.current();
    const bool full = frames == 0 || every <= 1 || frames % every == 0 || tracker.refindsNext();
    FrameCandidates candidates;
    candidates.frame = frame.index;
    candidates.time_ms = frame.time_ms;
    // Each marker's prediction for this frame: its last position plus its last motion.
    for (std::size_t i = 0; i < m; ++i) {
      was_predicted[i] = now[i].found && had_previous[i] ? 1 : 0;
      if (was_predicted[i]) {
        predicted[i] = {2.0 * now[i].x - previous[i].x, 2.0 * now[i].y - previous[i].y};
      }
    }
    if (full) {
      candidates.candidates = detector.detect(frame);
      ++frames_full;
      pixels_detected += static_cast<double>(frame.width) * frame.height;
    } else {
      // One window per marker; overlapping windows merge.
      std::vector<cv::Rect> windows;
      for (std::size_t i = 0; i < m; ++i) {
        double x0, y0, x1, y1;
        if (now[i].found) {
          // Around the prediction (last position + last motion), as wide as the prediction has
          // recently been wrong plus the region's own size, never wider than the fixed window
          // (half the max move + twice the last motion).
          const Point2d p{now[i].x, now[i].y};
          const Point2d v = had_previous[i] ? p - previous[i] : Point2d{};
          const Point2d c = p + v;
          const double widest = 0.5 * max_move + 2.0 * std::hypot(v.x, v.y);
          double half = widest;
          if (was_predicted[i] && spread[i] < kUnknown) {
            half = std::min(
                widest, 2.0 * spread[i] + std::sqrt(std::max(now[i].area_px2, 1.0)) + 4.0 * res);
          }
          x0 = c.x - half;
          y0 = c.y - half;
          x1 = c.x + half;
          y1 = c.y + half;
        } else {
          // A lost marker: where the tracker will look for it.
          const Tracker::SearchBox box = tracker.searchBox(i);
          x0 = box.x0;
          y0 = box.y0;
          x1 = box.x1;
          y1 = box.y1;
        }
        const int ix = static_cast<int>(std::floor(x0)), iy = static_cast<int>(std::floor(y0));
        windows.emplace_back(ix, iy, static_cast<int>(std::ceil(x1)) - ix + 1,
                             static_cast<int>(std::ceil(y1)) - iy + 1);
      }
      for (bool merged = true; merged;) {
        merged = false;
        for (std::size_t a = 0; a < windows.size() && !merged; ++a) {
          for (std::size_t b = a + 1; b < windows.size() && !merged; ++b) {
            if ((windows[a] & windows[b]).area() > 0) {
              windows[a] |= windows[b];
              windows.erase(windows.begin() + static_cast<std::ptrdiff_t>(b));
              merged = true;
            }
          }
        }
      }
      // Each window's regions are exactly a full-frame pass's (the threshold's means come from
      // the pixels around the window; regions cut by its edge are left out). A window that cut
      // a region (one reaching out of it: a marker beside its prediction, merged regions) is
      // detected again grown by a margin.
      const cv::Rect image(0, 0, frame.width, frame.height);
      for (const cv::Rect& w : windows) {
        cv::Rect inside = w & image;
        if (inside.area() <= 0) continue;
        int cut = 0;
        std::vector<Candidate> found = detector.detectIn(
            frame, RegionOfInterest{inside.x, inside.y, inside.width, inside.height}, &cut);
        pixels_detected += inside.area();
        if (cut > 0) {
          inside =
              cv::Rect(w.x - margin, w.y - margin, w.width + 2 * margin, w.height + 2 * margin) &
              image;
          found = detector.detectIn(
              frame, RegionOfInterest{inside.x, inside.y, inside.width, inside.height});
          pixels_detected += inside.area();
        }
        candidates.candidates.insert(candidates.candidates.end(), found.begin(), found.end());
      }
      std::sort(candidates.candidates.begin(), candidates.candidates.end(),
                [](const Candidate& a, const Candidate& b) {
                  return a.y != b.y ? a.y < b.y : a.x < b.x;
                });
    }
    for (std::size_t i = 0; i < m; ++i) {
      had_previous[i] = now[i].found ? 1 : 0;
      previous[i] = {now[i].x, now[i].y};
    }
    track(candidates);
    {
      std::lock_guard lock(mutex);
      spare.push_back(std::move(frame));
      changed.notify_all();
    }
    // Check the predictions: the error found widens (or, decaying, narrows) the next windows.
    const auto& after = tracker.current();
    for (std::size_t i = 0; i < m; ++i) {
      if (!after[i].found) {
        spread[i] = kUnknown;
        continue;
      }
      if (!was_predicted[i]) continue;
      const double error = std::hypot(after[i].x - predicted[i].x, after[i].y - predicted[i].y);
      spread[i] = spread[i] < kUnknown ? std::max(error, kSpreadDecay * spread[i]) : error;
    }
    ++frames;
  }
  return frames;
}

}  // namespace

TrackVideoResult trackVideo(const std::filesystem::path& video, const Calibration& calibration,
                            const TrackVideoOptions& options, const Progress& progress,
                            const std::string& calibration_source) {
  TrackVideoResult result;
  // Opened once: the windowed path decodes from this source (a second open would probe the
  // stream again, with a decoder and its frame pool of its own).
  media::VideoSource source(video, {.colour = false, .decoder_threads = 2});
  checkVideoSize(calibration, source.info().width, source.info().height, calibration_source,
                 video.string());
  const std::int64_t total = source.info().frame_count_estimate;
  // Frames are tracked as they arrive, so memory stays flat however long the video is.
  Tracker tracker(calibration, options.tracker);
  const std::vector<std::string> ids = calibration.layout.ids();
  result.tracks = Clip(tracksLayout(ids));
  std::int64_t count = 0;
  // Both directions: a block's candidates and forward pass are kept for its backward pass
  // (about 1 kB a frame); otherwise frames are tracked as they arrive. Memory stays flat either
  // way.
  const bool both =
      options.tracker.both_directions && options.tracker.method == AssignmentMethod::optimal;
  const std::size_t block =
      static_cast<std::size_t>(std::max<std::int64_t>(2, options.both_directions_block_frames));
  std::vector<FrameCandidates> kept;
  std::vector<std::vector<MarkerObservation>> forward;
  // Per-marker counts of what is appended (with both directions, the combined passes').
  std::vector<MarkerTrackCounts> counts(ids.size());
  std::vector<char> was_found(ids.size(), 0);
  std::int64_t appended = 0;
  auto append = [&](std::int64_t time_ms, const std::vector<MarkerObservation>& obs) {
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if (obs[i].found) {
        ++counts[i].found;
        if (appended > 0 && !was_found[i]) ++counts[i].reacquired;
      } else {
        ++counts[i].lost;
      }
      was_found[i] = obs[i].found ? 1 : 0;
    }
    ++appended;
    Frame out = tracksFrame(time_ms, obs);
    if (options.on_frame) {
      options.on_frame(std::move(out));
    } else {
      result.tracks.append(std::move(out));
    }
  };
  // The backward pass over the kept block, the two passes combined, the block appended.
  TrackSummary combined;
  auto flushBlock = [&] {
    if (kept.size() > 1) {
      std::vector<std::vector<MarkerObservation>> backward(kept.size());
      Tracker back(calibration, options.tracker);
      for (std::size_t k = 0; k < kept.size(); ++k) {
        const std::size_t f = kept.size() - 1 - k;
        if ((k & 255) == 0) progress.checkCancelled();
        backward[f] = back.update(kept[f]);
      }
      forward = combineDirections(kept, forward, backward, combined);
    }
    for (std::size_t f = 0; f < kept.size(); ++f) append(kept[f].time_ms, forward[f]);
    kept.clear();
    forward.clear();
  };
  std::int64_t last_ms = 0;
  auto track = [&](const FrameCandidates& frame) {
    if (count > 0 && frame.time_ms <= last_ms) {
      throw InputError("frame " + std::to_string(frame.frame) + " at " +
                       std::to_string(frame.time_ms) +
                       " ms does not come after the previous "
                       "frame's " +
                       std::to_string(last_ms) + " ms; detect again from the video");
    }
    last_ms = frame.time_ms;
    const auto& obs = tracker.update(frame);
    if (options.keep_candidates) result.candidates.push_back(frame);
    if (both) {
      kept.push_back(frame);
      forward.push_back(obs);
      if (kept.size() >= block) flushBlock();
    } else {
      append(frame.time_ms, obs);
    }
    if ((++count & 255) == 0) {
      progress.checkCancelled();
      progress.report(count, total, "track");
    }
  };
  if (options.detections) {
    DetectionsCsvReader reader(*options.detections);
    while (auto frame = reader.next()) track(*frame);
    if (count == 0) {
      throw InputError(options.detections->string() + ": no frames; run 'ilme detect' again");
    }
  } else if (options.windowed) {
    double pixels = 0.0;
    result.frames_detected = trackWindowed(std::move(source), calibration, options, progress,
                                           tracker, track, result.frames_full, pixels);
    if (result.frames_detected > 0) {
      result.pixels_detected_share = pixels / (static_cast<double>(result.frames_detected) *
                                               calibration.video_width * calibration.video_height);
    }
  } else {
    DetectVideoOptions detect;
    detect.detector = detectorOptionsFrom(calibration.threshold_parameters);
    detect.threads = options.threads;
    Progress quiet;  // the tracking progress above reports; detection only honours cancel
    quiet.cancel = progress.cancel;
    const DetectVideoSummary summary = detectVideo(
        video, detect, [&](FrameCandidates&& frame) { track(frame); }, quiet);
    result.frames_detected = summary.frames;
  }
  if (both) flushBlock();
  result.summary = tracker.summary();
  result.summary.directions_disagreed += combined.directions_disagreed;
  result.summary.found_backward += combined.found_backward;
  if (both) {
    for (std::size_t i = 0; i < counts.size() && i < result.summary.markers.size(); ++i) {
      result.summary.markers[i].found = counts[i].found;
      result.summary.markers[i].lost = counts[i].lost;
      result.summary.markers[i].reacquired = counts[i].reacquired;
    }
  }
  progress.report(count, count, "track");
  if (options.fill_gaps && !options.on_frame) {
    result.gaps = fillGaps(result.tracks, options.gaps);
    for (std::size_t i = 0; i < result.summary.markers.size(); ++i) {
      result.summary.markers[i].interpolated = result.gaps.filled[i];
    }
  }
  return result;
}

}  // namespace ilme::markers
