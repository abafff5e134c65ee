// The runtime as a game uses it: built from its own folder with nothing of Ilme around it, both
// through add_subdirectory and as an installed CMake package, with the example player on top.
#include <catch2/catch.hpp>
#include <cstdlib>

#include "test_support.hpp"

namespace {

std::filesystem::path sourceRoot() { return ilme::test::sourceDir(); }

std::string quoted(const std::filesystem::path& path) { return "'" + path.string() + "'"; }

// Runs a shell command with its output captured into `log`; true on exit status 0.
bool run(const std::string& command, const std::filesystem::path& log) {
  return std::system((command + " > " + quoted(log) + " 2>&1").c_str()) == 0;
}

std::string generator() {
  return std::system("command -v ninja > /dev/null 2>&1") == 0 ? "-G Ninja" : "";
}

// Plays the demo animation with the example built in dir/b and checks what it prints.
void checkPlayer(const ilme::test::TempDir& dir) {
  const auto log = dir / "play.txt";
  const auto player = quoted(dir / "b" / "runtime_player");
  REQUIRE(run(player + " --write-demo " + quoted(dir / "demo.ilmeanim"), log));
  REQUIRE(run(player + " " + quoted(dir / "demo.ilmeanim") + " demo", log));
  const std::string out = ilme::test::readText(log);
  INFO(out);
  // The demo's jaw peaks at 20 degrees at 500 ms; the player prints near 500 ms on the audio clock.
  CHECK_THAT(out, Catch::Contains("playing take 'demo'") && Catch::Contains("jaw: rot 19.9") &&
                      Catch::Contains("done"));
  // A missing take is an error naming the takes there are.
  CHECK_FALSE(run(player + " " + quoted(dir / "demo.ilmeanim") + " nope", log));
  CHECK_THAT(ilme::test::readText(log), Catch::Contains("no take 'nope'; it has: demo"));
}

const std::filesystem::path kExample = sourceRoot() / "examples" / "runtime_player";

}  // namespace

TEST_CASE("a game builds the runtime alone through add_subdirectory and plays a take") {
  ilme::test::TempDir dir;
  const auto log = dir / "log.txt";
  REQUIRE(
      run("cmake " + generator() + " -S " + quoted(kExample) + " -B " + quoted(dir / "b"), log));
  INFO(ilme::test::readText(log));
  REQUIRE(run("cmake --build " + quoted(dir / "b") + " -j2", log));
  checkPlayer(dir);
}

TEST_CASE("the runtime installs as a CMake package that a game finds and links") {
  ilme::test::TempDir dir;
  const auto log = dir / "log.txt";
  const auto runtime = sourceRoot() / "src" / "runtime";
  REQUIRE(run("cmake " + generator() + " -S " + quoted(runtime) + " -B " + quoted(dir / "rt") +
                  " -DCMAKE_INSTALL_PREFIX=" + quoted(dir / "prefix"),
              log));
  REQUIRE(run("cmake --build " + quoted(dir / "rt") + " -j2", log));
  REQUIRE(run("cmake --install " + quoted(dir / "rt"), log));
  CHECK(std::filesystem::exists(dir / "prefix" / "include" / "ilme" / "runtime" / "animation.hpp"));
  // Only the runtime's headers are installed, nothing else of Ilme.
  CHECK_FALSE(std::filesystem::exists(dir / "prefix" / "include" / "ilme" / "model"));
  REQUIRE(run("cmake " + generator() + " -S " + quoted(kExample) + " -B " + quoted(dir / "b") +
                  " -DRUNTIME_PLAYER_USE_PACKAGE=ON -DCMAKE_PREFIX_PATH=" + quoted(dir / "prefix"),
              log));
  INFO(ilme::test::readText(log));
  REQUIRE(run("cmake --build " + quoted(dir / "b") + " -j2", log));
  checkPlayer(dir);
}
