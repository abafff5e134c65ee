// A rig profile (assets/rigs/default.json, docs/formats.md "Rig profile"), checked against the
// default layout's markers as `ilme process` does.
#include "fuzz_support.hpp"
#include "ilme/markers/layout.hpp"
#include "ilme/rig/rig_profile.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<std::string> markers = ilme::markers::defaultMarkerLayout().ids();
  const auto path = ilme::fuzz::writeFile("rig.json", data, size);
  ilme::fuzz::expectInputErrorOnly([&] {
    const ilme::rig::RigProfile rig = ilme::rig::readRigProfile(path);
    rig.requireMarkers(markers, path.string());
  });
  return 0;
}
