// The steps from marker tracks (and head rotation) to animation, one composition for `ilme process`
// and the studio (thesis §3.5, §9, §10): what the studio previews is what batch processing writes.
//
//   tracks --smoothing (the project's)--> smoothed --FaceNormalize (calibration)--> face
//   face + head --rig (ControlSticks x bone scales)--> bones --cut into takes--> animation
//
// and, for the head, a sensor recording --sync (taps or offset)--> --estimateHead--> head clip on
// the video's time base (process, the studio's head loader and `ilme head`).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ilme/animation/animation_file.hpp"
#include "ilme/export/text_formats.hpp"
#include "ilme/filters/face_normalize.hpp"
#include "ilme/markers/calibration.hpp"
#include "ilme/media/audio_track.hpp"
#include "ilme/model/clip.hpp"
#include "ilme/model/progress.hpp"
#include "ilme/pipeline/cut_list.hpp"
#include "ilme/pipeline/project.hpp"
#include "ilme/rig/mapping.hpp"
#include "ilme/rig/rig_profile.hpp"
#include "ilme/sensors/head.hpp"
#include "ilme/sensors/imu_sample.hpp"
#include "ilme/sensors/sync.hpp"

namespace ilme::pipeline {

// The project's marker smoothing as a filter over the x and y channels of a tracks clip (its
// `MARKER.x`, `MARKER.y`; areas untouched); nullptr for Smoothing::none.
std::shared_ptr<const IFilter> markerSmoothingFilter(const MarkerFilterSettings& settings,
                                                     const ChannelLayout& tracks_layout);
// FaceNormalize's options from a calibration: its control marker(s) and every marker's neutral,
// min and max positions.
filters::FaceNormalizeOptions normalizeOptionsFor(const markers::Calibration& calibration);

// The tracks after the smoothing (pixels; the same clip for Smoothing::none).
Clip smoothTracks(const Clip& tracks, const MarkerFilterSettings& smoothing);

struct FaceAnimation {
  Clip smoothed;                   // the tracks after the smoothing, pixels
  Clip face;                       // smoothed and normalized to the calibration
  rig::RigMapping mapped;          // the rig's bone channels on the tracks' times, and a summary
  std::string smoothing = "none";  // the smoothing filter's name
};

// Smoothing, normalization and the rig, in the thesis's order. `head` (yaw_deg, pitch_deg,
// roll_deg on the video's time base) drives the rig's head bones; null leaves them at rest.
// Throws InputError for a calibration whose min and max show no motion of a marker or a rig naming
// a marker the tracks lack.
FaceAnimation animateTracks(const Clip& tracks, const markers::Calibration& calibration,
                            const MarkerFilterSettings& smoothing, const rig::RigProfile& rig,
                            const Clip* head);

// The bones cut into these takes, as one animation (the head rotation, if given, carried into each
// take) with the 52 ARKit morph weights of addArkitWeights(). `where` names the recording in
// messages: a take that holds no frame is refused ("widen it"). `slices` receives each take's bone
// clip (process counts them).
animation::AnimationBuild buildTakes(const Clip& bones, const std::vector<Take>& takes,
                                     const Clip* head, const std::string& where,
                                     std::vector<Clip>* slices = nullptr);

// Adds to every take the 52 ARKit blendshape curves the Live Link export computes from the bones
// (exporter::liveLinkValues with `options`; names in Live Link's column order, "EyeBlinkLeft" ...
// "TongueOut") as the animation's morph weights (.ilmeanim version 2), so a game playing the file
// with the runtime library can drive a character's ARKit morph targets without re-deriving them.
// An animation that already has morph targets is left as it is.
void addArkitWeights(runtime::Animation& animation, const exporter::LiveLinkOptions& options = {});

// How a sensor recording is put on the video's time base.
struct HeadSync {
  // Look for the tap gesture in the audio (sensors/sync.hpp), falling back to offset_ms; false
  // (or no audio) uses offset_ms as it is.
  bool taps = true;
  double offset_ms = 0.0;  // the sensor log started this long before the video
};

struct ProjectHead {
  Clip head;  // yaw_deg, pitch_deg, roll_deg, qw, qx, qy, qz (sensors/head.hpp)
  sensors::HeadSummary summary;
  std::optional<sensors::SyncResult> sync;  // when the taps were looked for
  bool camera_clock = false;                // the camera logged its own telemetry: no sync
};

// A recording's head rotation on the video's time base: synced (a camera's own telemetry needs
// none; else the taps in `audio` when asked, else the offset), then sensors::estimateHead with
// `options` (its offset_ms is set here).
ProjectHead headFromRecording(const sensors::ImuRecording& recording, sensors::HeadOptions options,
                              const HeadSync& sync, const media::AudioTrack* audio,
                              const Progress& progress = {});

// The head options and sync of a project's head settings; `neutral_ms` is the calibration's
// neutral time (it becomes yaw = pitch = roll = 0).
sensors::HeadOptions headOptionsFor(const HeadSettings& settings, std::int64_t neutral_ms);
HeadSync headSyncFor(const HeadSettings& settings);

}  // namespace ilme::pipeline
