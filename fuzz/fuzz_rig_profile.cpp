// The rig profile JSON (docs/formats.md, "Rig profile"), from memory, checked against the default
// layout's markers as `ilme process` does.
#include "fuzz_support.hpp"
#include "ilme/markers/layout.hpp"
#include "ilme/rig/rig_profile.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<std::string> markers = ilme::markers::defaultMarkerLayout().ids();
  const std::string text(reinterpret_cast<const char*>(data), size);
  ilme::fuzz::expectInputErrorOnly([&] {
    const ilme::rig::RigProfile rig = ilme::rig::rigProfileFromJson(text, "rig.json");
    rig.requireMarkers(markers, "rig.json");
  });
  return 0;
}
