#include "cli.hpp"
#include "commands.hpp"
#include "ilme/preview/take_render.hpp"

namespace ilme::app {

int runRender(const QStringList& args) {
  QCommandLineParser parser;
  setupParser(parser,
              "Render one take of an animation file on the default head (or a skinned model, or "
              "your own character through the rig's bindings) offscreen into an MP4 at the take's "
              "frame rate; with --audio, the recording's sound for the take.");
  parser.addPositionalArgument("ANIMATION", "the animation file (.ilmeanim)");
  parser.addOption({"take", "the take to render (required)", "NAME"});
  parser.addOption({{"o", "output"}, "the MP4 to write", "FILE"});
  parser.addOption({"model", "a skinned .b3d/.x/.ms3d model with the rig's bones", "FILE"});
  parser.addOption({"character",
                    "your character (.glb/.gltf/.vrm/.fbx/.dae), or 'default' for the default head "
                    "driven by its 52 ARKit morph targets; framed on its head",
                    "FILE"});
  parser.addOption(
      {"rig", "the rig profile binding the takes to --character (default: its own)", "FILE"});
  parser.addOption({"size", "image size, even numbers (default 640x480)", "WxH", "640x480"});
  parser.addOption({"fps", "frames per second (default: the take's own rate)", "F", "0"});
  parser.addOption(
      {"audio", "the recording the take was cut from (video or WAV), for the sound", "FILE"});
  if (auto done = parseArguments(parser, args)) return *done;
  return runGuarded("render", [&] {
    const std::filesystem::path animation =
        requirePositional(parser, 1, "ANIMATION")[0].toStdString();
    if (!parser.isSet("take")) throw UsageError{"--take NAME is required"};
    if (!parser.isSet("output")) throw UsageError{"-o FILE (the MP4 to write) is required"};
    preview::TakeRenderOptions options;
    const auto [width, height] = optionSize(parser, "size");
    options.view.width_px = width;
    options.view.height_px = height;
    options.fps = optionDouble(parser, "fps");
    if (parser.isSet("model")) options.model = optionPath(parser, "model");
    if (parser.isSet("character")) {
      options.character = optionString(parser, "character") == "default"
                              ? std::filesystem::path("default")
                              : optionPath(parser, "character");
    }
    if (parser.isSet("rig")) options.rig = optionPath(parser, "rig");
    if (parser.isSet("audio")) options.audio = optionPath(parser, "audio");
    if (const Status status = options.validate(); !status) throw UsageError{status.message()};
    const std::filesystem::path output = optionPath(parser, "output");
    ProgressLine line("render");
    const preview::TakeRenderSummary summary = preview::renderTake(
        animation, optionString(parser, "take"), output, options, line.progress());
    line.finish();
    say(output.string() + ": " + summary.brief());
    return kExitOk;
  });
}

}  // namespace ilme::app
