// `ilme detect VIDEO -o detections.csv`: every marker candidate of every frame (thesis §6).
#include <QRegularExpression>

#include "cli.hpp"
#include "commands.hpp"
#include "ilme/markers/detect_video.hpp"

namespace ilme::app {

namespace {

markers::RegionOfInterest parseRoi(const QCommandLineParser& parser) {
  static const QRegularExpression pattern("^(\\d+),(\\d+),(\\d+),(\\d+)$");
  const auto match = pattern.match(parser.value("roi"));
  if (!match.hasMatch()) {
    throw UsageError{"--roi '" + parser.value("roi").toStdString() +
                     "' must be x,y,width,height in pixels of the displayed image, e.g. "
                     "200,100,880,600"};
  }
  return {match.captured(1).toInt(), match.captured(2).toInt(), match.captured(3).toInt(),
          match.captured(4).toInt()};
}

}  // namespace

int runDetect(const QStringList& args) {
  QCommandLineParser parser;
  setupParser(parser,
              "Find the bright marker candidates in every frame of a video and write them to a "
              "detections CSV (docs/formats.md), so tracking can be re-run without decoding.");
  parser.addPositionalArgument("VIDEO", "the recording (MP4, MOV or MKV; H.264 or HEVC)");
  parser.addOption({{"o", "output"}, "detections CSV to write", "FILE"});
  parser.addOption({"threads", "detection threads (default: all cores)", "N", "0"});
  parser.addOption({"block-size",
                    "adaptive threshold window, odd pixels (default 41; at least twice the "
                    "largest marker)",
                    "PX", "41"});
  parser.addOption({"offset",
                    "adaptive threshold: how far above the local mean a marker is, luma 0-255 "
                    "(default 30; lower finds dimmer markers)",
                    "LUMA", "30"});
  parser.addOption({"threshold",
                    "'adaptive' (default) or 'global:N' for one fixed luma threshold N", "MODE",
                    "adaptive"});
  parser.addOption({"min-area",
                    "smallest region kept, pixels² at 720p, scaled with the resolution "
                    "(default 25)",
                    "PX2", "25"});
  parser.addOption(
      {"max-area", "largest region kept, pixels² at 720p (default 0 = no limit)", "PX2", "0"});
  parser.addOption(
      {"roi", "only look inside x,y,width,height (displayed-image pixels)", "X,Y,W,H"});
  parser.addOption({"thesis-centre",
                    "report the thesis's position (largest x, middle row) instead of the "
                    "intensity-weighted centre"});
  parser.addOption(
      {"allow-truncated", "keep the frames of a file cut short mid-stream instead of failing"});
  if (auto done = parseArguments(parser, args)) return *done;

  return runGuarded("detect", [&] {
    const QStringList positional = requirePositional(parser, 1, "one VIDEO");
    if (!parser.isSet("output")) throw UsageError{"-o FILE (the detections CSV) is required"};
    markers::DetectVideoOptions options;
    options.threads = static_cast<int>(optionInt(parser, "threads"));
    options.detector.block_size_px = static_cast<int>(optionInt(parser, "block-size"));
    options.detector.offset = optionDouble(parser, "offset");
    options.detector.min_area_px2 = optionDouble(parser, "min-area");
    options.detector.max_area_px2 = optionDouble(parser, "max-area");
    const std::string mode = optionString(parser, "threshold");
    if (mode.rfind("global:", 0) == 0) {
      bool ok = false;
      const int value = QString::fromStdString(mode.substr(7)).toInt(&ok);
      if (!ok) throw UsageError{"--threshold '" + mode + "': N in global:N must be a whole number"};
      options.detector.threshold = markers::ThresholdMode::kGlobal;
      options.detector.global_threshold = value;
    } else if (mode != "adaptive") {
      throw UsageError{"--threshold '" + mode + "' must be 'adaptive' or 'global:N'"};
    }
    if (parser.isSet("roi")) options.detector.roi = parseRoi(parser);
    if (parser.isSet("thesis-centre")) options.detector.centre = markers::CentreMethod::kThesis;
    options.allow_truncated = parser.isSet("allow-truncated");
    if (Status status = options.validate(); !status) throw UsageError{status.message()};

    const std::filesystem::path video = positional.at(0).toStdString();
    const std::filesystem::path output = optionPath(parser, "output");
    ProgressLine line("ilme detect");
    const markers::DetectVideoSummary summary =
        markers::detectVideoToCsv(video, output, options, line.progress());
    line.finish();
    say("detect: " + summary.brief());
    say("wrote " + output.string());
    return kExitOk;
  });
}

}  // namespace ilme::app
