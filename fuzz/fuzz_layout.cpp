// A marker layout (assets/layouts/*.json, docs/formats.md "Marker layout").
#include "fuzz_support.hpp"
#include "ilme/markers/layout.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ilme::fuzz::expectInputErrorOnly([&] { ilme::markers::parseMarkerLayout(text, "layout.json"); });
  return 0;
}
