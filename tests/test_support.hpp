// Small helpers shared by the test suites: temporary folders, reading and writing text files,
// running a command, and where the shared real recordings and assets are.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

namespace ilme::test {

// A fresh folder under the system temp dir, removed with everything in it at scope end.
class TempDir {
 public:
  TempDir() {
    std::random_device device;
    path_ = std::filesystem::temp_directory_path() /
            ("ilme-test-" + std::to_string(device()) + std::to_string(device()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

inline std::string readText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

inline void writeText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

struct CommandRun {
  int exit_code = -1;  // -1 when the command could not start or was killed by a signal
  std::string output;  // standard output and standard error together
};

// Runs one shell command and captures what it prints. A pipe of this process's own, so test
// cases that CTest runs side by side never read each other's output.
inline CommandRun runCommand(const std::string& command) {
  CommandRun run;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return run;
  char buffer[4096];
  std::size_t read = 0;
  while ((read = std::fread(buffer, 1, sizeof(buffer), pipe)) > 0) run.output.append(buffer, read);
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

// tests/data: excerpts of real recordings, kept in the project so the suite passes on a user's
// fresh clone (sources and licences in tests/data/README.md).
inline std::filesystem::path testData() { return ILME_TEST_DATA_DIR; }
// The build folder's assets (the source's layouts and rigs, and the generated default head).
inline std::filesystem::path assets() { return ILME_ASSETS_DIR; }
// The source tree (read only: the build and the tests never write into it).
inline std::filesystem::path sourceDir() { return ILME_SOURCE_DIR; }

}  // namespace ilme::test
