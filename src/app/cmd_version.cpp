#include "cli.hpp"
#include "commands.hpp"
#include "ilme/model/assets.hpp"

namespace ilme::app {

int runVersion(const QStringList& args) {
  QCommandLineParser parser;
  setupParser(parser,
              "Show Ilme's version and the assets folder it reads (marker layouts, rigs, the "
              "default head).");
  if (auto done = parseArguments(parser, args)) return *done;
  say(std::string("ilme ") + ILME_VERSION);
  const std::filesystem::path assets = assetsDir();
  say("assets: " + (assets.empty() ? std::string("not found; reinstall Ilme or set ILME_ASSETS_DIR")
                                   : assets.string()));
  return kExitOk;
}

}  // namespace ilme::app
