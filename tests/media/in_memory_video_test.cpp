// A video held in memory (VideoSource over FFmpeg's custom I/O, as the fuzz target reads it):
// the same frames, times and seeks as the file, and errors that name it.
#include <catch2/catch.hpp>
#include <fstream>
#include <memory>
#include <sstream>

#include "ilme/media/video_source.hpp"
#include "ilme/model/status.hpp"
#include "media/clips.hpp"
#include "test_support.hpp"

using namespace ilme;
using namespace ilme::test;
namespace fs = std::filesystem;

namespace {

std::shared_ptr<const std::string> bytesOf(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return std::make_shared<const std::string>(buffer.str());
}

}  // namespace

TEST_CASE("a video read from memory gives the frames, times and seeks of the file") {
  TempDir dir;
  const fs::path clip = makeVfrClip(dir.path(), "vfr.mp4", 40);
  media::VideoSource file(clip);
  media::VideoSource memory(bytesOf(clip), clip.string());
  CHECK(memory.info().width == file.info().width);
  CHECK(memory.frameTimesMs() == file.frameTimesMs());
  REQUIRE(memory.frameTimesMs().size() == 40);
  for (int i = 0; i < 5; ++i) {
    const auto a = file.next();
    const auto b = memory.next();
    REQUIRE(a);
    REQUIRE(b);
    CHECK(b->time_ms == a->time_ms);
    CHECK(readNumber(*b) == i);
  }
  // A seek backwards and one forwards land on the numbered frames.
  for (int index : {31, 2, 17}) {
    const auto frame = memory.frameAt(memory.frameTimesMs()[index]);
    CHECK(readNumber(frame) == index);
  }
}

TEST_CASE("bytes that are no video are refused from memory by name") {
  CHECK_THROWS_WITH(
      media::VideoSource(std::make_shared<const std::string>("nonsense bytes"), "card/capture.mp4"),
      Catch::Contains("card/capture.mp4") && Catch::Contains("not a video file"));
  CHECK_THROWS_WITH(media::VideoSource(std::make_shared<const std::string>(), "card/empty.mp4"),
                    Catch::Contains("card/empty.mp4") && Catch::Contains("empty"));
}
