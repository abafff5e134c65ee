#include "cli.hpp"
#include "commands.hpp"

namespace ilme::app {

int runVersion(const QStringList& args) {
  QCommandLineParser parser;
  setupParser(parser, "Show Ilme's version.");
  if (auto done = parseArguments(parser, args)) return *done;
  say(std::string("ilme ") + ILME_VERSION);
  return kExitOk;
}

}  // namespace ilme::app
