// A minimal reader of .zip archives (stored and deflated entries, no encryption, no zip64), enough
// for the exports of phone sensor apps. Private to src/sensors.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace ilme::sensors::detail {

struct ZipEntry {
  std::string name;  // path inside the archive, '/'-separated
  std::string data;  // uncompressed bytes
};

// Reads every file entry of the archive (folders are skipped). Throws InputError naming the
// archive when it is not a zip this reader understands or an entry is corrupt.
std::vector<ZipEntry> readZip(const std::filesystem::path& path);

// True when the file starts with a zip local-file signature ("PK\3\4").
bool looksLikeZip(const std::filesystem::path& path);

}  // namespace ilme::sensors::detail
