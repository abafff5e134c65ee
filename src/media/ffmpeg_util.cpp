#include "ffmpeg_util.hpp"

#include <array>
#include <fstream>
#include <mutex>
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

void FormatCloser::operator()(AVFormatContext* context) const { avformat_close_input(&context); }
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
