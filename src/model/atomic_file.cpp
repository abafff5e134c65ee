#include "ilme/model/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>
#include <system_error>

#include "ilme/model/status.hpp"

namespace ilme {

namespace fs = std::filesystem;

namespace {

fs::path temporaryBeside(const fs::path& path) {
  std::random_device device;
  const auto tag = std::to_string(device() % 1000000u);
  fs::path temp = path;
  temp += ".tmp-" + tag;
  return temp;
}

void syncFile(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

AtomicFile::AtomicFile(fs::path path, bool binary)
    : path_(std::move(path)), temp_path_(temporaryBeside(path_)) {
  const fs::path dir = path_.has_parent_path() ? path_.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(path_.string() + ": the folder " + dir.string() +
                     " does not exist; create it or choose another output path");
  }
  stream_.open(temp_path_, binary ? std::ios::out | std::ios::binary | std::ios::trunc
                                  : std::ios::out | std::ios::trunc);
  if (!stream_) {
    throw InputError(path_.string() + ": cannot write here (" + std::strerror(errno) +
                     "); check the folder's permissions");
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    stream_.close();
    std::error_code ec;
    fs::remove(temp_path_, ec);
  }
}

void AtomicFile::commit() {
  stream_.flush();
  const bool good = static_cast<bool>(stream_);
  stream_.close();
  if (!good || stream_.fail()) {
    std::error_code ec;
    fs::remove(temp_path_, ec);
    throw InputError(path_.string() +
                     ": writing failed (is the disk full?); the previous file, if any, is intact");
  }
  syncFile(temp_path_);
  std::error_code ec;
  fs::rename(temp_path_, path_, ec);
  if (ec) {
    fs::remove(temp_path_, ec);
    throw InputError(path_.string() + ": could not replace the file: " + ec.message());
  }
  committed_ = true;
}

void writeFileAtomically(const fs::path& path, const std::function<void(std::ostream&)>& write,
                         bool binary) {
  AtomicFile file(path, binary);
  write(file.stream());
  file.commit();
}

void ensureDirectory(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw InputError(dir.string() + ": cannot create this folder (" + ec.message() + ")");
  }
}

}  // namespace ilme
