// Private helpers shared by VideoSource and AudioTrack: FFmpeg error text, quiet logging and
// opening a media file with messages that name the file and say what to do next.
#pragma once

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
}

#include <filesystem>
#include <memory>
#include <string>

namespace ilme::media::detail {

// FFmpeg's text for an error code ("Invalid data found when processing input").
std::string errorText(int code);

// Silences FFmpeg's own logging (stages never print); done once per process.
void quietFfmpegLog();

struct FormatCloser {
  void operator()(AVFormatContext* context) const;
};
struct CodecCloser {
  void operator()(AVCodecContext* context) const;
};
using FormatPtr = std::unique_ptr<AVFormatContext, FormatCloser>;
using CodecPtr = std::unique_ptr<AVCodecContext, CodecCloser>;

// Opens and probes `path`. Throws InputError for a missing or empty file, a file FFmpeg cannot
// read, or an MP4/MOV whose index (moov atom) is missing because the recording was cut short.
FormatPtr openMediaFile(const std::filesystem::path& path);
// Opens and probes a file held in memory through FFmpeg's custom I/O (no protocol, so a container
// cannot make FFmpeg open anything else); `name` stands for the file in messages.
FormatPtr openMediaMemory(std::shared_ptr<const std::string> bytes, const std::string& name);

// Opens a decoder for `stream`; throws InputError naming the file when there is none.
CodecPtr openDecoder(const std::filesystem::path& path, const AVStream* stream, int threads);

}  // namespace ilme::media::detail
