// The video probe on malformed containers, from memory (FFmpeg custom I/O, no protocol): open
// (the probe every command and the studio run first), list the frame times (the studio's
// timeline), decode the first frames and seek.
#include <memory>

#include "fuzz_support.hpp"
#include "ilme/media/video_source.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto bytes = std::make_shared<const std::string>(reinterpret_cast<const char*>(data), size);
  ilme::fuzz::expectInputErrorOnly([&] {
    ilme::media::VideoSource video(bytes, "capture.mp4", {.colour = true, .decoder_threads = 1});
    for (int i = 0; i < 3 && video.next(); ++i) {
    }
    const std::vector<std::int64_t>& times = video.frameTimesMs();
    if (!times.empty()) video.frameAt(times[times.size() / 2]);
  });
  return 0;
}
