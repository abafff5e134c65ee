// The calibration file made by `ilme calibrate` (docs/formats.md, "Calibration"), and the hand
// markers file that `ilme calibrate --markers` reads.
#include "fuzz_support.hpp"
#include "ilme/markers/calibration.hpp"
#include "ilme/markers/layout.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const ilme::markers::MarkerLayout layout = ilme::markers::defaultMarkerLayout();
  const std::string text(reinterpret_cast<const char*>(data), size);
  ilme::fuzz::expectInputErrorOnly(
      [&] { ilme::markers::parseCalibration(text, "calibration.json"); });
  ilme::fuzz::expectInputErrorOnly(
      [&] { ilme::markers::parseHandMarkers(text, "markers.json", layout); });
  return 0;
}
