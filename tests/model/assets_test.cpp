// Where the bundled assets are found: from the executable's own location (an installed
// PREFIX/bin/ilme reads PREFIX/share/ilme/assets; a build folder has its assets/), never from a
// path of the source tree compiled in.
#include "ilme/model/assets.hpp"

#include <catch2/catch.hpp>
#include <cstdlib>

#include "ilme/model/status.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;

TEST_CASE("a build finds the assets the build copied and generated, beside its executables") {
  ::unsetenv("ILME_ASSETS_DIR");
  const fs::path dir = ilme::assetsDir();
  CHECK(fs::equivalent(dir, ilme::test::assets()));
  CHECK(fs::exists(ilme::assetPath("layouts/thesis-12.json")));
  CHECK(fs::exists(ilme::assetPath("rigs/default.json")));
  CHECK(fs::exists(ilme::assetPath("models/default_head.b3d")));
  // Not the source tree's: the build writes nothing there.
  CHECK_FALSE(fs::exists(ilme::test::sourceDir() / "assets" / "models"));
}

TEST_CASE("ILME_ASSETS_DIR points at another assets folder, and a missing asset names it") {
  ilme::test::TempDir dir;
  fs::create_directories(dir / "layouts");
  ilme::test::writeText(dir / "layouts" / "mine.json", "{}");
  ::setenv("ILME_ASSETS_DIR", dir.path().c_str(), 1);
  CHECK(ilme::assetPath("layouts/mine.json") == dir.path() / "layouts" / "mine.json");
  try {
    ilme::assetPath("rigs/default.json");
    FAIL("a missing asset was not refused");
  } catch (const ilme::InputError& e) {
    CHECK_THAT(e.what(), Catch::StartsWith((dir.path() / "rigs" / "default.json").string()) &&
                             Catch::Contains("set ILME_ASSETS_DIR"));
  }
  ::unsetenv("ILME_ASSETS_DIR");
}

TEST_CASE("the installed layout PREFIX/share/ilme/assets is found from PREFIX/bin") {
  // An installed tree: PREFIX/bin/ilme beside PREFIX/share/ilme/assets with its marker file.
  ilme::test::TempDir prefix;
  fs::create_directories(prefix / "bin");
  fs::create_directories(prefix / "share" / "ilme" / "assets" / "rigs");
  fs::copy_file(ilme::test::assets() / ilme::kAssetsMarker,
                prefix.path() / "share" / "ilme" / "assets" / ilme::kAssetsMarker);
  ilme::test::writeText(prefix.path() / "share" / "ilme" / "assets" / "rigs" / "default.json",
                        "installed");
  fs::copy_file(ILME_BINARY, prefix / "bin" / "ilme");
  // The copied ilme, with no build or source tree beside it, says which assets it reads.
  const auto run = ilme::test::runCommand("env -u ILME_ASSETS_DIR '" +
                                          (prefix / "bin" / "ilme").string() + "' version");
  CHECK(run.exit_code == 0);
  CHECK_THAT(run.output,
             Catch::Contains("assets: " + (prefix.path() / "share" / "ilme" / "assets").string()));
  // Without them it says so instead of reading another tree's.
  fs::remove_all(prefix / "share");
  const auto bare = ilme::test::runCommand("env -u ILME_ASSETS_DIR '" +
                                           (prefix / "bin" / "ilme").string() + "' version");
  CHECK_THAT(bare.output, Catch::Contains("assets: not found"));
  // assetsDirs() of this test executable lists the installed location first.
  const auto dirs = ilme::assetsDirs();
  REQUIRE(dirs.size() == 3);
  CHECK(dirs[0].filename() == "assets");
  CHECK(dirs[0].parent_path().filename() == "ilme");
  CHECK(dirs[0].parent_path().parent_path().filename() == "share");
}
