// The video probe on malformed containers: open (the probe every command and the studio run
// first), list the frame times (the studio's timeline), decode the first frames and seek.
#include "fuzz_support.hpp"
#include "ilme/media/video_source.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ilme::fuzz::writeFile("capture.mp4", data, size);
  ilme::fuzz::expectInputErrorOnly([&] {
    ilme::media::VideoSource video(path, {.colour = true, .decoder_threads = 1});
    for (int i = 0; i < 3 && video.next(); ++i) {
    }
    const std::vector<std::int64_t>& times = video.frameTimesMs();
    if (!times.empty()) video.frameAt(times[times.size() / 2]);
  });
  return 0;
}
