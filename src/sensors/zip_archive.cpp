#include "zip_archive.hpp"

#include <zip.h>

#include <fstream>
#include <memory>

#include "ilme/model/status.hpp"

namespace ilme::sensors::detail {

namespace {

std::string errorText(int code) {
  zip_error_t error;
  zip_error_init_with_code(&error, code);
  std::string text = zip_error_strerror(&error);
  zip_error_fini(&error);
  return text;
}

struct ArchiveCloser {
  void operator()(zip_t* archive) const { zip_discard(archive); }  // read only: nothing to write
};
struct EntryCloser {
  void operator()(zip_file_t* file) const { zip_fclose(file); }
};

std::string readEntry(zip_t* archive, zip_uint64_t index, const std::string& where) {
  std::unique_ptr<zip_file_t, EntryCloser> file(zip_fopen_index(archive, index, 0));
  if (!file) {
    const int code = zip_error_code_zip(zip_get_error(archive));
    std::string hint = "the archive is damaged; export the recording again";
    if (code == ZIP_ER_ENCRNOTSUPP || code == ZIP_ER_NOPASSWD) {
      hint = "encrypted entries are not supported; export the recording without a password";
    } else if (code == ZIP_ER_COMPNOTSUPP) {
      hint = "this compression method is not supported; unzip it and pass the folder instead";
    }
    throw InputError(where + ": cannot unpack (" + zip_strerror(archive) + "); " + hint);
  }
  std::string data;
  char buffer[64 * 1024];
  for (;;) {
    const zip_int64_t n = zip_fread(file.get(), buffer, sizeof(buffer));
    if (n < 0) {
      throw InputError(where + ": the compressed data is corrupt (" +
                       zip_file_strerror(file.get()) + "); export the recording again");
    }
    if (n == 0) break;
    if (data.size() + static_cast<std::uint64_t>(n) > kMaxZipEntryBytes) {
      throw InputError(where + ": unpacks to more than " + std::to_string(kMaxZipEntryBytes >> 20) +
                       " MiB, far more than a sensor log; the archive is damaged or not a "
                       "recording");
    }
    data.append(buffer, static_cast<std::size_t>(n));
  }
  return data;
}

}  // namespace

bool looksLikeZip(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char sig[4] = {};
  in.read(sig, 4);
  return in.gcount() == 4 && sig[0] == 'P' && sig[1] == 'K' &&
         ((sig[2] == 3 && sig[3] == 4) || (sig[2] == 5 && sig[3] == 6));
}

std::vector<ZipEntry> readZip(const std::filesystem::path& path,
                              const std::function<bool(const std::string& name)>& wanted) {
  const std::string name = path.string();
  int code = 0;
  std::unique_ptr<zip_t, ArchiveCloser> archive(zip_open(name.c_str(), ZIP_RDONLY, &code));
  if (!archive) {
    throw InputError(name + ": cannot be read as a zip archive (" + errorText(code) +
                     "); unzip it and pass the folder instead");
  }
  const zip_int64_t count = zip_get_num_entries(archive.get(), 0);
  std::vector<ZipEntry> entries;
  for (zip_int64_t i = 0; i < count; ++i) {
    const auto index = static_cast<zip_uint64_t>(i);
    zip_stat_t stat;
    zip_stat_init(&stat);
    if (zip_stat_index(archive.get(), index, 0, &stat) != 0 || !(stat.valid & ZIP_STAT_NAME)) {
      throw InputError(name + ": entry " + std::to_string(i + 1) + " cannot be read (" +
                       zip_strerror(archive.get()) + "); export the recording again");
    }
    ZipEntry entry;
    entry.name = stat.name;
    if (entry.name.empty() || entry.name.back() == '/' || !wanted(entry.name)) continue;
    const std::string where = name + "/" + entry.name;
    if ((stat.valid & ZIP_STAT_SIZE) && stat.size > kMaxZipEntryBytes) {
      throw InputError(where + ": unpacks to " + std::to_string(stat.size >> 20) +
                       " MiB, far more than a sensor log; the archive is damaged or not a "
                       "recording");
    }
    entry.data = readEntry(archive.get(), index, where);
    entries.push_back(std::move(entry));
  }
  return entries;
}

}  // namespace ilme::sensors::detail
