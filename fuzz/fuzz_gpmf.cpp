// A GoPro MP4's GPMF telemetry track (`ilme head GOPR0001.MP4`): the container through FFmpeg,
// read from memory through custom I/O, and the KLV payload through Ilme's GPMF parser.
#include "fuzz_support.hpp"
#include "ilme/sensors/readers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  ilme::fuzz::expectInputErrorOnly([&] { ilme::sensors::parseGpmf(bytes, "GOPR0001.MP4"); });
  return 0;
}
