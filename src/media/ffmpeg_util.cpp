#include "ffmpeg_util.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <new>
#include <system_error>

#include "ilme/model/status.hpp"

extern "C" {
#include <libavutil/dict.h>
#include <libavutil/log.h>
}

namespace ilme::media::detail {

namespace fs = std::filesystem;

std::string errorText(int code) {
  std::array<char, AV_ERROR_MAX_STRING_SIZE> buffer{};
  av_strerror(code, buffer.data(), buffer.size());
  return buffer.data();
}

void quietFfmpegLog() {
  static std::once_flag once;
  std::call_once(once, [] { av_log_set_level(AV_LOG_QUIET); });
}

namespace {

// The bytes behind a context opened by openMediaMemory, and where FFmpeg reads in them.
struct MemoryInput {
  std::shared_ptr<const std::string> bytes;
  std::int64_t position = 0;

  std::int64_t size() const { return static_cast<std::int64_t>(bytes->size()); }
  static int read(void* opaque, std::uint8_t* buffer, int capacity) {
    auto* in = static_cast<MemoryInput*>(opaque);
    const std::int64_t n = std::min<std::int64_t>(capacity, in->size() - in->position);
    if (n <= 0) return AVERROR_EOF;
    std::memcpy(buffer, in->bytes->data() + in->position, static_cast<std::size_t>(n));
    in->position += n;
    return static_cast<int>(n);
  }
  static std::int64_t seek(void* opaque, std::int64_t offset, int whence) {
    auto* in = static_cast<MemoryInput*>(opaque);
    if (whence & AVSEEK_SIZE) return in->size();
    std::int64_t to = offset;
    switch (whence & ~AVSEEK_FORCE) {
      case SEEK_SET:
        break;
      case SEEK_CUR:
        to = in->position + offset;
        break;
      case SEEK_END:
        to = in->size() + offset;
        break;
      default:
        return AVERROR(EINVAL);
    }
    if (to < 0 || to > in->size()) return AVERROR(EINVAL);
    in->position = to;
    return to;
  }
};

void freeCustomIo(AVIOContext* io) {
  if (io == nullptr) return;
  delete static_cast<MemoryInput*>(io->opaque);
  av_freep(&io->buffer);
  avio_context_free(&io);
}

}  // namespace

void FormatCloser::operator()(AVFormatContext* context) const {
  // Custom I/O (openMediaMemory) is the caller's to free; avformat_close_input leaves it.
  AVIOContext* custom =
      context != nullptr && (context->flags & AVFMT_FLAG_CUSTOM_IO) ? context->pb : nullptr;
  avformat_close_input(&context);
  freeCustomIo(custom);
}
void CodecCloser::operator()(AVCodecContext* context) const { avcodec_free_context(&context); }

namespace {

// True when the file starts like an ISO media file (MP4, MOV, 3GP): a box named ftyp, wide, mdat,
// free or moov at offset 4.
bool looksLikeIsoMedia(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char head[8] = {};
  in.read(head, sizeof(head));
  if (in.gcount() < 8) return false;
  const std::string box(head + 4, 4);
  return box == "ftyp" || box == "wide" || box == "mdat" || box == "free" || box == "moov";
}

}  // namespace

FormatPtr openMediaFile(const fs::path& path) {
  quietFfmpegLog();
  const std::string name = path.string();
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw InputError(name + ": no such file; check the path");
  }
  if (fs::is_directory(path, ec)) {
    throw InputError(name + ": is a folder, not a video file; give the video file itself");
  }
  const auto size = fs::file_size(path, ec);
  if (!ec && size == 0) {
    throw InputError(name +
                     ": the file is empty (0 bytes); the copy from the phone probably failed, "
                     "copy it again");
  }
  AVFormatContext* raw = nullptr;
  // Local files only: the "file:" URL keeps a name such as "concat:a|b" a file name, and the
  // whitelist keeps a container that refers to other resources (an HLS playlist, an ffconcat
  // list) from making FFmpeg open a network address or any protocol but files.
  const std::string url = "file:" + fs::absolute(path, ec).string();
  AVDictionary* options = nullptr;
  av_dict_set(&options, "protocol_whitelist", "file", 0);
  const int opened = avformat_open_input(&raw, url.c_str(), nullptr, &options);
  av_dict_free(&options);
  if (opened < 0) {
    if (looksLikeIsoMedia(path)) {
      throw InputError(name +
                       ": this MP4/MOV file has no usable index (moov atom missing or damaged: " +
                       errorText(opened) +
                       "); the recording was probably cut short before the phone finished "
                       "writing it. Copy the file again, or repair it with a tool such as "
                       "untrunc");
    }
    throw InputError(name + ": not a video file FFmpeg can read (" + errorText(opened) +
                     "); give an MP4, MOV or MKV video");
  }
  FormatPtr format(raw);
  const int found = avformat_find_stream_info(format.get(), nullptr);
  if (found < 0) {
    throw InputError(name + ": cannot read the streams of this file (" + errorText(found) +
                     "); it may be damaged, copy it again");
  }
  return format;
}

FormatPtr openMediaMemory(std::shared_ptr<const std::string> bytes, const std::string& name) {
  quietFfmpegLog();
  if (bytes->empty()) {
    throw InputError(name +
                     ": the file is empty (0 bytes); the copy from the phone probably failed, "
                     "copy it again");
  }
  constexpr int kBufferSize = 32768;
  auto* buffer = static_cast<std::uint8_t*>(av_malloc(kBufferSize));
  if (buffer == nullptr) throw std::bad_alloc();
  auto* input = new MemoryInput{std::move(bytes), 0};
  AVIOContext* io = avio_alloc_context(buffer, kBufferSize, 0, input, &MemoryInput::read, nullptr,
                                       &MemoryInput::seek);
  if (io == nullptr) {
    delete input;
    av_free(buffer);
    throw std::bad_alloc();
  }
  AVFormatContext* raw = avformat_alloc_context();
  if (raw == nullptr) {
    freeCustomIo(io);
    throw std::bad_alloc();
  }
  raw->pb = io;
  raw->flags |= AVFMT_FLAG_CUSTOM_IO;
  AVDictionary* options = nullptr;
  av_dict_set(&options, "protocol_whitelist", "none", 0);
  const int opened = avformat_open_input(&raw, name.c_str(), nullptr, &options);
  av_dict_free(&options);
  if (opened < 0) {
    // avformat_open_input freed the context on failure, not the custom I/O.
    freeCustomIo(io);
    throw InputError(name + ": not a video file FFmpeg can read (" + errorText(opened) +
                     "); give an MP4, MOV or MKV video");
  }
  FormatPtr format(raw);
  const int found = avformat_find_stream_info(format.get(), nullptr);
  if (found < 0) {
    throw InputError(name + ": cannot read the streams of this file (" + errorText(found) +
                     "); it may be damaged, copy it again");
  }
  return format;
}

CodecPtr openDecoder(const fs::path& path, const AVStream* stream, int threads) {
  const AVCodec* codec = avcodec_find_decoder(stream->codecpar->codec_id);
  if (codec == nullptr) {
    throw InputError(path.string() + ": no decoder for the codec '" +
                     avcodec_get_name(stream->codecpar->codec_id) +
                     "' in this FFmpeg; convert the file to H.264 or HEVC");
  }
  CodecPtr context(avcodec_alloc_context3(codec));
  if (!context) throw std::bad_alloc();
  if (avcodec_parameters_to_context(context.get(), stream->codecpar) < 0) {
    throw InputError(path.string() +
                     ": the stream's codec parameters are unusable; the file is "
                     "probably damaged");
  }
  context->pkt_timebase = stream->time_base;
  context->thread_count = threads;
  const int opened = avcodec_open2(context.get(), codec, nullptr);
  if (opened < 0) {
    throw InputError(path.string() + ": cannot open the " + codec->name + " decoder (" +
                     errorText(opened) + "); the file is probably damaged");
  }
  return context;
}

}  // namespace ilme::media::detail
