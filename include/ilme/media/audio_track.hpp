// AudioTrack: the sound of a recording as float PCM, cut by time and written as WAV (preview plays
// it against the animation, export ships it beside the animation).
//
// Clock: sample frame i of a decoded track plays at i / sample_rate_hz seconds on the same clock
// as VideoFrame::time_ms of the same file. If the audio stream starts after that clock's 0 (its
// first pts is positive) the gap is filled with silence; audio before 0 (encoder priming the
// container marks for skipping) is dropped, as players do.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "ilme/model/progress.hpp"
#include "ilme/model/status.hpp"

namespace ilme::media {

struct AudioDecodeOptions {
  int sample_rate_hz = 48000;  // output rate, Hz; default 48000; 0 keeps the stream's own rate
                               // (libswresample converts otherwise; 16000 is enough for lip sync)
  bool mono = true;            // true mixes down to one channel; false keeps the stream's channels
  Status validate() const;
};

// One cut of a recording's audio for AudioTrack::writeWavCuts.
struct AudioCut {
  std::int64_t start_ms = 0;  // as AudioTrack::cut's [start_ms, end_ms)
  std::int64_t end_ms = 0;
  std::filesystem::path wav;  // where the cut goes
};

struct AudioTrack {
  int sample_rate_hz = 0;
  int channels = 0;
  std::vector<float> samples;  // interleaved, channels per sample frame, nominally -1..1

  std::int64_t frameCount() const;  // sample frames (samples.size() / channels)
  std::int64_t durationMs() const;  // frameCount() / rate, rounded to the nearest ms

  // Decodes the best audio stream of `path`. Throws InputError naming the file if it is missing,
  // unreadable or has no audio stream. Packets the decoder rejects are skipped (counted in
  // `corrupt_packets` when a pointer is given).
  static AudioTrack decode(const std::filesystem::path& path,
                           const AudioDecodeOptions& options = {}, const Progress& progress = {},
                           std::int64_t* corrupt_packets = nullptr);

  // Sample-exact cut [start_ms, end_ms): from sample frame round(start_ms * rate / 1000) up to (not
  // including) round(end_ms * rate / 1000). The part past the end of the track is silence, so the
  // result always has exactly that many frames. Throws InputError if start_ms < 0 or
  // end_ms < start_ms.
  AudioTrack cut(std::int64_t start_ms, std::int64_t end_ms) const;

  // Writes a 16-bit PCM WAV (RIFF) atomically; samples are clamped to -1..1 and scaled by 32767.
  void writeWav(const std::filesystem::path& path) const;

  // Long recordings: decodes the best audio stream of `path` as decode() does and writes each cut
  // as decode(path).cut(start_ms, end_ms).writeWav(wav) would, byte for byte, without holding the
  // track: the samples go to the cuts' files as they are decoded (memory stays flat however long
  // the recording is). Each file is atomic and appears only when every cut is whole. Returns each
  // cut's sample frames. Throws as decode() and cut() do.
  static std::vector<std::int64_t> writeWavCuts(const std::filesystem::path& path,
                                                const std::vector<AudioCut>& cuts,
                                                const AudioDecodeOptions& options = {},
                                                const Progress& progress = {},
                                                std::int64_t* corrupt_packets = nullptr);

  // Reads a PCM WAV (16-bit integer or 32-bit float; 16-bit values divided by 32768). Throws
  // InputError naming the file when it is not such a WAV.
  static AudioTrack readWav(const std::filesystem::path& path);
};

}  // namespace ilme::media
