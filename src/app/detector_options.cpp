#include "detector_options.hpp"

#include <QRegularExpression>

#include "cli.hpp"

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

void addDetectorOptions(QCommandLineParser& parser) {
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
}

markers::DetectorOptions detectorOptions(const QCommandLineParser& parser) {
  markers::DetectorOptions options;
  options.block_size_px = static_cast<int>(optionInt(parser, "block-size"));
  options.offset = optionDouble(parser, "offset");
  options.min_area_px2 = optionDouble(parser, "min-area");
  options.max_area_px2 = optionDouble(parser, "max-area");
  const std::string mode = optionString(parser, "threshold");
  if (mode.rfind("global:", 0) == 0) {
    bool ok = false;
    const int value = QString::fromStdString(mode.substr(7)).toInt(&ok);
    if (!ok) throw UsageError{"--threshold '" + mode + "': N in global:N must be a whole number"};
    options.threshold = markers::ThresholdMode::kGlobal;
    options.global_threshold = value;
  } else if (mode != "adaptive") {
    throw UsageError{"--threshold '" + mode + "' must be 'adaptive' or 'global:N'"};
  }
  if (parser.isSet("roi")) options.roi = parseRoi(parser);
  if (parser.isSet("thesis-centre")) options.centre = markers::CentreMethod::kThesis;
  if (Status status = options.validate(); !status) throw UsageError{status.message()};
  return options;
}

}  // namespace ilme::app
