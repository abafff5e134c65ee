#include "ilme/model/assets.hpp"

#include <unistd.h>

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

fs::path assetsDir() {
  if (const char* env = std::getenv("ILME_ASSETS_DIR"); env != nullptr && *env != '\0') {
    return fs::path(env);
  }
  std::error_code ec;
  const fs::path installed = executableDir() / ".." / "share" / "ilme" / "assets";
  if (fs::is_directory(installed, ec)) return installed.lexically_normal();
  return fs::path(ILME_SOURCE_ASSETS_DIR);
}

fs::path assetPath(const std::string& relative) {
  const fs::path path = assetsDir() / relative;
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw InputError(path.string() +
                     ": bundled asset not found; set ILME_ASSETS_DIR to Ilme's assets folder");
  }
  return path;
}

}  // namespace ilme
