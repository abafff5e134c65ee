// The head CSV written by `ilme head` and `ilme process` (docs/formats.md, "Head CSV").
#include "fuzz_support.hpp"
#include "ilme/sensors/head_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ilme::fuzz::writeFile("head.csv", data, size);
  ilme::fuzz::expectInputErrorOnly([&] { ilme::sensors::readHeadCsv(path); });
  return 0;
}
