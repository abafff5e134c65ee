// The corrections CSV of the studio and `ilme track --corrections` (docs/formats.md), from memory.
#include "fuzz_support.hpp"
#include "ilme/markers/corrections.hpp"
#include "ilme/markers/layout.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const ilme::markers::MarkerLayout layout = ilme::markers::defaultMarkerLayout();
  const std::string text(reinterpret_cast<const char*>(data), size);
  ilme::fuzz::expectInputErrorOnly(
      [&] { ilme::markers::parseCorrectionsCsv(text, "corrections.csv", layout, 1000); });
  return 0;
}
