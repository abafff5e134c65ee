// A generic sensor CSV (time_s, accel_*, gyro_*, mag_* columns), read through readSensors as
// `ilme head sensors.csv` does (format detection first, then the generic reader).
#include "fuzz_support.hpp"
#include "ilme/sensors/readers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ilme::fuzz::writeFile("sensors.csv", data, size);
  ilme::fuzz::expectInputErrorOnly([&] { ilme::sensors::readSensors({path}, {}); });
  const std::string text(reinterpret_cast<const char*>(data), size);
  ilme::fuzz::expectInputErrorOnly(
      [&] { ilme::sensors::parseGenericCsv(text, "sensors.csv", {}); });
  return 0;
}
