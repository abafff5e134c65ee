#include "ilme/media/audio_track.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>

#include "ffmpeg_util.hpp"
#include "ilme/model/atomic_file.hpp"

extern "C" {
#include <libavutil/channel_layout.h>
#include <libavutil/opt.h>
#include <libswresample/swresample.h>
}

namespace ilme::media {

namespace fs = std::filesystem;

Status AudioDecodeOptions::validate() const {
  if (sample_rate_hz != 0 && (sample_rate_hz < 1000 || sample_rate_hz > 384000)) {
    return Status::invalid("sample_rate_hz = " + std::to_string(sample_rate_hz) +
                           ": must be 0 (keep the stream's rate) or 1000 to 384000");
  }
  return Status::ok();
}

std::int64_t AudioTrack::frameCount() const {
  return channels > 0 ? static_cast<std::int64_t>(samples.size()) / channels : 0;
}

std::int64_t AudioTrack::durationMs() const {
  if (sample_rate_hz <= 0) return 0;
  return (frameCount() * 1000 + sample_rate_hz / 2) / sample_rate_hz;
}

namespace {

// round(ms * rate / 1000) for ms >= 0, in integers.
std::int64_t sampleAt(std::int64_t ms, int rate) { return (ms * rate + 500) / 1000; }

struct SwrDeleter {
  void operator()(SwrContext* context) const { swr_free(&context); }
};

}  // namespace

namespace {

// What the decoder hands on: the format once, then the sample frames in clock order from frame 0
// (a late start's silence included), `count` frames interleaved at a time.
struct AudioSink {
  std::function<void(int sample_rate_hz, int channels)> on_format;
  std::function<void(const float* samples, std::int64_t count)> on_samples;
};

// The decoding behind AudioTrack::decode, streamed: nothing of the track is kept here.
void decodeStream(const fs::path& path, const AudioDecodeOptions& options, const Progress& progress,
                  std::int64_t* corrupt_packets, const AudioSink& sink) {
  throwIfInvalid(options.validate(), "AudioDecodeOptions");
  detail::FormatPtr format = detail::openMediaFile(path);
  const int index = av_find_best_stream(format.get(), AVMEDIA_TYPE_AUDIO, -1, -1, nullptr, 0);
  if (index < 0) {
    throw InputError(path.string() +
                     ": has no audio stream; record with sound, or give the audio separately");
  }
  for (unsigned i = 0; i < format->nb_streams; ++i) {
    if (static_cast<int>(i) != index) format->streams[i]->discard = AVDISCARD_ALL;
  }
  AVStream* stream = format->streams[index];
  detail::CodecPtr decoder = detail::openDecoder(path, stream, 1);

  struct {
    int sample_rate_hz = 0;
    int channels = 0;
  } track;
  std::int64_t frames_out = 0;  // sample frames handed on so far
  track.sample_rate_hz = options.sample_rate_hz > 0 ? options.sample_rate_hz : decoder->sample_rate;
  if (track.sample_rate_hz <= 0) {
    throw InputError(path.string() + ": the audio stream has no sample rate; it is damaged");
  }
  AVChannelLayout in_layout{};
  if (decoder->ch_layout.nb_channels > 0 && decoder->ch_layout.order != AV_CHANNEL_ORDER_UNSPEC) {
    av_channel_layout_copy(&in_layout, &decoder->ch_layout);
  } else {
    av_channel_layout_default(&in_layout, std::max(1, decoder->ch_layout.nb_channels));
  }
  AVChannelLayout out_layout{};
  if (options.mono) {
    av_channel_layout_default(&out_layout, 1);
  } else {
    av_channel_layout_copy(&out_layout, &in_layout);
  }
  track.channels = out_layout.nb_channels;

  std::unique_ptr<SwrContext, SwrDeleter> resampler;
  std::int64_t rejected = 0;
  bool started = false;
  std::int64_t skip_frames = 0;  // output frames before clock 0, to drop

  AVPacket* packet = av_packet_alloc();
  AVFrame* frame = av_frame_alloc();
  std::vector<float> buffer;
  const std::int64_t total_ms =
      format->duration > 0 ? av_rescale_q(format->duration, AV_TIME_BASE_Q, {1, 1000}) : 0;

  auto append = [&](const std::uint8_t** in, int in_count) {
    const int capacity = swr_get_out_samples(resampler.get(), in_count);
    if (capacity <= 0) return;
    buffer.resize(static_cast<std::size_t>(capacity) * track.channels);
    std::uint8_t* out[1] = {reinterpret_cast<std::uint8_t*>(buffer.data())};
    const int made = swr_convert(resampler.get(), out, capacity, in, in_count);
    if (made <= 0) return;
    std::int64_t first = 0;
    if (skip_frames > 0) {
      first = std::min<std::int64_t>(skip_frames, made);
      skip_frames -= first;
    }
    if (made > first) {
      sink.on_samples(buffer.data() + first * track.channels, made - first);
      frames_out += made - first;
    }
  };

  auto drain = [&]() {
    while (avcodec_receive_frame(decoder.get(), frame) == 0) {
      if (!started) {
        started = true;
        SwrContext* raw = nullptr;
        AVChannelLayout frame_layout{};
        if (frame->ch_layout.nb_channels > 0 && frame->ch_layout.order != AV_CHANNEL_ORDER_UNSPEC) {
          av_channel_layout_copy(&frame_layout, &frame->ch_layout);
        } else {
          av_channel_layout_copy(&frame_layout, &in_layout);
        }
        if (swr_alloc_set_opts2(&raw, &out_layout, AV_SAMPLE_FMT_FLT, track.sample_rate_hz,
                                &frame_layout, static_cast<AVSampleFormat>(frame->format),
                                frame->sample_rate, 0, nullptr) < 0 ||
            swr_init(raw) < 0) {
          swr_free(&raw);
          av_channel_layout_uninit(&frame_layout);
          throw InputError(path.string() + ": cannot convert its audio (" +
                           std::to_string(frame->sample_rate) + " Hz); the stream is unusual");
        }
        av_channel_layout_uninit(&frame_layout);
        resampler.reset(raw);
        // Place the first sample on the video clock: pad silence before a late start, drop
        // samples before 0.
        std::int64_t pts = frame->pts != AV_NOPTS_VALUE ? frame->pts : frame->best_effort_timestamp;
        if (pts == AV_NOPTS_VALUE) pts = 0;
        const std::int64_t offset =
            av_rescale_q_rnd(pts, stream->time_base, AVRational{1, track.sample_rate_hz},
                             static_cast<AVRounding>(AV_ROUND_NEAR_INF | AV_ROUND_PASS_MINMAX));
        sink.on_format(track.sample_rate_hz, track.channels);
        if (offset > 0) {
          // Silence before a late start, a second at a time.
          const std::vector<float> silence(
              static_cast<std::size_t>(track.sample_rate_hz) * track.channels, 0.0f);
          for (std::int64_t left = offset; left > 0;) {
            const std::int64_t n = std::min<std::int64_t>(left, track.sample_rate_hz);
            sink.on_samples(silence.data(), n);
            frames_out += n;
            left -= n;
          }
        } else {
          skip_frames = -offset;
        }
      }
      append(const_cast<const std::uint8_t**>(frame->extended_data), frame->nb_samples);
      if (total_ms > 0) {
        progress.report((frames_out * 1000 + track.sample_rate_hz / 2) / track.sample_rate_hz,
                        total_ms, "audio");
      }
      av_frame_unref(frame);
    }
  };

  try {
    while (av_read_frame(format.get(), packet) >= 0) {
      progress.checkCancelled();
      if (packet->stream_index == index) {
        if (avcodec_send_packet(decoder.get(), packet) < 0) ++rejected;
        drain();
      }
      av_packet_unref(packet);
    }
    avcodec_send_packet(decoder.get(), nullptr);
    drain();
    if (resampler) append(nullptr, 0);
  } catch (...) {
    av_packet_free(&packet);
    av_frame_free(&frame);
    av_channel_layout_uninit(&in_layout);
    av_channel_layout_uninit(&out_layout);
    throw;
  }
  av_packet_free(&packet);
  av_frame_free(&frame);
  av_channel_layout_uninit(&in_layout);
  av_channel_layout_uninit(&out_layout);
  if (!started) {
    throw InputError(path.string() + ": its audio stream holds no decodable sound");
  }
  if (corrupt_packets != nullptr) *corrupt_packets = rejected;
}

}  // namespace

AudioTrack AudioTrack::decode(const fs::path& path, const AudioDecodeOptions& options,
                              const Progress& progress, std::int64_t* corrupt_packets) {
  AudioTrack track;
  AudioSink sink;
  sink.on_format = [&](int rate, int channels) {
    track.sample_rate_hz = rate;
    track.channels = channels;
  };
  sink.on_samples = [&](const float* samples, std::int64_t count) {
    track.samples.insert(track.samples.end(), samples, samples + count * track.channels);
  };
  decodeStream(path, options, progress, corrupt_packets, sink);
  return track;
}

AudioTrack AudioTrack::cut(std::int64_t start_ms, std::int64_t end_ms) const {
  if (start_ms < 0 || end_ms < start_ms) {
    throw InputError("audio cut " + std::to_string(start_ms) + " to " + std::to_string(end_ms) +
                     " ms: needs 0 <= start <= end");
  }
  AudioTrack out;
  out.sample_rate_hz = sample_rate_hz;
  out.channels = channels;
  const std::int64_t first = sampleAt(start_ms, sample_rate_hz);
  const std::int64_t last = sampleAt(end_ms, sample_rate_hz);
  out.samples.assign(static_cast<std::size_t>(last - first) * channels, 0.0f);
  const std::int64_t available = std::clamp<std::int64_t>(frameCount() - first, 0, last - first);
  if (available > 0) {
    std::copy_n(samples.begin() + first * channels, available * channels, out.samples.begin());
  }
  return out;
}

namespace {

void putU32(std::ostream& out, std::uint32_t v) {
  const char bytes[4] = {static_cast<char>(v & 0xff), static_cast<char>((v >> 8) & 0xff),
                         static_cast<char>((v >> 16) & 0xff), static_cast<char>((v >> 24) & 0xff)};
  out.write(bytes, 4);
}
void putU16(std::ostream& out, std::uint16_t v) {
  const char bytes[2] = {static_cast<char>(v & 0xff), static_cast<char>((v >> 8) & 0xff)};
  out.write(bytes, 2);
}
std::uint32_t getU32(const unsigned char* p) {
  return p[0] | (p[1] << 8) | (p[2] << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
std::uint16_t getU16(const unsigned char* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

// The 44-byte header of a 16-bit PCM WAV holding `data_bytes` of samples.
void putWavHeader(std::ostream& out, int channels, int sample_rate_hz, std::uint64_t data_bytes) {
  out.write("RIFF", 4);
  putU32(out, static_cast<std::uint32_t>(36 + data_bytes));
  out.write("WAVEfmt ", 8);
  putU32(out, 16);
  putU16(out, 1);  // PCM
  putU16(out, static_cast<std::uint16_t>(channels));
  putU32(out, static_cast<std::uint32_t>(sample_rate_hz));
  putU32(out, static_cast<std::uint32_t>(sample_rate_hz * channels * 2));
  putU16(out, static_cast<std::uint16_t>(channels * 2));
  putU16(out, 16);
  out.write("data", 4);
  putU32(out, static_cast<std::uint32_t>(data_bytes));
}

// Samples clamped to -1..1, scaled by 32767 and written as 16-bit little-endian integers.
void putPcm16(std::ostream& out, const float* samples, std::size_t count) {
  std::vector<char> bytes(count * 2);
  for (std::size_t i = 0; i < count; ++i) {
    const float clamped = std::clamp(samples[i], -1.0f, 1.0f);
    const auto v = static_cast<std::int16_t>(std::lrint(clamped * 32767.0f));
    const auto u = static_cast<std::uint16_t>(v);
    bytes[2 * i] = static_cast<char>(u & 0xff);
    bytes[2 * i + 1] = static_cast<char>(u >> 8);
  }
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

void requireWavSize(const fs::path& path, std::uint64_t data_bytes) {
  if (data_bytes > 0xFFFFFFFFull - 36) {
    throw InputError(path.string() + ": audio too long for one WAV file (4 GB); cut it shorter");
  }
}

}  // namespace

void AudioTrack::writeWav(const fs::path& path) const {
  if (channels <= 0 || sample_rate_hz <= 0) {
    throw InputError(path.string() + ": cannot write a WAV of an empty audio track");
  }
  const std::uint64_t data_bytes = samples.size() * 2;
  requireWavSize(path, data_bytes);
  writeFileAtomically(
      path,
      [&](std::ostream& out) {
        putWavHeader(out, channels, sample_rate_hz, data_bytes);
        putPcm16(out, samples.data(), samples.size());
      },
      true);
}

std::vector<std::int64_t> AudioTrack::writeWavCuts(const fs::path& path,
                                                   const std::vector<AudioCut>& cuts,
                                                   const AudioDecodeOptions& options,
                                                   const Progress& progress,
                                                   std::int64_t* corrupt_packets) {
  for (const AudioCut& c : cuts) {
    if (c.start_ms < 0 || c.end_ms < c.start_ms) {
      throw InputError("audio cut " + std::to_string(c.start_ms) + " to " +
                       std::to_string(c.end_ms) + " ms: needs 0 <= start <= end");
    }
  }
  // One open WAV per cut; its size is known from the cut, so the header goes first.
  struct Open {
    std::int64_t first = 0, last = 0;  // sample frames [first, last) of the track
    std::int64_t written = 0;          // frames written so far
    std::unique_ptr<AtomicFile> file;
  };
  std::vector<Open> open(cuts.size());
  int rate = 0, channels = 0;
  std::int64_t position = 0;  // the track's sample frames seen so far
  AudioSink sink;
  sink.on_format = [&](int sample_rate_hz, int channel_count) {
    rate = sample_rate_hz;
    channels = channel_count;
    for (std::size_t i = 0; i < cuts.size(); ++i) {
      open[i].first = sampleAt(cuts[i].start_ms, rate);
      open[i].last = sampleAt(cuts[i].end_ms, rate);
      const auto data_bytes = static_cast<std::uint64_t>(open[i].last - open[i].first) *
                              static_cast<std::uint64_t>(channels) * 2;
      requireWavSize(cuts[i].wav, data_bytes);
      open[i].file = std::make_unique<AtomicFile>(cuts[i].wav, true);
      putWavHeader(open[i].file->stream(), channels, rate, data_bytes);
    }
  };
  sink.on_samples = [&](const float* samples, std::int64_t count) {
    for (Open& o : open) {
      const std::int64_t from = std::max(o.first, position);
      const std::int64_t to = std::min(o.last, position + count);
      if (from >= to) continue;
      putPcm16(o.file->stream(), samples + (from - position) * channels,
               static_cast<std::size_t>((to - from) * channels));
      o.written += to - from;
    }
    position += count;
  };
  decodeStream(path, options, progress, corrupt_packets, sink);
  // Past the end of the track: silence, as cut() gives.
  std::vector<std::int64_t> frames;
  for (Open& o : open) {
    const std::int64_t missing = (o.last - o.first) - o.written;
    if (missing > 0) {
      const std::vector<float> silence(static_cast<std::size_t>(missing * channels), 0.0f);
      putPcm16(o.file->stream(), silence.data(), silence.size());
    }
    frames.push_back(o.last - o.first);
  }
  for (Open& o : open) o.file->commit();
  return frames;
}

AudioTrack AudioTrack::readWav(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open the WAV file; check the path");
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  const std::string name = path.string();
  if (bytes.size() < 12 || std::memcmp(bytes.data(), "RIFF", 4) != 0 ||
      std::memcmp(bytes.data() + 8, "WAVE", 4) != 0) {
    throw InputError(name + ": not a WAV file (no RIFF/WAVE header)");
  }
  AudioTrack track;
  int bits = 0;
  int format_tag = 0;
  bool have_format = false;
  std::size_t pos = 12;
  while (pos + 8 <= bytes.size()) {
    const std::string id(reinterpret_cast<const char*>(bytes.data() + pos), 4);
    const std::uint32_t size = getU32(bytes.data() + pos + 4);
    const std::size_t body = pos + 8;
    if (body + size > bytes.size() && id != "data") {
      throw InputError(name + ": WAV chunk '" + id + "' runs past the end of the file");
    }
    if (id == "fmt " && size >= 16) {
      format_tag = getU16(bytes.data() + body);
      track.channels = getU16(bytes.data() + body + 2);
      track.sample_rate_hz = static_cast<int>(getU32(bytes.data() + body + 4));
      bits = getU16(bytes.data() + body + 14);
      if (format_tag == 0xFFFE && size >= 26) format_tag = getU16(bytes.data() + body + 24);
      have_format = true;
    } else if (id == "data") {
      if (!have_format) throw InputError(name + ": WAV data comes before its format chunk");
      const std::size_t length = std::min<std::size_t>(size, bytes.size() - body);
      if (format_tag == 1 && bits == 16) {
        track.samples.resize(length / 2);
        for (std::size_t i = 0; i < track.samples.size(); ++i) {
          const auto v = static_cast<std::int16_t>(getU16(bytes.data() + body + 2 * i));
          track.samples[i] = static_cast<float>(v) / 32768.0f;
        }
      } else if (format_tag == 3 && bits == 32) {
        track.samples.resize(length / 4);
        std::memcpy(track.samples.data(), bytes.data() + body, track.samples.size() * 4);
      } else {
        throw InputError(name + ": WAV encoding " + std::to_string(format_tag) + " with " +
                         std::to_string(bits) +
                         " bits is not supported; use 16-bit PCM or 32-bit float");
      }
      if (track.channels <= 0 || track.sample_rate_hz <= 0) {
        throw InputError(name + ": WAV format chunk has no channels or no sample rate");
      }
      track.samples.resize(track.samples.size() - track.samples.size() % track.channels);
      return track;
    }
    pos = body + size + (size & 1);
  }
  throw InputError(name + ": WAV file has no data chunk");
}

}  // namespace ilme::media
