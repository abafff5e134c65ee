#include "ilme/media/audio_track.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <fstream>

#include "ilme/model/status.hpp"
#include "media/clips.hpp"
#include "test_support.hpp"

using namespace ilme;
using namespace ilme::test;
using media::AudioDecodeOptions;
using media::AudioTrack;
namespace fs = std::filesystem;

namespace {

// The value of source sample i: a sawtooth whose every sample is distinct within 2000 samples and
// exactly representable in 16 bits, so positions can be read back from values.
std::int16_t sawtooth(std::int64_t i) { return static_cast<std::int16_t>((i % 2000) * 16 - 16000); }

// A MOV with lossless PCM audio of `samples` sawtooth samples at `rate` (and a short video).
fs::path makePcmClip(const fs::path& dir, int rate, std::int64_t samples, int channels = 1,
                     const std::string& audio_input_args = "") {
  const fs::path raw = dir / "audio.s16";
  {
    std::ofstream out(raw, std::ios::binary);
    for (std::int64_t i = 0; i < samples; ++i) {
      for (int c = 0; c < channels; ++c) {
        const std::int16_t v = c == 0 ? sawtooth(i) : static_cast<std::int16_t>(-sawtooth(i));
        out.write(reinterpret_cast<const char*>(&v), 2);
      }
    }
  }
  const fs::path clip = dir / "pcm.mov";
  const std::string command =
      "ffmpeg -nostdin -v error -y -f lavfi -i color=gray:size=64x48:rate=10 " + audio_input_args +
      " -f s16le -ar " + std::to_string(rate) + " -ac " + std::to_string(channels) + " -i " +
      quoted(raw) + " -map 0:v -map 1:a -t " + std::to_string(double(samples) / rate) +
      " -c:v libx264 -c:a pcm_s16le " + quoted(clip);
  REQUIRE(runQuiet(command) == 0);
  return clip;
}

}  // namespace

TEST_CASE("decoded PCM audio keeps every sample at its place") {
  TempDir dir;
  const fs::path clip = makePcmClip(dir.path(), 8000, 16000);
  AudioDecodeOptions keep;
  keep.sample_rate_hz = 0;
  const AudioTrack track = AudioTrack::decode(clip, keep);
  CHECK(track.sample_rate_hz == 8000);
  CHECK(track.channels == 1);
  REQUIRE(track.frameCount() == 16000);
  CHECK(track.durationMs() == 2000);
  for (std::int64_t i = 0; i < track.frameCount(); i += 97) {
    CHECK(track.samples[i] == Approx(sawtooth(i) / 32768.0).margin(1e-6));
  }
}

TEST_CASE("an audio cut is sample exact: start at round(start_ms * rate / 1000)") {
  TempDir dir;
  const fs::path clip = makePcmClip(dir.path(), 44100, 44100);
  AudioDecodeOptions keep;
  keep.sample_rate_hz = 0;
  const AudioTrack track = AudioTrack::decode(clip, keep);
  REQUIRE(track.frameCount() == 44100);
  // 123 ms at 44.1 kHz = 5424.3 -> 5424; 456 ms = 20109.6 -> 20110.
  const AudioTrack cut = track.cut(123, 456);
  REQUIRE(cut.frameCount() == 20110 - 5424);
  CHECK(cut.samples.front() == Approx(sawtooth(5424) / 32768.0).margin(1e-6));
  CHECK(cut.samples.back() == Approx(sawtooth(20109) / 32768.0).margin(1e-6));
  // 5 ms = 220.5 -> rounds half up to 221.
  CHECK(track.cut(5, 1000).samples.front() == Approx(sawtooth(221) / 32768.0).margin(1e-6));
  // Past the end: silence, so the length is still exact.
  const AudioTrack tail = track.cut(900, 1100);
  REQUIRE(tail.frameCount() == 48510 - 39690);
  CHECK(tail.samples[44100 - 39690 - 1] != 0.0f);
  CHECK(tail.samples[44100 - 39690] == 0.0f);
  CHECK(tail.samples.back() == 0.0f);
  CHECK_THROWS_AS(track.cut(-1, 10), InputError);
  CHECK_THROWS_AS(track.cut(20, 10), InputError);
}

TEST_CASE("a WAV written from a track reads back sample for sample") {
  TempDir dir;
  const fs::path clip = makePcmClip(dir.path(), 16000, 8000, 2);
  AudioDecodeOptions stereo;
  stereo.sample_rate_hz = 0;
  stereo.mono = false;
  const AudioTrack track = AudioTrack::decode(clip, stereo);
  REQUIRE(track.channels == 2);
  REQUIRE(track.frameCount() == 8000);
  CHECK(track.samples[2 * 100 + 1] == Approx(-track.samples[2 * 100]).margin(1e-4));
  const fs::path wav = dir / "voice.wav";
  track.cut(250, 500).writeWav(wav);
  CHECK(fs::file_size(wav) == 44u + 4000u * 2u * 2u);
  const AudioTrack back = AudioTrack::readWav(wav);
  CHECK(back.sample_rate_hz == 16000);
  CHECK(back.channels == 2);
  REQUIRE(back.frameCount() == 4000);
  for (std::int64_t i = 0; i < 4000; i += 37) {
    CHECK(back.samples[2 * i] == Approx(sawtooth(4000 + i) / 32768.0).margin(1.0 / 16384));
  }
  // ffprobe agrees on what was written.
  const std::string probe = captureOutput(
      "ffprobe -v error -show_entries stream=codec_name,sample_rate,channels -of csv=p=0 " +
      quoted(wav));
  CHECK_THAT(probe, Catch::Contains("pcm_s16le,16000,2"));
}

TEST_CASE("audio is resampled to the rate asked for and mixed to mono") {
  TempDir dir;
  const fs::path clip = dir / "tone.mp4";
  REQUIRE(runQuiet("ffmpeg -nostdin -v error -y -f lavfi -i color=black:size=64x48:rate=10 -f "
                   "lavfi -i sine=frequency=1000:sample_rate=48000 -ac 2 -t 2 -c:v libx264 -c:a "
                   "aac -shortest " +
                   quoted(clip)) == 0);
  AudioDecodeOptions options;
  options.sample_rate_hz = 16000;
  const AudioTrack track = AudioTrack::decode(clip, options);
  CHECK(track.sample_rate_hz == 16000);
  CHECK(track.channels == 1);
  CHECK(std::abs(track.frameCount() - 32000) < 800);
  // 1 kHz: about 2000 sign changes a second in the steady middle second.
  int crossings = 0;
  for (std::int64_t i = 8001; i < 24000; ++i) {
    if ((track.samples[i - 1] < 0) != (track.samples[i] < 0)) ++crossings;
  }
  CHECK(crossings == Approx(2000).margin(20));
}

TEST_CASE("audio that starts late is placed on the video's clock with silence before it") {
  TempDir dir;
  const fs::path clip = makePcmClip(dir.path(), 8000, 8000, 1, "-itsoffset 0.5");
  AudioDecodeOptions keep;
  keep.sample_rate_hz = 0;
  const AudioTrack track = AudioTrack::decode(clip, keep);
  // The first source sample plays at 500 ms = sample 4000.
  REQUIRE(track.frameCount() >= 4000 + 4000);
  CHECK(track.samples[3999] == 0.0f);
  CHECK(track.samples[4000] == Approx(sawtooth(0) / 32768.0).margin(1e-6));
  CHECK(track.samples[4123] == Approx(sawtooth(123) / 32768.0).margin(1e-6));
}

TEST_CASE("audio errors name the file and the problem") {
  TempDir dir;
  const fs::path silent = dir / "silent.mp4";
  REQUIRE(runQuiet("ffmpeg -nostdin -v error -y -f lavfi -i color=black:size=64x48:rate=10 -t 1 "
                   "-c:v libx264 " +
                   quoted(silent)) == 0);
  CHECK_THROWS_WITH(AudioTrack::decode(silent),
                    Catch::Contains("silent.mp4") && Catch::Contains("no audio"));
  CHECK_THROWS_WITH(AudioTrack::decode(dir / "gone.mp4"), Catch::Contains("gone.mp4"));
  writeText(dir / "bad.wav", "RIFF....WAVEjunk");
  CHECK_THROWS_WITH(AudioTrack::readWav(dir / "bad.wav"), Catch::Contains("bad.wav"));
  writeText(dir / "text.wav", "hello");
  CHECK_THROWS_WITH(AudioTrack::readWav(dir / "text.wav"), Catch::Contains("not a WAV"));
}

TEST_CASE("audio cuts streamed into their files equal whole-track cuts byte for byte") {
  TempDir dir;
  // Late start (silence first), two channels resampled and mixed, cuts inside, overlapping, at
  // the very start, and past the end of the track (silence).
  const fs::path clip = makePcmClip(dir.path(), 8000, 24000, 2, "-itsoffset 0.25");
  const std::vector<std::pair<std::int64_t, std::int64_t>> spans = {
      {0, 400}, {120, 1337}, {1000, 2000}, {2900, 3600}, {5000, 5010}, {700, 700}};
  for (int rate : {0, 48000}) {
    INFO("rate " << rate);
    AudioDecodeOptions options;
    options.sample_rate_hz = rate;
    const AudioTrack whole = AudioTrack::decode(clip, options);
    std::vector<media::AudioCut> cuts;
    for (std::size_t i = 0; i < spans.size(); ++i) {
      cuts.push_back(
          {spans[i].first, spans[i].second, dir / ("streamed" + std::to_string(i) + ".wav")});
    }
    const std::vector<std::int64_t> frames = AudioTrack::writeWavCuts(clip, cuts, options);
    REQUIRE(frames.size() == spans.size());
    for (std::size_t i = 0; i < spans.size(); ++i) {
      INFO("cut " << spans[i].first << " to " << spans[i].second);
      const AudioTrack cut = whole.cut(spans[i].first, spans[i].second);
      const fs::path expected = dir / ("whole" + std::to_string(i) + ".wav");
      cut.writeWav(expected);
      CHECK(frames[i] == cut.frameCount());
      CHECK(readText(cuts[i].wav) == readText(expected));
    }
  }
}

TEST_CASE("streamed audio cuts refuse a bad cut and a file without sound, writing nothing") {
  TempDir dir;
  const fs::path clip = makePcmClip(dir.path(), 8000, 8000);
  CHECK_THROWS_AS(AudioTrack::writeWavCuts(clip, {{500, 100, dir / "bad.wav"}}), InputError);
  CHECK_FALSE(fs::exists(dir / "bad.wav"));
  const fs::path silent = dir / "silent.mp4";
  REQUIRE(runQuiet("ffmpeg -nostdin -v error -y -f lavfi -i color=black:size=64x48:rate=10 -t 1 "
                   "-c:v libx264 " +
                   quoted(silent)) == 0);
  try {
    AudioTrack::writeWavCuts(silent, {{0, 100, dir / "none.wav"}});
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Catch::Contains("silent.mp4") && Catch::Contains("no audio stream"));
  }
  CHECK_FALSE(fs::exists(dir / "none.wav"));
}
