// The tracks CSV (docs/formats.md, "Tracks CSV") and the wide clip CSV read by the same layer,
// from memory (the readers of files wrap these).
#include "fuzz_support.hpp"
#include "ilme/model/clip_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ilme::fuzz::expectInputErrorOnly([&] { ilme::parseTracksCsv(text, "tracks.csv"); });
  ilme::fuzz::expectInputErrorOnly([&] { ilme::parseWideCsv(text, "tracks.csv"); });
  return 0;
}
