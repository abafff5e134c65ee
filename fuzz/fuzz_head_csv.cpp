// The head CSV written by `ilme head` (docs/formats.md, "Head CSV"), from memory.
#include "fuzz_support.hpp"
#include "ilme/sensors/head_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ilme::fuzz::expectInputErrorOnly([&] { ilme::sensors::parseHeadCsv(text, "head.csv"); });
  return 0;
}
