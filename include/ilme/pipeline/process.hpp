// `ilme process`: every take of a project, with no user action (thesis §3.1: clips that share a
// calibration and a rig need none).
//
// Steps, all on the video's time base:
//  1. the cut list is resolved against the video (takes within it, no overlaps);
//  2. markers are detected and tracked through the video with the project's calibration, lost
//     spans filled (markers/calibrate_video.hpp);
//  3. head rotation from the sensor logs (if any), synced to the video by the tap gesture or the
//     project's offset, zeroed at the calibration's neutral time (sensors/head.hpp);
//  4. marker tracks smoothed (the project's smoothing) and normalized to the calibration
//     (filters/face_normalize.hpp);
//  5. mapped onto the rig's bones through ControlSticks and bone scales (rig/mapping.hpp);
//     steps 3 to 6 are pipeline/animate.hpp's, which the studio runs too;
//  6. cut into takes and written as one animation file, with each take's audio as a WAV that
//     starts on the take's first sample (sample-exact).
// Files in the output folder: NAME.ilmeanim, tracks.csv, head.csv (with sensors), takes/TAKE.wav,
// each written atomically. The project's further clips (a shoot's other recordings, `clips` in
// the project file) go through the same steps with the same calibration, rig and settings, each
// into clips/CLIP/ (CLIP.ilmeanim, ...): a batch with no user action. Every clip's inputs are
// checked before any work; a clip that fails later is reported and the others still run.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ilme/filters/face_normalize.hpp"
#include "ilme/markers/calibration.hpp"
#include "ilme/markers/corrections.hpp"
#include "ilme/markers/tracker.hpp"
#include "ilme/media/audio_track.hpp"
#include "ilme/model/progress.hpp"
#include "ilme/pipeline/animate.hpp"
#include "ilme/pipeline/project.hpp"
#include "ilme/rig/mapping.hpp"
#include "ilme/sensors/head.hpp"
#include "ilme/sensors/sync.hpp"

namespace ilme::pipeline {

struct ProcessOptions {
  std::filesystem::path output_dir;  // empty = the project's `output`, else beside the project
  int threads = 0;                   // detection threads; 0 = all cores
  // A detections CSV of the project's video (`ilme detect`) to track from instead of decoding.
  std::optional<std::filesystem::path> detections;
  Status validate() const;
};

struct TakeResult {
  std::string name;
  std::int64_t start_ms = 0;
  std::int64_t end_ms = 0;
  std::int64_t samples = 0;         // animation samples (video frames in the take)
  std::int64_t markers_lost = 0;    // marker-frames tracked as lost in the take (before filling)
  std::int64_t markers_filled = 0;  // marker-frames filled by interpolation in the take
  std::filesystem::path audio;      // the take's WAV (empty when the video has no audio)
  std::int64_t audio_frames = 0;
  std::string brief() const;
};

struct ProcessSummary {
  std::string clip;   // empty for the project's own video, else the further clip's name
  std::string error;  // a further clip that failed: why (nothing of it was written)
  std::filesystem::path output_dir;
  std::filesystem::path animation_file;
  std::vector<TakeResult> takes;
  markers::TrackSummary tracking;
  std::optional<markers::RetrackSummary> corrections;  // when the clip has a corrections file
  std::optional<sensors::HeadSummary> head;
  std::optional<sensors::SyncResult> sync;
  rig::RigMappingSummary rig;
  std::string smoothing;              // the filter chain used on the marker tracks
  double seconds = 0.0;               // the project's: the whole batch
  std::vector<ProcessSummary> clips;  // the project's further clips, in order
  // One line per step ("tracks: ...", "head: ...", "take hello: ..."), then each further clip's
  // lines indented under "clip NAME:".
  std::vector<std::string> lines() const;
  // The further clips that failed.
  std::size_t failedClips() const;
};

// The head rotation of one of the project's recordings on its video's time base (step 3 above):
// its sensor logs read, synced to the video (the tap gesture in `audio`, else the project's
// offset; a camera's own telemetry needs none) and zeroed at the calibration's neutral time
// (pipeline/animate.hpp). nullopt when the recording has no sensor logs. `audio` is the
// recording's audio (null: sync by the offset only). Throws InputError naming the sensor file for
// an unreadable log.
std::optional<ProjectHead> estimateProjectHead(const Project& project,
                                               const ProjectSources& sources,
                                               const markers::Calibration& calibration,
                                               const media::AudioTrack* audio,
                                               const Progress& progress = {});
// The same for the project's own video (`project.sources`).
std::optional<ProjectHead> estimateProjectHead(const Project& project,
                                               const markers::Calibration& calibration,
                                               const media::AudioTrack* audio,
                                               const Progress& progress = {});

// Where processProject writes when ProcessOptions::output_dir is empty: the project's `output`,
// else STEM-out beside the project file.
std::filesystem::path defaultOutputFolder(const Project& project);
// The animation file processProject writes there for the project's own video: NAME.ilmeanim
// (the project's name, else the file's stem, with unsafe characters made `_`).
std::filesystem::path defaultAnimationFile(const Project& project);

// Throws InputError naming the file and what is wrong (a calibration from another video size, a
// rig naming a marker the layout does not have, a cut beyond the end of the video, overlapping
// takes, ...), for any clip, before any work. On failure or cancel, files already in the output
// folder stay as they were (clips finished before a cancel keep their new files).
ProcessSummary processProject(const Project& project, const ProcessOptions& options = {},
                              const Progress& progress = {});

}  // namespace ilme::pipeline
