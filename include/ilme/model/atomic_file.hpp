// Atomic writes: a file is written beside its destination under a temporary name and renamed over
// it only once complete, so a crash, a full disk or an error never leaves a half-written file, and
// the old file stays intact until the new one is whole.
#pragma once

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

namespace ilme {

class AtomicFile {
 public:
  // Opens `<path>.tmp-<random>` for writing. Throws InputError naming `path` if it cannot.
  explicit AtomicFile(std::filesystem::path path, bool binary = false);
  // Removes the temporary file unless commit() succeeded.
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() { return stream_; }
  const std::filesystem::path& path() const { return path_; }

  // Flushes, syncs to disk and renames over the destination. Throws InputError naming the file if
  // anything failed while writing (disk full, I/O error).
  void commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_path_;
  std::ofstream stream_;
  bool committed_ = false;
};

// Writes `path` atomically with `write`; if `write` throws, nothing is left behind.
void writeFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ostream&)>& write, bool binary = false);

// Creates a directory (and parents); throws InputError naming it if that fails.
void ensureDirectory(const std::filesystem::path& dir);

}  // namespace ilme
