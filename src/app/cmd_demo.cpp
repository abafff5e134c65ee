// `ilme demo [-o DIR]`: the whole pipeline on the bundled default capture.
#include "cli.hpp"
#include "commands.hpp"
#include "ilme/pipeline/demo.hpp"

namespace ilme::app {

int runDemo(const QStringList& args) {
  QCommandLineParser parser;
  setupParser(parser,
              "Run the whole pipeline on the bundled default capture (a synthetic one: 20 s of\n"
              "1280x720 at 30 fps with speech, taps and a sensor log): calibrate, track, head,\n"
              "process two takes, export glTF, BVH and Live Link CSV, and score the result\n"
              "against the capture's truth.");
  parser.addOptions({
      {{"o", "output"}, "Folder to write (created if needed).", "DIR", "ilme-demo"},
  });
  if (auto done = parseArguments(parser, args)) return *done;
  return runGuarded("demo", [&]() {
    requirePositional(parser, 0, "no positional arguments");
    pipeline::DemoOptions options;
    options.folder = optionPath(parser, "output");
    ProgressLine line("demo");
    const pipeline::DemoSummary summary = pipeline::runDemo(options, line.progress());
    line.finish();
    for (const std::string& text : summary.lines) say(text);
    say("results in " + summary.folder.string() + ":");
    for (const auto& file : summary.results) say("  " + file.string());
    return kExitOk;
  });
}

}  // namespace ilme::app
