// `ilme track VIDEO --calibration calibration.json -o tracks.csv`: every marker in every frame
// (thesis §7), gaps filled (§3.2.2).
#include <cmath>

#include "cli.hpp"
#include "commands.hpp"
#include "ilme/markers/calibrate_video.hpp"
#include "ilme/markers/corrections.hpp"
#include "ilme/media/video_source.hpp"
#include "ilme/model/clip_csv.hpp"

namespace ilme::app {

int runTrack(const QStringList& args) {
  QCommandLineParser parser;
  setupParser(parser,
              "Track every marker of a calibration through a video and write the tracks CSV "
              "(docs/formats.md): per frame and marker x, y, area and found / lost / "
              "interpolated. Detects with the calibration's threshold parameters, or reads a "
              "detections CSV made by 'ilme detect'. See docs/tracking.md for tuning.");
  parser.addPositionalArgument("VIDEO", "the recording");
  parser.addOption({"calibration", "calibration file made by 'ilme calibrate'", "FILE"});
  parser.addOption({{"o", "output"}, "tracks CSV to write", "FILE"});
  parser.addOption(
      {"detections", "detections CSV of this video ('ilme detect'): skip detection", "FILE"});
  parser.addOption({"threads", "detection threads (default: all cores)", "N", "0"});
  parser.addOption({"method",
                    "'optimal' (default: prediction, plausibility checks, one assignment for all "
                    "markers) or 'thesis' (the thesis's weight (3.2) and greedy loop)",
                    "NAME", "optimal"});
  parser.addOption({"max-move",
                    "largest move of a marker between frames, pixels at 720p (default 75, scaled "
                    "with the resolution)",
                    "PX", "75"});
  parser.addOption({"tune",
                    "a tracker setting, NAME=VALUE, repeatable (max_area_ratio, min_luma_ratio, "
                    "lost_cost, envelope_margin_face, ...; docs/tracking.md \"Tuning\")",
                    "NAME=VALUE"});
  parser.addOption(
      {"corrections",
       "corrections CSV (frame,marker,x,y,state; docs/formats.md): those marker-frames "
       "exactly as given, re-tracked from each until the track rejoins",
       "FILE"});
  parser.addOption({"full-frame",
                    "detect in every whole frame (on --threads workers) instead of only in "
                    "windows around the markers' predicted positions (default: windows, with a "
                    "full-frame pass on the first frame, after a loss and every "
                    "--full-frame-every frames)"});
  parser.addOption(
      {"full-frame-every",
       "windowed detection: a full-frame pass every N frames (0: about once a second of video)",
       "N", "0"});
  parser.addOption({"no-gap-fill", "leave lost spans `lost` instead of interpolating them"});
  parser.addOption(
      {"max-gap", "longest lost span to interpolate, seconds (default 0 = any)", "S", "0"});
  if (auto done = parseArguments(parser, args)) return *done;

  return runGuarded("track", [&] {
    const QStringList positional = requirePositional(parser, 1, "one VIDEO");
    if (!parser.isSet("calibration")) {
      throw UsageError{"--calibration FILE is required (make one with 'ilme calibrate')"};
    }
    if (!parser.isSet("output")) throw UsageError{"-o FILE (the tracks CSV) is required"};
    markers::TrackVideoOptions options;
    options.threads = static_cast<int>(optionInt(parser, "threads"));
    if (options.threads < 0) throw UsageError{"--threads must be >= 0"};
    const std::string method = optionString(parser, "method");
    if (method == "thesis") {
      options.tracker.method = markers::AssignmentMethod::thesis;
    } else if (method != "optimal") {
      throw UsageError{"--method '" + method + "' must be 'optimal' or 'thesis'"};
    }
    options.tracker.max_move_px_at_720p = optionDouble(parser, "max-move");
    for (const QString& entry : parser.values("tune")) {
      const qsizetype eq = entry.indexOf('=');
      bool ok = false;
      const double value = eq > 0 ? entry.mid(eq + 1).toDouble(&ok) : 0.0;
      if (!ok) throw UsageError{"--tune '" + entry.toStdString() + "' must be NAME=NUMBER"};
      if (Status status = options.tracker.set(entry.left(eq).toStdString(), value); !status) {
        throw UsageError{"--tune: " + status.message()};
      }
    }
    options.windowed = !parser.isSet("full-frame");
    options.full_frame_every = static_cast<int>(optionInt(parser, "full-frame-every"));
    if (options.full_frame_every < 0) {
      throw UsageError{"--full-frame-every must be 0 (once a second) or a number of frames >= 1"};
    }
    options.fill_gaps = !parser.isSet("no-gap-fill");
    options.gaps.max_gap_ms =
        static_cast<std::int64_t>(std::llround(optionDouble(parser, "max-gap") * 1000.0));
    if (Status status = options.tracker.validate(); !status) throw UsageError{status.message()};
    if (parser.isSet("detections")) options.detections = optionPath(parser, "detections");

    const std::filesystem::path video = positional.at(0).toStdString();
    const std::filesystem::path calibration_file = optionPath(parser, "calibration");
    const std::filesystem::path output = optionPath(parser, "output");
    const markers::Calibration calibration = markers::readCalibration(calibration_file);
    markers::Corrections corrections;
    if (parser.isSet("corrections")) {
      // Every frame of the video may be corrected: its frame count bounds the file's frames.
      const std::int64_t frame_count =
          static_cast<std::int64_t>(media::VideoSource(video).frameTimesMs().size());
      corrections = markers::readCorrectionsCsv(optionPath(parser, "corrections"),
                                                calibration.layout, frame_count);
    }
    ProgressLine line("ilme track");
    const markers::CorrectedTrackResult corrected = markers::trackVideoCorrected(
        video, calibration, options, corrections, line.progress(), calibration_file.string());
    const markers::TrackVideoResult& result = corrected.tracked;
    writeTracksCsv(result.tracks, output);
    line.finish();
    if (parser.isSet("corrections")) {
      say("corrections: " + corrected.corrections.brief());
      for (const std::string& unfit : corrected.corrections.unfit) say("  left out: " + unfit);
    }
    say("track: " + result.summary.brief());
    std::string per_marker = result.summary.perMarker();
    if (!per_marker.empty() && per_marker.back() == '\n') per_marker.pop_back();
    say(per_marker);
    say("wrote " + output.string());
    return kExitOk;
  });
}

}  // namespace ilme::app
