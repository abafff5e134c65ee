// The .ilmeanim file as Ilme's own tools read it (`ilme export`, `ilme render`).
#include "fuzz_support.hpp"
#include "ilme/animation/animation_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ilme::fuzz::writeFile("shoot.ilmeanim", data, size);
  ilme::fuzz::expectInputErrorOnly([&] { ilme::animation::readAnimationFile(path); });
  return 0;
}
