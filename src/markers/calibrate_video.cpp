#include "ilme/markers/calibrate_video.hpp"

#include <cmath>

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
  for (Expression e : kExpressions) {
    const std::size_t k = static_cast<std::size_t>(e);
    const media::VideoFrame frame = source.frameAt(options.times_ms[k]);
    input.frames[k].time_ms = frame.time_ms;
    input.frames[k].candidates = detector.detect(frame);
  }
  return calibrate(input, options.calibrate);
}

TrackVideoResult trackVideo(const std::filesystem::path& video, const Calibration& calibration,
                            const TrackVideoOptions& options, const Progress& progress,
                            const std::string& calibration_source) {
  TrackVideoResult result;
  std::int64_t total = 0;
  {
    media::VideoSource source(video);
    checkVideoSize(calibration, source.info().width, source.info().height, calibration_source,
                   video.string());
    total = source.info().frame_count_estimate;
  }
  // Frames are tracked as they arrive, so memory stays flat however long the video is.
  Tracker tracker(calibration, options.tracker);
  const std::vector<std::string> ids = calibration.layout.ids();
  result.tracks = Clip(tracksLayout(ids));
  std::int64_t count = 0;
  auto track = [&](const FrameCandidates& frame) {
    if (!result.tracks.empty() && frame.time_ms <= result.tracks.endMs()) {
      throw InputError("frame " + std::to_string(frame.frame) + " at " +
                       std::to_string(frame.time_ms) +
                       " ms does not come after the previous "
                       "frame's " +
                       std::to_string(result.tracks.endMs()) + " ms; detect again from the video");
    }
    const auto& obs = tracker.update(frame);
    Frame out(frame.time_ms, ids.size() * 3);
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const ValueState state = obs[i].found ? ValueState::observed : ValueState::lost;
      out.set(i * 3, obs[i].x, state);
      out.set(i * 3 + 1, obs[i].y, state);
      out.set(i * 3 + 2, obs[i].area_px2, state);
      out.confidence.push_back(static_cast<float>(obs[i].confidence));
    }
    result.tracks.append(std::move(out));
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
  progress.report(count, count, "track");
  result.summary = tracker.summary();
  if (options.fill_gaps) {
    result.gaps = fillGaps(result.tracks, options.gaps);
    for (std::size_t i = 0; i < result.summary.markers.size(); ++i) {
      result.summary.markers[i].interpolated = result.gaps.filled[i];
    }
  }
  return result;
}

}  // namespace ilme::markers
