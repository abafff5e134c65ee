// The cut list as CSV (docs/formats.md, "Cut list"), and as a file whose kind is detected.
#include "fuzz_support.hpp"
#include "ilme/pipeline/cut_list.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ilme::fuzz::expectInputErrorOnly([&] { ilme::pipeline::parseCutListCsv(text, "cuts.csv"); });
  const auto path = ilme::fuzz::writeFile("cuts.csv", data, size);
  ilme::fuzz::expectInputErrorOnly([&] { ilme::pipeline::readCutList(path, 30.0); });
  return 0;
}
