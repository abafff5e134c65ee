// `ilme synth -o DIR [...]`: a synthetic capture with its ground truth.
#include "cli.hpp"
#include "commands.hpp"
#include "ilme/synth/capture.hpp"

namespace ilme::app {

namespace {
// An option's help with its default, which Qt does not show.
QString withDefault(const char* description, const QString& value) {
  return QString(description) + " Default " + value + ".";
}

synth::HeadMotion headMotionFrom(const std::string& name) {
  if (name == "rest") return synth::HeadMotion::rest;
  if (name == "slow") return synth::HeadMotion::slow;
  if (name == "fast") return synth::HeadMotion::fast;
  if (name == "walk") return synth::HeadMotion::walk;
  throw UsageError{"--head-motion '" + name + "' must be rest, slow, fast or walk"};
}
}  // namespace

int runSynth(const QStringList& args) {
  QCommandLineParser parser;
  setupParser(parser,
              "Render a synthetic helmet-phone capture (H.264 video with sound, sensor log) and\n"
              "its ground truth (marker tracks, head rotation, calibration and tap times) into\n"
              "DIR. The same options give byte-identical files. See docs/synth.md.");
  const synth::CaptureOptions d;
  parser.addOptions({
      {{"o", "output"}, "Folder to write (created if needed).", "DIR"},
      {"seed",
       withDefault("Random seed of the performance, face and noise.", QString::number(d.seed)), "N",
       QString::number(d.seed)},
      {"duration", withDefault("Video length in seconds.", QString::number(d.duration_s)), "S",
       QString::number(d.duration_s)},
      {"fps", withDefault("Frame rate (the mean rate with --vfr).", QString::number(d.fps)), "F",
       QString::number(d.fps)},
      {"size",
       "Coded picture size (a phone's video setting); the displayed image is HxW with "
       "--rotation 90 or 270. Default 1280x720.",
       "WxH", "1280x720"},
      {"vfr", "Variable frame rate (jittered intervals, dropped frames)."},
      {"rotation",
       withDefault("Display-rotation tag, degrees clockwise: 0, 90 (portrait phone), 180, 270.",
                   "0"),
       "DEG", "0"},
      {"noise",
       withDefault("Sensor noise, standard deviation in luma levels.",
                   QString::number(d.face.noise_luma)),
       "LEVELS", QString::number(d.face.noise_luma)},
      {"lighting",
       withDefault("Lighting gradient: 0 even .. 1 one side half as bright.",
                   QString::number(d.face.lighting_gradient)),
       "G", QString::number(d.face.lighting_gradient)},
      {"brightness",
       withDefault("Skin brightness facing the camera, luma levels.",
                   QString::number(d.face.face_luma)),
       "LUMA", QString::number(d.face.face_luma)},
      {"marker-size",
       withDefault("Marker blob size factor (1 = about 150 px2 at 720p).",
                   QString::number(d.face.marker_size)),
       "K", QString::number(d.face.marker_size)},
      {"exposure",
       withDefault("Shutter time in ms (motion blur of the markers); 0 = sharp.",
                   QString::number(d.face.exposure_ms)),
       "MS", QString::number(d.face.exposure_ms)},
      {"wobble",
       withDefault("Helmet wobble amplitude in px at 720p.", QString::number(d.face.wobble_px)),
       "PX", QString::number(d.face.wobble_px)},
      {"crf",
       withDefault("x264 quality, 0 (lossless) .. 51; lower keeps markers crisper.",
                   QString::number(d.crf)),
       "N", QString::number(d.crf)},
      {"preset",
       withDefault("x264 preset (ultrafast .. veryslow).", QString::fromStdString(d.preset)),
       "NAME", QString::fromStdString(d.preset)},
      {"b-frames", withDefault("Consecutive B-frames, 0..4.", QString::number(d.b_frames)), "N",
       QString::number(d.b_frames)},
      {"sensor-lead",
       withDefault("The sensor log starts this many ms before the video.",
                   QString::number(d.sensor_lead_ms)),
       "MS", QString::number(d.sensor_lead_ms)},
      {"head-motion", withDefault("Head script of the sensor log: rest, slow, fast, walk.", "slow"),
       "NAME", "slow"},
      {"hazards",
       "Footage the tracker was not tuned to (issue 11): 'normal' or 'hard' adds teeth as rows "
       "of bright blobs, lower-lip tucks behind them, rectangular tape, a shiny nose tip, "
       "placement off the template, vignetting, and sets the wobble, noise, blur and crf that go "
       "with them (later options such as --noise still override). Default none.",
       "LEVEL", "none"},
      {"no-audio", "Write no audio track."},
      {"no-sensors", "Write no sensor log and no head truth."},
      {"layout", "Marker layout file (default: the bundled thesis-12).", "FILE"},
  });
  if (auto done = parseArguments(parser, args)) return *done;
  return runGuarded("synth", [&]() {
    if (!parser.isSet("output")) throw UsageError{"-o DIR is required"};
    requirePositional(parser, 0, "no positional arguments");
    synth::CaptureOptions options;
    options.seed = static_cast<std::uint64_t>(optionInt(parser, "seed"));
    const auto hazards = synth::hazardsFromString(optionString(parser, "hazards"));
    if (!hazards) {
      throw UsageError{"--hazards '" + optionString(parser, "hazards") +
                       "' must be none, normal or hard"};
    }
    synth::applyHazardPreset(options, *hazards);
    options.duration_s = optionDouble(parser, "duration");
    options.fps = optionDouble(parser, "fps");
    const auto [width, height] = optionSize(parser, "size");
    options.width = width;
    options.height = height;
    options.vfr = parser.isSet("vfr");
    options.rotation_deg = static_cast<int>(optionInt(parser, "rotation"));
    if (parser.isSet("noise") || *hazards == synth::Hazards::none) {
      options.face.noise_luma = optionDouble(parser, "noise");
    }
    if (parser.isSet("lighting") || *hazards == synth::Hazards::none) {
      options.face.lighting_gradient = optionDouble(parser, "lighting");
    }
    if (parser.isSet("brightness") || *hazards == synth::Hazards::none) {
      options.face.face_luma = optionDouble(parser, "brightness");
    }
    options.face.marker_size = optionDouble(parser, "marker-size");
    if (parser.isSet("exposure") || *hazards == synth::Hazards::none) {
      options.face.exposure_ms = optionDouble(parser, "exposure");
    }
    if (parser.isSet("wobble") || *hazards == synth::Hazards::none) {
      options.face.wobble_px = optionDouble(parser, "wobble");
    }
    if (parser.isSet("crf") || *hazards == synth::Hazards::none) {
      options.crf = static_cast<int>(optionInt(parser, "crf"));
    }
    options.preset = optionString(parser, "preset");
    options.b_frames = static_cast<int>(optionInt(parser, "b-frames"));
    options.sensor_lead_ms = optionInt(parser, "sensor-lead");
    options.head_motion = headMotionFrom(optionString(parser, "head-motion"));
    options.audio = !parser.isSet("no-audio");
    options.sensors = !parser.isSet("no-sensors");
    if (parser.isSet("layout")) options.layout_file = optionPath(parser, "layout");
    if (Status status = options.validate(); !status) throw UsageError{status.message()};

    ProgressLine line("synth");
    const synth::CaptureSummary summary =
        synth::generateCapture(options, optionPath(parser, "output"), line.progress());
    line.finish();
    say("synth: " + summary.brief());
    say("wrote " + (summary.folder / "capture.mp4").string() + " and " +
        (summary.folder / "truth").string() + "/");
    return kExitOk;
  });
}

}  // namespace ilme::app
