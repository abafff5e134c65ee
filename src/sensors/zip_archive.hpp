// Zip archives of phone sensor apps (a Sensor Logger export), read through libzip with the
// entries in memory. Private to src/sensors.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace ilme::sensors::detail {

struct ZipEntry {
  std::string name;  // path inside the archive, '/'-separated
  std::string data;  // uncompressed bytes
};

// The largest entry read, uncompressed: a sensor log of hours is far below it; a larger entry is
// refused (a damaged size or a zip bomb), naming the entry.
inline constexpr std::uint64_t kMaxZipEntryBytes = std::uint64_t{1} << 30;

// Reads the file entries of the archive whose names `wanted` accepts (folders are skipped).
// Throws InputError naming the archive, or the archive and the entry ("rec.zip/Gyroscope.csv"),
// when it is not a zip, an entry is encrypted, uses a method libzip cannot unpack, is corrupt
// (its CRC does not match) or larger than kMaxZipEntryBytes.
std::vector<ZipEntry> readZip(const std::filesystem::path& path,
                              const std::function<bool(const std::string& name)>& wanted);

// True when the file starts with a zip signature ("PK\3\4", or "PK\5\6" for an empty archive).
bool looksLikeZip(const std::filesystem::path& path);

}  // namespace ilme::sensors::detail
