// The project file (docs/formats.md, "Project file"): JSON whose paths are resolved against the
// project's folder.
#include "fuzz_support.hpp"
#include "ilme/pipeline/project.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ilme::fuzz::writeFile("shoot.json", data, size);
  ilme::fuzz::expectInputErrorOnly([&] { ilme::pipeline::loadProject(path); });
  return 0;
}
