// `ilme demo [-o DIR]`: the bundled default capture through as much of the pipeline as exists.
#include "cli.hpp"
#include "commands.hpp"
#include "ilme/synth/demo.hpp"

namespace ilme::app {

int runDemo(const QStringList& args) {
  QCommandLineParser parser;
  setupParser(parser,
              "Run the bundled default capture (a synthetic one: 20 s of 1280x720 at 30 fps with\n"
              "sound and a sensor log) through the pipeline and say where the results are.");
  parser.addOptions({
      {{"o", "output"}, "Folder to write (created if needed).", "DIR", "ilme-demo"},
  });
  if (auto done = parseArguments(parser, args)) return *done;
  return runGuarded("demo", [&]() {
    requirePositional(parser, 0, "no positional arguments");
    synth::DemoOptions options;
    options.folder = optionPath(parser, "output");
    ProgressLine line("demo");
    const synth::DemoSummary summary = synth::runDemo(options, line.progress());
    line.finish();
    for (const std::string& text : summary.lines) say(text);
    say("results in " + summary.folder.string() + ":");
    for (const auto& file : summary.results) say("  " + (summary.folder / file).string());
    return kExitOk;
  });
}

}  // namespace ilme::app
