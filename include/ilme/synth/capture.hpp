// A synthetic capture: what the helmet phone records (video with sound, sensor log) and the
// truth behind it, written to one folder (docs/formats.md "Synthetic capture folder"):
//
//   DIR/capture.mp4            H.264 + AAC, optional variable frame rate and rotation tag
//   DIR/sensors.csv            generic sensor CSV, the phone's own clock (starts lead_ms early)
//   DIR/truth/markers.csv      tracks CSV: every marker, every frame, `found` or `hidden`
//   DIR/truth/head.csv         head CSV per sensor sample, video time base
//   DIR/truth/head_frames.csv  head CSV per video frame
//   DIR/truth/capture.json     calibration times, tap times, sensor offset, seed, sizes, ...
//
// The same options give byte-identical files. Every file is written atomically; when the work
// fails or is cancelled no file of this capture is left half written.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "ilme/markers/layout.hpp"
#include "ilme/model/clip.hpp"
#include "ilme/model/progress.hpp"
#include "ilme/model/status.hpp"
#include "ilme/synth/face_renderer.hpp"
#include "ilme/synth/script.hpp"
#include "ilme/synth/sensor_log.hpp"

namespace ilme::synth {

struct CaptureOptions {
  std::uint64_t seed = 1;    // everything random (script, face, noise, sensors) follows it
  double duration_s = 10.0;  // video length, s; >= 0.5 (3.2 s covers the taps, the three
                             // calibration holds and the first hidden lower lip)
  int width = 1280;          // CODED picture size, as a phone's video setting (even); the
  int height = 720;          //   displayed image is height x width for rotation 90 / 270
  double fps = 30.0;         // frame rate (the mean rate with vfr), 5..120
  bool vfr = false;          // variable frame rate: intervals jitter +-20 %, now and then a
                             //   frame is dropped (phones in low light)
  int rotation_deg = 0;      // display-rotation tag, clockwise: 0, 90 (portrait phone), 180, 270
  int crf = 20;              // x264 quality: lower = crisper, bigger, slower; 18..23 (at 20
                             //   part of the sensor noise survives the encoder)
  std::string preset = "veryfast";            // x264 preset; ultrafast is faster, bigger, blockier
  int b_frames = 0;                           // x264 B-frames 0..4 (some phones use them)
  bool audio = true;                          // speech + taps in an AAC track
  bool sensors = true;                        // write sensors.csv and the head truth
  std::int64_t sensor_lead_ms = 500;          // the sensor log starts this long before the video
  HeadMotion head_motion = HeadMotion::slow;  // the head's script for the sensor log
  FaceRenderOptions face;  // look of the picture (width/height/seed are set from the above)
  std::filesystem::path layout_file;  // marker layout; empty = the bundled thesis-12
  Status validate() const;
};

// Sets `options` for footage with the hazards of issue 11 (face_renderer.hpp Hazards): the
// hazards themselves plus the conditions that go with them. normal: wobble 4 px / 2.5 deg, noise
// 3, exposure 12 ms, skin 80, light gradient 0.4, crf 23; hard: wobble 8 px / 4 deg, noise 5,
// exposure 16 ms, skin 95, gradient 0.6, crf 26. `none` leaves the options as they are.
void applyHazardPreset(CaptureOptions& options, Hazards hazards);
// "none", "normal", "hard" (the command line's words); nullopt for any other word.
std::optional<Hazards> hazardsFromString(const std::string& word);

// Frame times of a capture (integer ms, strictly increasing, first 0), as written to the MP4.
std::vector<std::int64_t> captureFrameTimes(const CaptureOptions& options);

struct CaptureSummary {
  std::filesystem::path folder;
  std::int64_t frames = 0;
  std::int64_t duration_ms = 0;
  int displayed_width = 0;
  int displayed_height = 0;
  std::int64_t hidden_observations = 0;  // marker-frames with state `hidden`
  std::int64_t sensor_samples = 0;
  std::int64_t video_bytes = 0;
  std::vector<CalibrationPose> calibration;
  std::vector<double> tap_times_s;
  std::string layout_name;
  double seconds = 0.0;       // wall time taken
  std::string brief() const;  // "300 frames 1280x720 @ 30 fps (10.0 s), 12 markers, ..."
};

// Renders the capture into `folder` (created if needed; existing capture files are replaced).
// Throws InputError for invalid options or an unwritable folder, CancelledError on cancel.
CaptureSummary generateCapture(const CaptureOptions& options, const std::filesystem::path& folder,
                               const Progress& progress = {});

// The layout a capture uses (options.layout_file or the bundled default).
markers::MarkerLayout captureLayout(const CaptureOptions& options);

}  // namespace ilme::synth
