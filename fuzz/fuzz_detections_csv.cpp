// The detections CSV written by `ilme detect` (docs/formats.md, "Detections CSV"), from memory.
#include "fuzz_support.hpp"
#include "ilme/markers/detections_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ilme::fuzz::expectInputErrorOnly(
      [&] { ilme::markers::parseDetectionsCsv(text, "detections.csv"); });
  return 0;
}
