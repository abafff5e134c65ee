#include "ilme/pipeline/process.hpp"

#include <chrono>
#include <memory>

#include "ilme/animation/animation_file.hpp"
#include "ilme/markers/calibrate_video.hpp"
#include "ilme/markers/calibration.hpp"
#include "ilme/markers/corrections.hpp"
#include "ilme/media/audio_track.hpp"
#include "ilme/media/video_source.hpp"
#include "ilme/model/assets.hpp"
#include "ilme/model/atomic_file.hpp"
#include "ilme/model/clip_csv.hpp"
#include "ilme/model/csv.hpp"
#include "ilme/model/track_states.hpp"
#include "ilme/pipeline/take_stream.hpp"
#include "ilme/rig/rig_profile.hpp"
#include "ilme/sensors/head_csv.hpp"
#include "ilme/sensors/readers.hpp"

namespace ilme::pipeline {

namespace fs = std::filesystem;

namespace {

std::string seconds(std::int64_t ms) { return formatFixed(static_cast<double>(ms) / 1000.0, 3); }

}  // namespace

std::optional<ProjectHead> estimateProjectHead(const Project& project,
                                               const ProjectSources& sources,
                                               const markers::Calibration& calibration,
                                               const media::AudioTrack* audio,
                                               const Progress& progress) {
  if (sources.sensors.empty()) return std::nullopt;
  sensors::ReadOptions read;
  read.format = sources.sensor_format;
  read.platform = sources.sensor_platform;
  const sensors::ImuRecording recording = sensors::readSensors(sources.sensors, read);
  return headFromRecording(
      recording, headOptionsFor(project.head, calibration.at(markers::Expression::neutral).time_ms),
      headSyncFor(project.head), audio, progress);
}

std::optional<ProjectHead> estimateProjectHead(const Project& project,
                                               const markers::Calibration& calibration,
                                               const media::AudioTrack* audio,
                                               const Progress& progress) {
  return estimateProjectHead(project, project.sources, calibration, audio, progress);
}

namespace {

std::string safeFileName(std::string name) {
  for (char& c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_' || c == '.';
    if (!ok) c = '_';
  }
  if (name.empty() || name[0] == '.') name.insert(0, "take");
  return name;
}

}  // namespace

Status ProcessOptions::validate() const {
  if (threads < 0)
    return Status::invalid("threads is " + std::to_string(threads) + "; use 0 or more");
  return Status::ok();
}

std::string TakeResult::brief() const {
  std::string text = name + ": " + seconds(start_ms) + " to " + seconds(end_ms) + " s, " +
                     std::to_string(samples) + " samples, " + std::to_string(markers_filled) +
                     " marker-frames filled, " + std::to_string(markers_lost) + " left lost";
  if (!audio.empty()) text += ", audio " + audio.filename().string();
  return text;
}

std::vector<std::string> ProcessSummary::lines() const {
  std::vector<std::string> out;
  if (!error.empty()) {
    out.push_back("failed: " + error);
    return out;
  }
  if (corrections) {
    out.push_back("corrections: " + corrections->brief());
    for (const std::string& unfit : corrections->unfit) out.push_back("  left out: " + unfit);
  }
  out.push_back("tracks: " + tracking.brief());
  out.push_back("smoothing: " + smoothing);
  if (sync) out.push_back("sync: " + sync->brief());
  if (head) {
    out.push_back("head: " + head->brief());
    for (const std::string& caution : head->cautions()) out.push_back("head: " + caution);
  }
  out.push_back("rig: " + rig.brief());
  for (const TakeResult& take : takes) out.push_back("take " + take.brief());
  out.push_back("animation: " + animation_file.string());
  for (const ProcessSummary& clip : clips) {
    out.push_back("clip " + clip.clip + ":");
    for (const std::string& line : clip.lines()) out.push_back("  " + line);
  }
  return out;
}

std::size_t ProcessSummary::failedClips() const {
  std::size_t n = 0;
  for (const ProcessSummary& clip : clips) n += clip.error.empty() ? 0 : 1;
  return n;
}

namespace {

// One clip to process: the project's own video or one of its further clips, checked.
struct ClipJob {
  std::string name;  // empty for the project's own video
  const ProjectSources* sources = nullptr;
  CutList cuts;
  media::VideoInfo video;
  fs::path out_dir;
  std::string stem;  // the animation file's name
  std::optional<fs::path> detections;
  markers::Corrections corrections;  // read up front: a bad file fails before any work
};

// The clip's corrections file, checked against the layout and the video's frame count.
markers::Corrections readClipCorrections(const ProjectSources& sources,
                                         const markers::Calibration& calibration) {
  if (!sources.corrections) return {};
  const auto frame_count =
      static_cast<std::int64_t>(media::VideoSource(sources.video).frameTimesMs().size());
  return markers::readCorrectionsCsv(*sources.corrections, calibration.layout, frame_count);
}

// Labels a clip's progress with its name, so a batch says which clip is being worked on.
Progress clipProgress(const Progress& outer, const std::string& name) {
  if (name.empty()) return outer;
  Progress p = outer;
  if (outer.on_progress) {
    p.on_progress = [outer, name](std::int64_t done, std::int64_t total, const std::string& label) {
      outer.on_progress(done, total, name + " " + label);
    };
  }
  return p;
}

// An output folder made for one clip, removed again if the clip fails before it holds a file.
class MadeFolder {
 public:
  explicit MadeFolder(const fs::path& dir) : dir_(dir), made_(!fs::exists(dir)) {
    ensureDirectory(dir);
  }
  ~MadeFolder() {
    if (!made_ || kept_) return;
    std::error_code ec;
    fs::remove(dir_ / "takes", ec);  // only when empty
    fs::remove(dir_, ec);
  }
  void keep() { kept_ = true; }

 private:
  fs::path dir_;
  bool made_ = false;
  bool kept_ = false;
};

// The frame interval of a video, ms (the smoothing margin of AnimateStream needs it).
double frameIntervalMs(const media::VideoInfo& video) {
  return video.nominal_fps > 0.0 ? 1000.0 / video.nominal_fps : 1000.0 / 30.0;
}

ProcessSummary processClip(const Project& project, const ClipJob& job,
                           const markers::Calibration& calibration, const rig::RigProfile& rig,
                           const ProcessOptions& options, const Progress& progress) {
  const auto started = std::chrono::steady_clock::now();
  ProcessSummary summary;
  summary.clip = job.name;
  summary.output_dir = job.out_dir;
  const ProjectSources& sources = *job.sources;
  const std::string where =
      job.name.empty() ? project.file.string() : project.file.string() + " clip '" + job.name + "'";

  // Head rotation first, on the video's time base: the rig maps each chunk of frames with it. The
  // audio is decoded whole only to find the sync taps in it; otherwise the takes' audio is
  // streamed into their files at the end.
  const bool with_audio = sources.audio.has_value() || job.video.has_audio;
  const fs::path audio_source = sources.audio.value_or(sources.video);
  std::optional<media::AudioTrack> audio;
  if (with_audio && !sources.sensors.empty() && headSyncFor(project.head).taps) {
    audio = media::AudioTrack::decode(audio_source);
  }
  std::optional<ProjectHead> head =
      estimateProjectHead(project, sources, calibration, audio ? &*audio : nullptr, progress);
  if (head) {
    summary.head = head->summary;
    summary.sync = head->sync;
  }
  const Clip* head_clip = head ? &head->head : nullptr;
  progress.checkCancelled();

  // Markers through the whole video, and from each tracked frame on, in chunks (take_stream.hpp):
  // gap filling, smoothing, normalization to the calibration (the thesis's order), the rig, and
  // the takes' samples. Memory stays flat however long the take is.
  MadeFolder folder(job.out_dir);
  markers::TrackVideoOptions track;
  track.threads = options.threads;
  track.detections = job.detections;
  throwIfInvalid(applyTrackingSettings(project.tracking, track.tracker), where);
  const ChannelLayout layout = tracksLayout(calibration.layout.ids());
  const std::vector<Take>& takes = job.cuts.takes;
  summary.animation_file = job.out_dir / (safeFileName(job.stem) + ".ilmeanim");
  // The 52 ARKit morph weights of buildTakes, from each chunk's bone samples (addArkitWeights looks
  // at one sample at a time, so chunks give the whole take's weights).
  AnimationFileStream animation_out(
      takes, head_clip, where, summary.animation_file,
      [](runtime::Animation& fragment) { addArkitWeights(fragment); });
  TracksCsvStream tracks_out(layout, job.out_dir / "tracks.csv");
  std::vector<MarkerStateCounts> take_counts(takes.size());
  AnimateStream animate(layout, calibration, project.filters, rig, head_clip,
                        frameIntervalMs(job.video), [&](const AnimatedChunk& chunk) {
                          tracks_out.add(chunk.tracks);
                          for (std::size_t i = 0; i < takes.size(); ++i) {
                            take_counts[i] += countStates(
                                chunk.tracks, TimeRange{takes[i].start_ms, takes[i].end_ms});
                          }
                          // Further per-take curves from chunk.face would go in here, beside the
                          // bones.
                          animation_out.add(chunk.bones);
                        });

  if (job.corrections.empty()) {
    GapFillStream gaps(layout, track.gaps, [&](Frame&& frame) { animate.push(std::move(frame)); });
    track.on_frame = [&](Frame&& frame) { gaps.push(std::move(frame)); };
    markers::TrackVideoResult tracked = markers::trackVideo(sources.video, calibration, track,
                                                            progress, project.calibration.string());
    gaps.finish();
    tracked.gaps = gaps.summary();
    for (std::size_t i = 0; i < tracked.summary.markers.size(); ++i) {
      tracked.summary.markers[i].interpolated = tracked.gaps.filled[i];
    }
    summary.tracking = tracked.summary;
  } else {
    // Corrections re-track forward and backward from each corrected frame: this clip's tracks are
    // held whole, then go through the same chunks.
    markers::CorrectedTrackResult corrected = markers::trackVideoCorrected(
        sources.video, calibration, track, job.corrections, progress, project.calibration.string());
    if (sources.corrections) summary.corrections = corrected.corrections;
    summary.tracking = corrected.tracked.summary;
    for (const Frame& frame : corrected.tracked.tracks.frames()) animate.push(frame);
  }
  animate.finish();
  summary.smoothing = animate.smoothing();
  summary.rig = animate.rigSummary();
  progress.checkCancelled();

  // Everything is computed: the takes' audio streamed into its files, then the animation, the
  // tracks and the head, each file atomically.
  std::vector<std::int64_t> audio_frames(takes.size(), 0);
  std::vector<fs::path> wavs(takes.size());
  if (with_audio && !takes.empty()) {
    ensureDirectory(job.out_dir / "takes");
    std::vector<media::AudioCut> cuts;
    for (std::size_t i = 0; i < takes.size(); ++i) {
      wavs[i] = job.out_dir / "takes" / (safeFileName(takes[i].name) + ".wav");
      cuts.push_back({takes[i].start_ms, takes[i].end_ms, wavs[i]});
    }
    if (audio) {
      for (std::size_t i = 0; i < takes.size(); ++i) {
        const media::AudioTrack cut = audio->cut(takes[i].start_ms, takes[i].end_ms);
        audio_frames[i] = cut.frameCount();
        cut.writeWav(wavs[i]);
      }
    } else {
      audio_frames = media::AudioTrack::writeWavCuts(audio_source, cuts);
    }
  }
  animation_out.finish();
  tracks_out.commit();
  if (head) sensors::writeHeadCsv(head->head, job.out_dir / "head.csv");
  folder.keep();
  for (std::size_t i = 0; i < takes.size(); ++i) {
    TakeResult result;
    result.name = takes[i].name;
    result.start_ms = takes[i].start_ms;
    result.end_ms = takes[i].end_ms;
    result.samples = animation_out.samples(i);
    result.markers_lost = take_counts[i].lost;
    result.markers_filled = take_counts[i].interpolated;
    if (with_audio) {
      result.audio = wavs[i];
      result.audio_frames = audio_frames[i];
    }
    summary.takes.push_back(std::move(result));
  }

  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace

fs::path defaultOutputFolder(const Project& project) {
  if (!project.output_dir.empty()) return project.output_dir;
  return project.file.parent_path() / (project.file.stem().string() + "-out");
}

namespace {

// The name of the animation file of the project's own video, before safeFileName.
std::string animationStem(const Project& project) {
  return project.name.empty() ? project.file.stem().string() : project.name;
}

}  // namespace

fs::path defaultAnimationFile(const Project& project) {
  return defaultOutputFolder(project) / (safeFileName(animationStem(project)) + ".ilmeanim");
}

ProcessSummary processProject(const Project& project, const ProcessOptions& options,
                              const Progress& progress) {
  throwIfInvalid(options.validate(), "process");
  const auto started = std::chrono::steady_clock::now();

  // Every input of every clip is checked before any work: the calibration, the rig, each video
  // (its size against the calibration's) and each cut list.
  const std::string calibration_source = project.calibration.string();
  const markers::Calibration calibration = markers::readCalibration(project.calibration);
  const fs::path rig_path = project.rig.empty() ? assetPath("rigs/default.json") : project.rig;
  const rig::RigProfile rig = rig::readRigProfile(rig_path);
  rig.requireMarkers(calibration.layout.ids(), rig_path.string());

  const fs::path out_dir =
      options.output_dir.empty() ? defaultOutputFolder(project) : options.output_dir;

  std::vector<ClipJob> jobs;
  {
    ClipJob own;
    own.sources = &project.sources;
    own.video = media::VideoSource(project.sources.video).info();
    markers::checkVideoSize(calibration, own.video.width, own.video.height, calibration_source,
                            project.sources.video.string());
    own.cuts = resolveCuts(project, own.video.nominal_fps, own.video.duration_ms);
    own.out_dir = out_dir;
    own.stem = animationStem(project);
    own.detections = options.detections;
    own.corrections = readClipCorrections(project.sources, calibration);
    jobs.push_back(std::move(own));
  }
  for (const ProjectClip& clip : project.clips) {
    ClipJob job;
    job.name = clip.name;
    job.sources = &clip.sources;
    job.video = media::VideoSource(clip.sources.video).info();
    markers::checkVideoSize(calibration, job.video.width, job.video.height, calibration_source,
                            clip.sources.video.string());
    job.cuts = resolveCuts(clip, project.file.string() + " clip '" + clip.name + "'",
                           job.video.nominal_fps, job.video.duration_ms);
    job.out_dir = out_dir / "clips" / safeFileName(clip.name);
    job.stem = clip.name;
    job.corrections = readClipCorrections(clip.sources, calibration);
    jobs.push_back(std::move(job));
  }

  // The project's own video first; a further clip that fails is reported and the batch goes on.
  ProcessSummary summary = processClip(project, jobs.front(), calibration, rig, options, progress);
  for (std::size_t i = 1; i < jobs.size(); ++i) {
    try {
      summary.clips.push_back(processClip(project, jobs[i], calibration, rig, options,
                                          clipProgress(progress, jobs[i].name)));
    } catch (const CancelledError&) {
      throw;
    } catch (const std::exception& e) {
      ProcessSummary failed;
      failed.clip = jobs[i].name;
      failed.output_dir = jobs[i].out_dir;
      failed.error = e.what();
      summary.clips.push_back(std::move(failed));
    }
  }
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace ilme::pipeline
