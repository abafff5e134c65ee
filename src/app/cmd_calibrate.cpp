// `ilme calibrate VIDEO --neutral T --min T --max T -o calibration.json`: the three calibration
// expressions (thesis §4) detected, identified and stored.
#include <QRegularExpression>
#include <cmath>
#include <cstdio>

#include "cli.hpp"
#include "commands.hpp"
#include "detector_options.hpp"
#include "ilme/markers/calibrate_video.hpp"

namespace ilme::app {

namespace {

std::int64_t timeMs(const QCommandLineParser& parser, const QString& name) {
  if (!parser.isSet(name)) {
    throw UsageError{"--" + name.toStdString() +
                     " T is required: the time in seconds of the frame showing the '" +
                     name.toStdString() + "' expression"};
  }
  const double seconds = optionDouble(parser, name);
  return static_cast<std::int64_t>(std::llround(seconds * 1000.0));
}

std::string fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

}  // namespace

int runCalibrate(const QStringList& args) {
  QCommandLineParser parser;
  setupParser(parser,
              "Calibrate tracking on three expressions of the actor (thesis §4): the frames shown "
              "at the neutral, minimum and maximum times are detected and identified, and each "
              "marker's position and area are stored with the threshold parameters, the layout "
              "and the video's size (docs/formats.md, \"Calibration file\").");
  parser.addPositionalArgument("VIDEO", "the recording with the three expressions");
  parser.addOption({{"o", "output"}, "calibration file to write (JSON)", "FILE"});
  parser.addOption({"neutral", "time of the neutral (rest) expression, seconds", "T"});
  parser.addOption({"min", "time of the minimum expression (all markers pulled in), seconds", "T"});
  parser.addOption(
      {"max", "time of the maximum expression (all markers pushed out), seconds", "T"});
  parser.addOption({"layout", "marker layout file (default: the bundled thesis-12)", "FILE"});
  parser.addOption({"markers",
                    "positions given by hand, JSON: {\"max\": {\"lip_lower\": [x, y]}, ...} "
                    "(displayed-image pixels; optional area as a third number)",
                    "FILE"});
  parser.addOption({"mirror",
                    "whether the image shows the actor mirrored (a front camera's preview): "
                    "no (default), yes, or auto (asymmetric layouts only)",
                    "MODE", "no"});
  addDetectorOptions(parser);
  if (auto done = parseArguments(parser, args)) return *done;

  return runGuarded("calibrate", [&] {
    const QStringList positional = requirePositional(parser, 1, "one VIDEO");
    if (!parser.isSet("output")) throw UsageError{"-o FILE (the calibration file) is required"};
    markers::CalibrateVideoOptions options;
    options.times_ms = {timeMs(parser, "neutral"), timeMs(parser, "min"), timeMs(parser, "max")};
    options.layout = parser.isSet("layout")
                         ? markers::loadMarkerLayout(optionPath(parser, "layout"))
                         : markers::defaultMarkerLayout();
    if (parser.isSet("markers")) {
      options.hand = markers::readHandMarkers(optionPath(parser, "markers"), options.layout);
    }
    const std::string mirror = optionString(parser, "mirror");
    if (mirror == "no") {
      options.calibrate.identify.mirror = markers::MirrorMode::no;
    } else if (mirror == "yes") {
      options.calibrate.identify.mirror = markers::MirrorMode::yes;
    } else if (mirror == "auto") {
      options.calibrate.identify.mirror = markers::MirrorMode::automatic;
    } else {
      throw UsageError{"--mirror '" + mirror + "' must be no, yes or auto"};
    }
    options.detector = detectorOptions(parser);

    const std::filesystem::path video = positional.at(0).toStdString();
    const std::filesystem::path output = optionPath(parser, "output");
    const markers::Calibration c = markers::calibrateVideo(video, options);
    markers::writeCalibration(c, output);
    std::string times;
    for (markers::Expression e : markers::kExpressions) {
      times += std::string(times.empty() ? "" : ", ") + std::string(toString(e)) + " " +
               fixed(static_cast<double>(c.at(e).time_ms) / 1000.0, 2) + " s";
    }
    say("calibrate: layout '" + c.layout.name + "', " + std::to_string(c.layout.size()) +
        " markers in each of " + times + "; face " + fixed(c.faceScalePx(), 0) +
        " px (control to chin), up at " + fixed(c.image_from_face.rotationDeg(), 1) + " deg" +
        (c.image_from_face.mirrored ? ", mirrored" : ""));
    say("wrote " + output.string());
    return kExitOk;
  });
}

}  // namespace ilme::app
