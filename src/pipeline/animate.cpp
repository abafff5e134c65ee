#include "ilme/pipeline/animate.hpp"

#include <stdexcept>

#include "ilme/filters/moving_average.hpp"
#include "ilme/filters/one_euro.hpp"
#include "ilme/model/clip_csv.hpp"
#include "ilme/model/csv.hpp"

namespace ilme::pipeline {

namespace {

std::string seconds(std::int64_t ms) { return formatFixed(static_cast<double>(ms) / 1000.0, 3); }

}  // namespace

std::shared_ptr<const IFilter> markerSmoothingFilter(const MarkerFilterSettings& settings,
                                                     const ChannelLayout& tracks_layout) {
  std::vector<std::string> positions;
  for (const std::string& marker : trackMarkers(tracks_layout)) {
    positions.push_back(marker + ".x");
    positions.push_back(marker + ".y");
  }
  switch (settings.smoothing) {
    case Smoothing::moving_average: {
      filters::MovingAverageOptions options;
      options.window_size = settings.moving_average_window;
      options.channels = positions;
      return std::make_shared<filters::MovingAverageFilter>(options);
    }
    case Smoothing::one_euro: {
      filters::OneEuroOptions options;
      options.min_cutoff_hz = settings.one_euro_min_cutoff_hz;
      options.beta = settings.one_euro_beta;
      options.channels = positions;
      return std::make_shared<filters::OneEuroFilter>(options);
    }
    case Smoothing::none:
      break;
  }
  return nullptr;
}

filters::FaceNormalizeOptions normalizeOptionsFor(const markers::Calibration& calibration) {
  using markers::Expression;
  filters::FaceNormalizeOptions options;
  options.control_markers = calibration.layout.control_markers;
  for (std::size_t i = 0; i < calibration.layout.size(); ++i) {
    filters::MarkerExpressions e;
    const auto& n = calibration.marker(Expression::neutral, i);
    const auto& lo = calibration.marker(Expression::min, i);
    const auto& hi = calibration.marker(Expression::max, i);
    e.neutral_px = {n.x, n.y};
    e.min_px = {lo.x, lo.y};
    e.max_px = {hi.x, hi.y};
    options.calibration[calibration.layout.markers[i].id] = e;
  }
  return options;
}

namespace {

// `clip` through `filter` (none: a copy), as Clip::filter does, without copying the clip first
// (the studio runs this on whole takes: an hour at 60 fps is about 100 MB per clip).
Clip filtered(const Clip& clip, const IFilter* filter) {
  if (filter == nullptr) return clip;
  std::vector<Frame> frames = filter->run(clip.frames(), clip.channels());
  if (frames.size() != clip.size()) {
    throw std::logic_error("filter " + filter->name() + " changed the frame count");
  }
  Clip out(clip.channels());
  out.reserve(frames.size());
  for (Frame& frame : frames) out.append(std::move(frame));
  return out;
}

}  // namespace

Clip smoothTracks(const Clip& tracks, const MarkerFilterSettings& smoothing) {
  if (tracks.empty()) return tracks;
  return filtered(tracks, markerSmoothingFilter(smoothing, tracks.channels()).get());
}

FaceAnimation animateTracks(const Clip& tracks, const markers::Calibration& calibration,
                            const MarkerFilterSettings& smoothing, const rig::RigProfile& rig,
                            const Clip* head) {
  FaceAnimation out;
  const auto filter = markerSmoothingFilter(smoothing, tracks.channels());
  if (filter) out.smoothing = filter->name();
  out.smoothed = filtered(tracks, filter.get());
  const filters::FaceNormalizeFilter normalize(normalizeOptionsFor(calibration));
  out.face = filtered(out.smoothed, &normalize);
  out.mapped = rig::mapToBones(rig, out.face, head);
  return out;
}

animation::AnimationBuild buildTakes(const Clip& bones, const std::vector<Take>& takes,
                                     const Clip* head, const std::string& where,
                                     std::vector<Clip>* slices) {
  std::vector<Clip> cut;
  cut.reserve(takes.size());
  for (const Take& take : takes) {
    cut.push_back(bones.slice(take.start_ms, take.end_ms));
    if (cut.back().empty()) {
      throw InputError(where + ": take '" + take.name + "' (" + seconds(take.start_ms) + " to " +
                       seconds(take.end_ms) + " s) holds no video frame; widen it");
    }
  }
  std::vector<animation::TakeSource> sources;
  for (std::size_t i = 0; i < takes.size(); ++i) {
    sources.push_back({takes[i].name, takes[i].start_ms, &cut[i], head});
  }
  animation::AnimationBuild built = animation::buildAnimation(sources);
  addArkitWeights(built.animation);
  if (slices != nullptr) *slices = std::move(cut);
  return built;
}

ProjectHead headFromRecording(const sensors::ImuRecording& recording, sensors::HeadOptions options,
                              const HeadSync& sync, const media::AudioTrack* audio,
                              const Progress& progress) {
  ProjectHead step;
  double offset_ms = sync.offset_ms;
  if (recording.clock_is_video) {
    step.camera_clock = true;
    offset_ms = 0.0;  // the camera logged its own telemetry: one clock
  } else if (sync.taps && audio != nullptr) {
    sensors::SyncOptions tap_sync;
    tap_sync.fallback_offset_ms = offset_ms;
    step.sync = sensors::estimateSyncOffset(recording.samples, audio->samples,
                                            audio->sample_rate_hz, tap_sync);
    offset_ms = step.sync->offset_ms;
  }
  options.offset_ms = offset_ms;
  sensors::HeadResult result = sensors::estimateHead(recording, options, progress);
  step.head = std::move(result.head);
  step.summary = result.summary;
  return step;
}

sensors::HeadOptions headOptionsFor(const HeadSettings& settings, std::int64_t neutral_ms) {
  sensors::HeadOptions options;
  options.mode = settings.mode;
  if (!settings.mounting.empty()) options.mounting = sensors::mountingFromString(settings.mounting);
  options.fusion.gyro_delay_s = settings.gyro_delay_ms / 1000.0;
  options.neutral_s = static_cast<double>(neutral_ms) / 1000.0;
  return options;
}

HeadSync headSyncFor(const HeadSettings& settings) {
  HeadSync sync;
  sync.taps = settings.sync == SyncMode::automatic;
  sync.offset_ms = static_cast<double>(settings.offset_ms);
  return sync;
}

}  // namespace ilme::pipeline
