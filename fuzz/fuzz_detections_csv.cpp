// The detections CSV written by `ilme detect` (docs/formats.md, "Detections CSV").
#include "fuzz_support.hpp"
#include "ilme/markers/detections_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ilme::fuzz::writeFile("detections.csv", data, size);
  ilme::fuzz::expectInputErrorOnly([&] { ilme::markers::readDetectionsCsv(path); });
  return 0;
}
