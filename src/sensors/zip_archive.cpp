#include "zip_archive.hpp"

#include <zlib.h>

#include <cstdint>
#include <fstream>
#include <iterator>

#include "ilme/model/status.hpp"

namespace ilme::sensors::detail {

namespace {

std::uint32_t le16(const std::string& b, std::size_t at) {
  return static_cast<std::uint8_t>(b[at]) | (static_cast<std::uint8_t>(b[at + 1]) << 8);
}
std::uint32_t le32(const std::string& b, std::size_t at) {
  return le16(b, at) | (le16(b, at + 2) << 16);
}

std::string inflateRaw(const std::string& in, std::size_t expected, const std::string& where) {
  std::string out(expected, '\0');
  z_stream z{};
  if (inflateInit2(&z, -MAX_WBITS) != Z_OK) throw InputError(where + ": cannot start inflating");
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = inflate(&z, Z_FINISH);
  const std::size_t produced = z.total_out;
  inflateEnd(&z);
  if (rc != Z_STREAM_END || produced != expected) {
    throw InputError(where + ": the compressed data is corrupt; export the recording again");
  }
  return out;
}

}  // namespace

bool looksLikeZip(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char sig[4] = {};
  in.read(sig, 4);
  return in.gcount() == 4 && sig[0] == 'P' && sig[1] == 'K' && sig[2] == 3 && sig[3] == 4;
}

std::vector<ZipEntry> readZip(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open the archive");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string name = path.string();
  // The end-of-central-directory record is in the last 64 KiB + 22 bytes.
  std::size_t eocd = std::string::npos;
  if (bytes.size() >= 22) {
    const std::size_t lowest = bytes.size() > 65557 ? bytes.size() - 65557 : 0;
    for (std::size_t i = bytes.size() - 22 + 1; i-- > lowest;) {
      if (le32(bytes, i) == 0x06054b50u) {
        eocd = i;
        break;
      }
    }
  }
  if (eocd == std::string::npos) {
    throw InputError(name +
                     ": not a zip archive (no central directory); unzip it and pass the "
                     "folder instead");
  }
  const std::uint32_t count = le16(bytes, eocd + 10);
  std::size_t at = le32(bytes, eocd + 16);
  std::vector<ZipEntry> entries;
  for (std::uint32_t k = 0; k < count; ++k) {
    if (at + 46 > bytes.size() || le32(bytes, at) != 0x02014b50u) {
      throw InputError(name + ": the zip's central directory is corrupt");
    }
    const std::uint32_t method = le16(bytes, at + 10);
    const std::uint32_t flags = le16(bytes, at + 8);
    const std::uint32_t packed = le32(bytes, at + 20);
    const std::uint32_t size = le32(bytes, at + 24);
    const std::uint32_t name_len = le16(bytes, at + 28);
    const std::uint32_t extra_len = le16(bytes, at + 30);
    const std::uint32_t comment_len = le16(bytes, at + 32);
    const std::uint32_t local = le32(bytes, at + 42);
    if (at + 46 + name_len > bytes.size()) throw InputError(name + ": corrupt zip entry");
    ZipEntry entry;
    entry.name = bytes.substr(at + 46, name_len);
    at += 46 + name_len + extra_len + comment_len;
    if (entry.name.empty() || entry.name.back() == '/') continue;
    const std::string where = name + "/" + entry.name;
    if (flags & 1u) throw InputError(where + ": encrypted zip entries are not supported");
    if (packed == 0xffffffffu || size == 0xffffffffu) {
      throw InputError(where + ": zip64 archives are not supported; unzip and pass the folder");
    }
    if (local + 30 > bytes.size() || le32(bytes, local) != 0x04034b50u) {
      throw InputError(where + ": corrupt local header in the zip");
    }
    const std::size_t data_at = local + 30 + le16(bytes, local + 26) + le16(bytes, local + 28);
    if (data_at + packed > bytes.size()) throw InputError(where + ": the zip is truncated");
    const std::string raw = bytes.substr(data_at, packed);
    if (method == 0) {
      entry.data = raw;
    } else if (method == 8) {
      entry.data = inflateRaw(raw, size, where);
    } else {
      throw InputError(where + ": zip compression method " + std::to_string(method) +
                       " is not supported (only stored and deflate)");
    }
    entries.push_back(std::move(entry));
  }
  return entries;
}

}  // namespace ilme::sensors::detail
