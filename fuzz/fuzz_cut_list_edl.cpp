// The cut list as a CMX 3600 EDL. The first byte picks the video's frame rate (EDL timecodes are
// in frames), among the rates phones and editors use, and a few odd ones.
#include "fuzz_support.hpp"
#include "ilme/pipeline/cut_list.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const double kRates[] = {30.0,  29.97, 25.0, 24.0, 23.976, 60.0, 59.94, 50.0,
                                  120.0, 240.0, 1.0,  0.5,  1000.0, 1e-9, 0.0,   -1.0};
  if (size == 0) return 0;
  const double fps = kRates[data[0] % (sizeof(kRates) / sizeof(kRates[0]))];
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  ilme::fuzz::expectInputErrorOnly([&] { ilme::pipeline::parseEdl(text, fps, "cuts.edl"); });
  return 0;
}
