#include "ilme/model/assets.hpp"

#include <cstdlib>
#include <system_error>

#include "ilme/model/status.hpp"

namespace ilme {

namespace fs = std::filesystem;

namespace {

fs::path executableDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

}  // namespace

std::vector<fs::path> assetsDirs() {
  if (const char* env = std::getenv("ILME_ASSETS_DIR"); env != nullptr && *env != '\0') {
    return {fs::path(env)};
  }
  const fs::path exe = executableDir();
  if (exe.empty()) return {};
  // Installed (PREFIX/bin/ilme -> PREFIX/share/ilme/assets), then a build folder: its assets/
  // beside `ilme`, or one level up for the tests and benchmarks in build/tests and build/bench.
  return {(exe / ".." / "share" / "ilme" / "assets").lexically_normal(), exe / "assets",
          (exe / ".." / "assets").lexically_normal()};
}

fs::path assetsDir() {
  if (const char* env = std::getenv("ILME_ASSETS_DIR"); env != nullptr && *env != '\0') {
    return fs::path(env);  // the user's choice, taken as it is
  }
  std::error_code ec;
  for (const fs::path& dir : assetsDirs()) {
    if (fs::is_regular_file(dir / kAssetsMarker, ec)) return dir;
  }
  return {};
}

fs::path assetPath(const std::string& relative) {
  const fs::path dir = assetsDir();
  if (dir.empty()) {
    std::string looked;
    for (const fs::path& d : assetsDirs()) looked += (looked.empty() ? "" : ", ") + d.string();
    throw InputError("Ilme's assets folder (with " + std::string(kAssetsMarker) +
                     ") is not in any of: " + looked +
                     "; reinstall Ilme or set ILME_ASSETS_DIR to its share/ilme/assets folder");
  }
  const fs::path path = dir / relative;
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw InputError(path.string() +
                     ": bundled asset not found; reinstall Ilme or set ILME_ASSETS_DIR to its "
                     "share/ilme/assets folder");
  }
  return path;
}

}  // namespace ilme
