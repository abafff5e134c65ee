// A GoPro MP4's GPMF telemetry track (`ilme head GOPR0001.MP4`): the container through FFmpeg
// and the KLV payload through Ilme's GPMF parser.
#include "fuzz_support.hpp"
#include "ilme/sensors/readers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ilme::fuzz::writeFile("GOPR0001.MP4", data, size);
  ilme::fuzz::expectInputErrorOnly([&] { ilme::sensors::readGpmf(path); });
  return 0;
}
