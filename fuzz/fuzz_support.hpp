// Shared by the fuzz targets: the bytes libFuzzer hands in become files in a private scratch
// folder (the readers under test take paths, as the user's files are), and the one exception a
// reader may throw on bad input, ilme::InputError, is the expected outcome. Any other exception
// escapes the target and libFuzzer reports it as a crash: a user would see "internal error".
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "ilme/model/status.hpp"

namespace ilme::fuzz {

// A scratch folder for this process (in memory where /dev/shm exists), removed at exit.
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    std::error_code ec;
    const std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec)
                                           ? "/dev/shm"
                                           : std::filesystem::temp_directory_path();
    std::filesystem::path d = base / ("ilme-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  static const struct Remover {
    ~Remover() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  } remover;
  return dir;
}

inline std::filesystem::path writeFile(const std::string& name, const std::uint8_t* data,
                                       std::size_t size) {
  const std::filesystem::path path = scratch() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

inline std::filesystem::path writeFile(const std::string& name, std::string_view bytes) {
  return writeFile(name, reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

// The parts of a multi-file input: files separated by a line "=====" (the seeds are made that
// way, see fuzz/README.md); at most `max_parts`, the rest stays in the last part.
inline std::vector<std::string_view> splitParts(const std::uint8_t* data, std::size_t size,
                                                std::size_t max_parts) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  constexpr std::string_view kSeparator = "\n=====\n";
  std::vector<std::string_view> parts;
  std::size_t at = 0;
  while (parts.size() + 1 < max_parts) {
    const std::size_t next = all.find(kSeparator, at);
    if (next == std::string_view::npos) break;
    parts.push_back(all.substr(at, next - at));
    at = next + kSeparator.size();
  }
  parts.push_back(all.substr(at));
  return parts;
}

// Runs a reader; ilme::InputError is the expected answer to bad input.
template <typename F>
void expectInputErrorOnly(F&& reader) {
  try {
    reader();
  } catch (const ilme::InputError&) {
  }
}

}  // namespace ilme::fuzz
