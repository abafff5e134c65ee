// `ilme detect VIDEO -o detections.csv`: every marker candidate of every frame (thesis §6).
#include "cli.hpp"
#include "commands.hpp"
#include "detector_options.hpp"
#include "ilme/markers/detect_video.hpp"

namespace ilme::app {

int runDetect(const QStringList& args) {
  QCommandLineParser parser;
  setupParser(parser,
              "Find the bright marker candidates in every frame of a video and write them to a "
              "detections CSV (docs/formats.md), so tracking can be re-run without decoding.");
  parser.addPositionalArgument("VIDEO", "the recording (MP4, MOV or MKV; H.264 or HEVC)");
  parser.addOption({{"o", "output"}, "detections CSV to write", "FILE"});
  parser.addOption({"threads", "detection threads (default: all cores)", "N", "0"});
  addDetectorOptions(parser);
  parser.addOption(
      {"allow-truncated", "keep the frames of a file cut short mid-stream instead of failing"});
  if (auto done = parseArguments(parser, args)) return *done;

  return runGuarded("detect", [&] {
    const QStringList positional = requirePositional(parser, 1, "one VIDEO");
    if (!parser.isSet("output")) throw UsageError{"-o FILE (the detections CSV) is required"};
    markers::DetectVideoOptions options;
    options.threads = static_cast<int>(optionInt(parser, "threads"));
    options.detector = detectorOptions(parser);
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
