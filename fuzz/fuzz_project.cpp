// The project file (docs/formats.md, "Project"), from memory: its paths resolve against the
// folder of the name it is given.
#include "fuzz_support.hpp"
#include "ilme/pipeline/project.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ilme::fuzz::expectInputErrorOnly(
      [&] { ilme::pipeline::parseProject(text, ilme::fuzz::scratch() / "shoot.json"); });
  return 0;
}
