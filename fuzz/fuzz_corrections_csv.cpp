// The animator's corrections CSV (docs/formats.md, "Corrections CSV"), checked against the default
// layout and a video of 1,000 frames as `ilme track --corrections` does.
#include "fuzz_support.hpp"
#include "ilme/markers/corrections.hpp"
#include "ilme/markers/layout.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const ilme::markers::MarkerLayout layout = ilme::markers::defaultMarkerLayout();
  const auto path = ilme::fuzz::writeFile("corrections.csv", data, size);
  ilme::fuzz::expectInputErrorOnly([&] { ilme::markers::readCorrectionsCsv(path, layout, 1000); });
  return 0;
}
