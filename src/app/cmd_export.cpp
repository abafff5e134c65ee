#include "cli.hpp"
#include "commands.hpp"
#include "ilme/export/animation_export.hpp"
#include "ilme/export/character_export.hpp"

namespace ilme::app {

int runExport(const QStringList& args) {
  QCommandLineParser parser;
  setupParser(parser,
              "Export an animation file's takes for game engines and DCC tools: glTF 2.0 binary "
              "with the rigged default head (or its skeleton), BVH, a CSV of every channel, or "
              "Live Link Face CSV (docs/export.md).");
  parser.addPositionalArgument("ANIMATION", "the animation file (.ilmeanim)");
  parser.addOption({"format", "glb (default), bvh, csv or livelink", "FORMAT", "glb"});
  parser.addOption({{"o", "output"}, "the file to write", "FILE"});
  parser.addOption({"take", "the take to export", "NAME"});
  parser.addOption({"all", "export every take (glb and csv)"});
  parser.addOption({"skeleton-only", "glb: the skeleton and animations, no mesh"});
  parser.addOption({"character",
                    "write the takes onto your own character (.glb, .gltf, .vrm, .fbx, .dae) or "
                    "'default': glb, or csv / livelink through its bindings; its bones and ARKit "
                    "morph targets bind automatically unless --rig has targets",
                    "FILE"});
  parser.addOption(
      {"rig", "with --character: the rig profile (default assets/rigs/default.json)", "FILE"});
  if (auto done = parseArguments(parser, args)) return *done;
  return runGuarded("export", [&] {
    if (parser.isSet("character")) {
      exporter::CharacterExportRequest request;
      request.animation = requirePositional(parser, 1, "ANIMATION")[0].toStdString();
      request.character = optionPath(parser, "character");
      if (parser.isSet("rig")) request.rig = optionPath(parser, "rig");
      if (!parser.isSet("output")) throw UsageError{"-o FILE (the .glb to write) is required"};
      request.output = optionPath(parser, "output");
      const std::string format = optionString(parser, "format");
      if (format == "csv") {
        request.format = exporter::CharacterOutput::channel_csv;
      } else if (format == "livelink") {
        request.format = exporter::CharacterOutput::livelink;
      } else if (format != "glb") {
        throw UsageError{"--character writes glb, csv or livelink; --format is '" + format + "'"};
      }
      if (parser.isSet("skeleton-only")) {
        throw UsageError{"--skeleton-only does not apply with --character"};
      }
      if (parser.isSet("take")) request.take = optionString(parser, "take");
      const exporter::CharacterExportSummary summary = exporter::exportOntoCharacter(request);
      say(request.output.string() + ": " + summary.brief());
      return kExitOk;
    }
    if (parser.isSet("rig")) throw UsageError{"--rig applies with --character only"};
    exporter::ExportRequest request;
    request.animation = requirePositional(parser, 1, "ANIMATION")[0].toStdString();
    const std::string format = optionString(parser, "format");
    if (format == "glb") {
      request.format = exporter::ExportFormat::glb;
    } else if (format == "bvh") {
      request.format = exporter::ExportFormat::bvh;
    } else if (format == "csv") {
      request.format = exporter::ExportFormat::csv;
    } else if (format == "livelink") {
      request.format = exporter::ExportFormat::livelink;
    } else {
      throw UsageError{"--format is '" + format + "'; use glb, bvh, csv or livelink"};
    }
    if (!parser.isSet("output")) throw UsageError{"-o FILE (the file to write) is required"};
    request.output = optionPath(parser, "output");
    if (parser.isSet("take") && parser.isSet("all")) {
      throw UsageError{"give either --take NAME or --all, not both"};
    }
    if (parser.isSet("take")) request.take = optionString(parser, "take");
    request.all_takes = parser.isSet("all");
    request.skeleton_only = parser.isSet("skeleton-only");
    if (request.skeleton_only && request.format != exporter::ExportFormat::glb) {
      throw UsageError{"--skeleton-only applies to --format glb only"};
    }
    const exporter::ExportSummary summary = exporter::exportAnimation(request);
    say(request.output.string() + ": " + summary.brief());
    return kExitOk;
  });
}

}  // namespace ilme::app
