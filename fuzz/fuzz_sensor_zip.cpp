// A zipped Sensor Logger export (`ilme head recording.zip`): the zip container and the CSVs in it.
#include "fuzz_support.hpp"
#include "ilme/sensors/readers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ilme::fuzz::writeFile("recording.zip", data, size);
  ilme::fuzz::expectInputErrorOnly([&] { ilme::sensors::readSensors({path}, {}); });
  return 0;
}
