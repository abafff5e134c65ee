// The tracks CSV (docs/formats.md, "Tracks CSV") and the wide clip CSV read by the same layer.
#include "fuzz_support.hpp"
#include "ilme/model/clip_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ilme::fuzz::writeFile("tracks.csv", data, size);
  ilme::fuzz::expectInputErrorOnly([&] { ilme::readTracksCsv(path); });
  ilme::fuzz::expectInputErrorOnly([&] { ilme::readWideCsv(path); });
  return 0;
}
