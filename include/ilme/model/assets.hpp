// Where Ilme's bundled assets (marker layouts, rigs, the default head) are found.
#pragma once

#include <filesystem>
#include <string>

namespace ilme {

// The assets folder: $ILME_ASSETS_DIR if set, else `share/ilme/assets` beside an installed
// executable, else the source tree's assets/ (a build run in place).
std::filesystem::path assetsDir();
// assetsDir() / relative; throws InputError naming the file when it does not exist.
std::filesystem::path assetPath(const std::string& relative);

}  // namespace ilme
