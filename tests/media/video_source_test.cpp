#include "ilme/media/video_source.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "ilme/model/status.hpp"
#include "media/clips.hpp"
#include "test_support.hpp"

using namespace ilme;
using namespace ilme::test;
using media::VideoFrame;
using media::VideoSource;
namespace fs = std::filesystem;

namespace {

// Decodes every frame and checks its time against ffprobe's pts_time and its burnt-in number
// against its display index.
void requireTimesMatchFfprobe(const fs::path& clip) {
  const std::vector<double> truth = ffprobeFrameTimes(clip);
  REQUIRE(truth.size() > 10);
  VideoSource source(clip);
  std::size_t i = 0;
  while (auto frame = source.next()) {
    INFO(clip.filename().string() << " frame " << i);
    REQUIRE(i < truth.size());
    CHECK(std::abs(static_cast<double>(frame->time_ms) - truth[i] * 1000.0) <= 0.5 + 1e-6);
    CHECK(frame->index == static_cast<std::int64_t>(i));
    CHECK(readNumber(*frame) == static_cast<int>(i));
    ++i;
  }
  CHECK(i == truth.size());
  CHECK(source.summary().frames == static_cast<std::int64_t>(truth.size()));
  CHECK(source.summary().decodeErrors() == 0);
  CHECK_FALSE(source.summary().truncated);
}

bool hasEncoder(const std::string& name) {
  return captureOutput("ffmpeg -hide_banner -encoders 2>/dev/null").find(" " + name + " ") !=
         std::string::npos;
}

}  // namespace

TEST_CASE("frame times of a variable frame rate MP4 with B-frames equal ffprobe's pts_time") {
  TempDir dir;
  const fs::path clip = makeVfrClip(dir.path(), "vfr.mp4");
  // The clip really is variable rate: its frame intervals differ.
  const auto truth = ffprobeFrameTimes(clip);
  REQUIRE(truth.size() == 60);
  CHECK(std::abs((truth[4] - truth[3]) - (truth[2] - truth[1])) > 0.01);
  requireTimesMatchFfprobe(clip);
}

TEST_CASE("frame times in MOV and MKV containers equal ffprobe's pts_time") {
  TempDir dir;
  requireTimesMatchFfprobe(makeVfrClip(dir.path(), "vfr.mov"));
  requireTimesMatchFfprobe(makeVfrClip(dir.path(), "vfr.mkv"));
}

TEST_CASE("a stream that does not start at 0 keeps its offset as ffprobe reports it") {
  TempDir dir;
  const fs::path clip = makeNumberedClip(dir.path(), "offset.mkv", 30,
                                         "-c:v libx264 -bf 2 -qp 4 -output_ts_offset 2.5");
  requireTimesMatchFfprobe(clip);
  VideoSource source(clip);
  CHECK(source.info().start_time_ms == 2500);
  CHECK(source.next()->time_ms == 2500);
}

TEST_CASE("an MP4 with an edit list that skips its first frames starts where ffprobe starts") {
  TempDir dir;
  const fs::path full =
      makeNumberedClip(dir.path(), "full.mp4", 45, "-c:v libx264 -bf 3 -g 15 -qp 4");
  // A stream-copy cut that does not land on a keyframe: the MP4 muxer writes an edit list and the
  // demuxer marks the frames before the cut for discard.
  const fs::path cut = dir / "cut.mp4";
  REQUIRE(runQuiet("ffmpeg -nostdin -v error -y -ss 0.5 -i " + quoted(full) + " -c copy " +
                   quoted(cut)) == 0);
  const auto truth = ffprobeFrameTimes(cut);
  REQUIRE(truth.size() > 10);
  VideoSource source(cut);
  std::vector<VideoFrame> frames;
  while (auto frame = source.next()) frames.push_back(*frame);
  REQUIRE(frames.size() == truth.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    CHECK(std::abs(frames[i].time_ms - truth[i] * 1000.0) <= 0.5 + 1e-6);
  }
  // Consecutive numbers: no discarded frame slipped through.
  for (std::size_t i = 1; i < frames.size(); ++i) {
    CHECK(readNumber(frames[i]) == readNumber(frames[i - 1]) + 1);
  }
}

TEST_CASE("HEVC video decodes with ffprobe's frame times") {
  if (!hasEncoder("libx265")) {
    WARN("ffmpeg has no libx265 encoder here; HEVC not checked");
    return;
  }
  TempDir dir;
  requireTimesMatchFfprobe(makeVfrClip(
      dir.path(), "vfr_hevc.mkv", 40,
      "-c:v libx265 -x265-params log-level=none:bframes=3:keyint=12 -qp 4 -pix_fmt yuv420p"));
}

TEST_CASE("10-bit HEVC gives 8-bit luma through the conversion path") {
  if (!hasEncoder("libx265")) return;
  TempDir dir;
  const fs::path clip =
      makeNumberedClip(dir.path(), "ten_bit.mp4", 12,
                       "-c:v libx265 -x265-params log-level=none -qp 4 -pix_fmt yuv420p10le");
  VideoSource source(clip);
  int n = 0;
  while (auto frame = source.next()) CHECK(readNumber(*frame) == n++);
  CHECK(n == 12);
}

TEST_CASE("a rotated phone clip gives images in the displayed orientation, as ffmpeg shows them") {
  TempDir dir;
  // A bright block in the stored image's top-left corner and a dimmer one at its right edge.
  const fs::path plain = dir / "plain.mp4";
  REQUIRE(runQuiet("ffmpeg -nostdin -v error -y -f lavfi -i \"color=black:size=96x64:rate=10,"
                   "drawbox=x=0:y=0:w=16:h=16:color=white:t=fill,"
                   "drawbox=x=80:y=24:w=16:h=16:color=gray:t=fill\" -t 0.5 -c:v libx264 -qp 0 "
                   "-pix_fmt yuv420p " +
                   quoted(plain)) == 0);
  for (const int tag : {90, 180, 270}) {
    const fs::path rotated = dir / ("rotated" + std::to_string(tag) + ".mp4");
    REQUIRE(runQuiet("ffmpeg -nostdin -v error -y -i " + quoted(plain) +
                     " -c copy -metadata:s:v:0 rotate=" + std::to_string(tag) + " " +
                     quoted(rotated)) == 0);
    // The oracle: ffmpeg's own autorotated first frame; its Y plane is the luma.
    const fs::path oracle = dir / "oracle.yuv";
    REQUIRE(runQuiet("ffmpeg -nostdin -v error -y -i " + quoted(rotated) +
                     " -frames:v 1 -f rawvideo -pix_fmt yuv420p " + quoted(oracle)) == 0);
    const std::string expected = readText(oracle).substr(0, 96 * 64);

    VideoSource source(rotated, {.colour = true});
    INFO("rotate tag " << tag << ", rotation applied " << source.info().rotation_deg);
    const bool swapped = tag != 180;
    CHECK(source.info().width == (swapped ? 64 : 96));
    CHECK(source.info().height == (swapped ? 96 : 64));
    CHECK(source.info().coded_width == 96);
    const auto frame = source.next();
    REQUIRE(frame);
    REQUIRE(frame->luma.size() == expected.size());
    int differing = 0;
    for (std::size_t i = 0; i < expected.size(); ++i) {
      if (std::abs(int(frame->luma[i]) - int(static_cast<std::uint8_t>(expected[i]))) > 2) {
        ++differing;
      }
    }
    CHECK(differing == 0);
    // The colour image is rotated the same way: the white block is white in BGR too.
    REQUIRE(frame->bgr.size() == frame->luma.size() * 3);
    std::size_t brightest = 0;
    for (std::size_t i = 0; i < frame->luma.size(); ++i) {
      if (frame->luma[i] > frame->luma[brightest]) brightest = i;
    }
    CHECK(frame->bgr[brightest * 3] > 200);
    CHECK(frame->bgr[brightest * 3 + 1] > 200);
    CHECK(frame->bgr[brightest * 3 + 2] > 200);
  }
}

TEST_CASE("frameAt returns exactly the frame shown at a time, forwards and backwards") {
  TempDir dir;
  const fs::path clip = makeVfrClip(dir.path(), "seek.mp4", 90);
  const auto truth_s = ffprobeFrameTimes(clip);
  REQUIRE(truth_s.size() == 90);
  std::vector<std::int64_t> truth;
  for (double t : truth_s) truth.push_back(std::llround(t * 1000.0));
  // The frame shown at t: the last frame whose time is <= t.
  auto shownAt = [&](std::int64_t t) {
    int k = 0;
    while (k + 1 < static_cast<int>(truth.size()) && truth[k + 1] <= t) ++k;
    return k;
  };
  VideoSource source(clip);
  REQUIRE(source.frameTimesMs() == truth);
  std::mt19937 random(7);
  std::vector<std::int64_t> times = {
      truth[89], truth[0],  truth[45], truth[45] - 1, truth[12] + 1, truth[11],
      truth[13], truth[88], 0,         truth[30]};
  std::uniform_int_distribution<std::int64_t> any(0, truth.back());
  for (int i = 0; i < 25; ++i) times.push_back(any(random));
  for (std::int64_t t : times) {
    INFO("t = " << t << " ms");
    const VideoFrame frame = source.frameAt(t);
    CHECK(readNumber(frame) == shownAt(t));
    CHECK(frame.index == shownAt(t));
    CHECK(frame.time_ms == truth[shownAt(t)]);
  }
  // After frameAt, next() goes on with the following frame; stepping goes both ways.
  source.frameAt(truth[40]);
  CHECK(readNumber(*source.next()) == 41);
  CHECK(readNumber(*source.nextFrame()) == 42);
  CHECK(readNumber(*source.previousFrame()) == 41);
  CHECK(readNumber(*source.previousFrame()) == 40);
  source.frameAt(truth[0]);
  CHECK_FALSE(source.previousFrame());
  source.frameAt(truth[89]);
  CHECK_FALSE(source.nextFrame());
}

TEST_CASE("frameAt before the first frame gives the first and past the end is an error") {
  TempDir dir;
  const fs::path clip =
      makeNumberedClip(dir.path(), "late.mkv", 20, "-c:v libx264 -qp 4 -output_ts_offset 1");
  VideoSource source(clip);
  CHECK(readNumber(source.frameAt(0)) == 0);
  CHECK(readNumber(source.frameAt(1000 + 19 * 33 + 10)) == 19);
  try {
    source.frameAt(60000);
    FAIL("no error for a time beyond the end");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Catch::Contains("late.mkv") && Catch::Contains("beyond the end"));
  }
}

TEST_CASE("colour frames are filled only when asked for") {
  TempDir dir;
  const fs::path clip =
      makeNumberedClip(dir.path(), "c.mp4", 3, "-c:v libx264 -qp 4 -pix_fmt yuv420p");
  VideoSource grey(clip);
  const auto g = grey.next();
  CHECK(g->bgr.empty());
  CHECK(g->luma.size() == 320u * 240u);
  VideoSource colour(clip, {.colour = true});
  const auto c = colour.next();
  REQUIRE(c->bgr.size() == 320u * 240u * 3u);
  // The first bit block of frame 0 is dark, the pattern's grey values stay grey.
  const std::size_t at = (kTop + 12) * 320 + kLeft + 12;
  CHECK(c->bgr[at * 3] < 40);
  CHECK(std::abs(int(c->bgr[at * 3]) - int(c->bgr[at * 3 + 2])) <= 3);
}

TEST_CASE("bad video files fail with a message naming the file and the problem") {
  TempDir dir;
  auto messageOf = [](const fs::path& path) -> std::string {
    try {
      VideoSource source(path);
      while (source.next()) {
      }
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  SECTION("a missing file") {
    CHECK_THAT(messageOf(dir / "nope.mp4"),
               Catch::Contains("nope.mp4") && Catch::Contains("no such file"));
  }
  SECTION("a zero-length file") {
    writeText(dir / "empty.mp4", "");
    CHECK_THAT(messageOf(dir / "empty.mp4"),
               Catch::Contains("empty.mp4") && Catch::Contains("empty"));
  }
  SECTION("a file that is not a video") {
    writeText(dir / "notes.mp4", "frame,time_ms\n1,2\nthis is a text file, not a video\n");
    CHECK_THAT(messageOf(dir / "notes.mp4"),
               Catch::Contains("notes.mp4") && Catch::Contains("not a video"));
  }
  SECTION("an audio file with no video") {
    const fs::path audio = dir / "voice.m4a";
    REQUIRE(runQuiet("ffmpeg -nostdin -v error -y -f lavfi -i sine=frequency=440:duration=1 "
                     "-c:a aac " +
                     quoted(audio)) == 0);
    CHECK_THAT(messageOf(audio), Catch::Contains("voice.m4a") && Catch::Contains("no video"));
  }
  SECTION("an MP4 cut short before its index was written") {
    const fs::path clip = makeNumberedClip(dir.path(), "whole.mp4", 30, "-c:v libx264 -qp 4");
    const std::string bytes = readText(clip);
    // The moov atom is at the end of ffmpeg's MP4: keep only the first half.
    writeText(dir / "cut.mp4", bytes.substr(0, bytes.size() / 2));
    CHECK_THAT(messageOf(dir / "cut.mp4"), Catch::Contains("cut.mp4") && Catch::Contains("index") &&
                                               Catch::Contains("cut short"));
  }
}

TEST_CASE("an MP4 cut mid-stream is reported as truncated after its last whole frames") {
  TempDir dir;
  const fs::path clip =
      makeNumberedClip(dir.path(), "fast.mp4", 60, "-c:v libx264 -qp 4 -movflags +faststart");
  // Cut in the middle of packet 30 (decode order = display order without B-frames).
  const PacketPlace packet = videoPackets(clip).at(30);
  const std::string bytes = readText(clip);
  writeText(dir / "half.mp4", bytes.substr(0, packet.pos + packet.size / 2));
  VideoSource source(dir / "half.mp4");
  int n = 0;
  while (auto frame = source.next()) {
    CHECK(readNumber(*frame) == n);
    ++n;
  }
  CHECK(n >= 28);
  CHECK(n <= 30);
  CHECK(source.summary().truncated);
  CHECK_THAT(source.summary().brief(), Catch::Contains("cut short"));
}

TEST_CASE("corrupt bytes in the middle are counted and decoding goes on to the end") {
  TempDir dir;
  const fs::path clip = makeNumberedClip(dir.path(), "good.mp4", 60,
                                         "-c:v libx264 -qp 10 -g 10 -movflags +faststart");
  corruptPacket(clip, dir / "bad.mp4", 25);
  VideoSource source(dir / "bad.mp4");
  int n = 0;
  int last = -1;
  while (auto frame = source.next()) {
    ++n;
    last = readNumber(*frame);
    // The display index still counts the frame the decoder had to drop.
    if (frame->index >= 30) CHECK(frame->index == last);
  }
  CHECK(source.summary().decodeErrors() > 0);
  CHECK(n >= 50);
  CHECK(last == 59);
  CHECK_FALSE(source.summary().truncated);
}
