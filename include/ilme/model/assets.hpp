// Where Ilme's bundled assets (marker layouts, rigs, the default head) are found.
//
// No path of the source or build tree is compiled in: an installed `ilme` finds
// PREFIX/share/ilme/assets from its own location, and a build folder holds an assets/ folder the
// build fills (copies of the source's layouts and rigs, and the generated default head).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace ilme {

// The file that marks an assets folder (written by the build and installed with it).
inline constexpr const char* kAssetsMarker = "ilme-assets.txt";

// The folders searched, in order: $ILME_ASSETS_DIR alone if set; else share/ilme/assets beside an
// installed executable (PREFIX/bin/../share/ilme/assets), then assets/ beside the executable and
// one folder up (a build folder).
std::vector<std::filesystem::path> assetsDirs();
// $ILME_ASSETS_DIR if set, else the first of assetsDirs() holding kAssetsMarker; empty when
// there is none.
std::filesystem::path assetsDir();
// assetsDir() / relative; throws InputError naming the folders searched or the file when it does
// not exist.
std::filesystem::path assetPath(const std::string& relative);

}  // namespace ilme
