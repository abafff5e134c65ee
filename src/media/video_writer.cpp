#include "ilme/media/video_writer.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/channel_layout.h>
#include <libavutil/display.h>
#include <libavutil/error.h>
#include <libavutil/imgutils.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <vector>

namespace ilme::media {

namespace {

std::string avError(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(code, text, sizeof(text));
  return text;
}

std::string formatMb(std::int64_t bytes) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(1);
  out << static_cast<double>(bytes) / 1e6 << " MB";
  return out.str();
}

}  // namespace

Status VideoWriterOptions::validate() const {
  if (width < 16 || width % 2 != 0) {
    return Status::invalid("width " + std::to_string(width) + " must be even and at least 16");
  }
  if (height < 16 || height % 2 != 0) {
    return Status::invalid("height " + std::to_string(height) + " must be even and at least 16");
  }
  if (!(fps > 0.0 && fps <= 1000.0)) {
    return Status::invalid("fps " + std::to_string(fps) + " must be in (0, 1000]");
  }
  if (rotation_deg != 0 && rotation_deg != 90 && rotation_deg != 180 && rotation_deg != 270) {
    return Status::invalid("rotation_deg " + std::to_string(rotation_deg) +
                           " must be 0, 90, 180 or 270");
  }
  if (crf < 0 || crf > 51) return Status::invalid("crf " + std::to_string(crf) + " must be 0..51");
  if (preset.empty()) return Status::invalid("preset must not be empty (try veryfast)");
  if (gop_frames < 1) return Status::invalid("gop_frames must be at least 1");
  if (b_frames < 0 || b_frames > 4) return Status::invalid("b_frames must be 0..4");
  if (encoder_threads < 1) return Status::invalid("encoder_threads must be at least 1");
  if (audio_channels < 0 || audio_channels > 2) {
    return Status::invalid("audio_channels " + std::to_string(audio_channels) +
                           " must be 0 (no audio), 1 or 2");
  }
  if (audio_channels > 0 && (audio_rate_hz < 8000 || audio_rate_hz > 96000)) {
    return Status::invalid("audio_rate_hz " + std::to_string(audio_rate_hz) +
                           " must be 8000..96000");
  }
  if (audio_channels > 0 && audio_bitrate < 8000) {
    return Status::invalid("audio_bitrate must be at least 8000");
  }
  return Status::ok();
}

std::string VideoWriteSummary::brief() const {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(1);
  out << path.filename().string() << ": " << frames << " frames, "
      << static_cast<double>(duration_ms) / 1000.0 << " s";
  if (audio_samples > 0) out << ", audio";
  out << ", " << formatMb(bytes);
  return out.str();
}

struct VideoWriter::Impl {
  std::filesystem::path path;
  std::filesystem::path temp_path;
  VideoWriterOptions options;

  AVFormatContext* format = nullptr;
  AVCodecContext* video_codec = nullptr;
  AVCodecContext* audio_codec = nullptr;
  AVStream* video_stream = nullptr;
  AVStream* audio_stream = nullptr;
  AVFrame* video_frame = nullptr;
  AVFrame* audio_frame = nullptr;
  AVPacket* packet = nullptr;
  SwsContext* bgr_to_yuv = nullptr;

  std::vector<std::vector<float>> audio_pending;  // per channel, not yet encoded
  std::int64_t audio_next_pts = 0;                // in samples
  std::int64_t audio_samples = 0;
  std::int64_t frames = 0;
  std::int64_t last_time_ms = -1;
  bool file_open = false;
  bool finished = false;

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(path.string() + ": " + what);
  }

  void check(int code, const char* what) const {
    if (code < 0) fail(std::string(what) + " failed: " + avError(code));
  }

  ~Impl() {
    if (file_open && format != nullptr && format->pb != nullptr) avio_closep(&format->pb);
    if (!finished && !temp_path.empty()) {
      std::error_code ec;
      std::filesystem::remove(temp_path, ec);
    }
    sws_freeContext(bgr_to_yuv);
    av_packet_free(&packet);
    av_frame_free(&video_frame);
    av_frame_free(&audio_frame);
    avcodec_free_context(&video_codec);
    avcodec_free_context(&audio_codec);
    avformat_free_context(format);
  }

  void open() {
    // libx264 prints its statistics at the info level; keep a command's output clean unless the
    // program asked for more.
    if (av_log_get_level() == AV_LOG_INFO) av_log_set_level(AV_LOG_ERROR);
    std::random_device device;
    temp_path = path;
    temp_path += ".tmp-" + std::to_string(device()) + ".mp4";

    check(avformat_alloc_output_context2(&format, nullptr, "mp4", temp_path.c_str()),
          "creating the MP4 muxer");
    // No creation time, no "encoder: Lavf..." tag: reproducible bytes.
    format->flags |= AVFMT_FLAG_BITEXACT;
    openVideo();
    if (options.audio_channels > 0) openAudio();

    packet = av_packet_alloc();
    if (packet == nullptr) fail("out of memory");
    int code = avio_open(&format->pb, temp_path.c_str(), AVIO_FLAG_WRITE);
    if (code < 0) {
      fail("cannot create the file (" + avError(code) +
           "); check that the folder exists and is writable");
    }
    file_open = true;
    check(avformat_write_header(format, nullptr), "writing the MP4 header");
  }

  void openVideo() {
    const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
    if (codec == nullptr) {
      fail("FFmpeg has no libx264 encoder; install Debian's libavcodec59 with libx264 support");
    }
    video_stream = avformat_new_stream(format, nullptr);
    video_codec = avcodec_alloc_context3(codec);
    if (video_stream == nullptr || video_codec == nullptr) fail("out of memory");
    video_codec->width = options.width;
    video_codec->height = options.height;
    video_codec->pix_fmt = AV_PIX_FMT_YUV420P;
    video_codec->time_base = AVRational{1, 1000};
    video_codec->framerate = av_d2q(options.fps, 100000);
    video_codec->gop_size = options.gop_frames;
    video_codec->max_b_frames = options.b_frames;
    video_codec->thread_count = options.encoder_threads;
    video_codec->color_range = AVCOL_RANGE_MPEG;
    video_codec->colorspace = AVCOL_SPC_BT709;
    video_codec->color_primaries = AVCOL_PRI_BT709;
    video_codec->color_trc = AVCOL_TRC_BT709;
    if (format->oformat->flags & AVFMT_GLOBALHEADER) {
      video_codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    }
    av_opt_set(video_codec->priv_data, "preset", options.preset.c_str(), 0);
    if (!options.tune.empty()) av_opt_set(video_codec->priv_data, "tune", options.tune.c_str(), 0);
    av_opt_set_double(video_codec->priv_data, "crf", options.crf, 0);
    // Scene-cut keyframes depend on content only, so they are reproducible; keep the GOP fixed
    // anyway so seeking behaves like on a phone file.
    av_opt_set(video_codec->priv_data, "x264-params", "scenecut=0", 0);
    check(avcodec_open2(video_codec, codec, nullptr), "opening the H.264 encoder");
    check(avcodec_parameters_from_context(video_stream->codecpar, video_codec),
          "setting the video stream parameters");
    video_stream->time_base = video_codec->time_base;
    video_stream->avg_frame_rate = video_codec->framerate;

    if (options.rotation_deg != 0) {
      auto* matrix = reinterpret_cast<std::int32_t*>(av_stream_new_side_data(
          video_stream, AV_PKT_DATA_DISPLAYMATRIX, sizeof(std::int32_t) * 9));
      if (matrix == nullptr) fail("out of memory");
      // A clockwise display rotation (ffprobe then reports the matrix's counter-clockwise
      // reading, -90 for a portrait phone's 90).
      av_display_rotation_set(matrix, static_cast<double>(options.rotation_deg));
    }

    video_frame = av_frame_alloc();
    if (video_frame == nullptr) fail("out of memory");
    video_frame->format = AV_PIX_FMT_YUV420P;
    video_frame->width = options.width;
    video_frame->height = options.height;
    check(av_frame_get_buffer(video_frame, 0), "allocating a picture");
  }

  void openAudio() {
    const AVCodec* codec = avcodec_find_encoder(AV_CODEC_ID_AAC);
    if (codec == nullptr) fail("FFmpeg has no AAC encoder");
    audio_stream = avformat_new_stream(format, nullptr);
    audio_codec = avcodec_alloc_context3(codec);
    if (audio_stream == nullptr || audio_codec == nullptr) fail("out of memory");
    audio_codec->sample_fmt = AV_SAMPLE_FMT_FLTP;
    audio_codec->sample_rate = options.audio_rate_hz;
    av_channel_layout_default(&audio_codec->ch_layout, options.audio_channels);
    audio_codec->bit_rate = options.audio_bitrate;
    audio_codec->time_base = AVRational{1, options.audio_rate_hz};
    audio_codec->thread_count = 1;
    audio_codec->flags |= AV_CODEC_FLAG_BITEXACT;
    if (format->oformat->flags & AVFMT_GLOBALHEADER) {
      audio_codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    }
    check(avcodec_open2(audio_codec, codec, nullptr), "opening the AAC encoder");
    check(avcodec_parameters_from_context(audio_stream->codecpar, audio_codec),
          "setting the audio stream parameters");
    audio_stream->time_base = audio_codec->time_base;
    audio_frame = av_frame_alloc();
    if (audio_frame == nullptr) fail("out of memory");
    audio_pending.assign(static_cast<std::size_t>(options.audio_channels), {});
  }

  // Sends one frame (or nullptr to flush) and writes every packet the encoder returns.
  void encode(AVCodecContext* codec, AVStream* stream, AVFrame* frame) {
    check(avcodec_send_frame(codec, frame), "encoding");
    for (;;) {
      int code = avcodec_receive_packet(codec, packet);
      if (code == AVERROR(EAGAIN) || code == AVERROR_EOF) return;
      check(code, "encoding");
      av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      code = av_interleaved_write_frame(format, packet);
      if (code < 0) fail("writing failed (" + avError(code) + "); is the disk full?");
    }
  }

  void encodeAudioFrames(bool flush) {
    const int frame_size = audio_codec->frame_size > 0 ? audio_codec->frame_size : 1024;
    const bool small_last = (audio_codec->codec->capabilities & AV_CODEC_CAP_SMALL_LAST_FRAME) != 0;
    while (!audio_pending.empty() && !audio_pending[0].empty()) {
      const std::size_t available = audio_pending[0].size();
      if (available < static_cast<std::size_t>(frame_size) && !flush) return;
      int count = static_cast<int>(std::min<std::size_t>(available, frame_size));
      const int coded = (count < frame_size && !small_last) ? frame_size : count;
      av_frame_unref(audio_frame);
      audio_frame->format = AV_SAMPLE_FMT_FLTP;
      audio_frame->sample_rate = audio_codec->sample_rate;
      audio_frame->nb_samples = coded;
      check(av_channel_layout_copy(&audio_frame->ch_layout, &audio_codec->ch_layout),
            "setting the channel layout");
      check(av_frame_get_buffer(audio_frame, 0), "allocating audio");
      for (std::size_t c = 0; c < audio_pending.size(); ++c) {
        auto* out = reinterpret_cast<float*>(audio_frame->data[c]);
        std::copy_n(audio_pending[c].begin(), count, out);
        std::fill(out + count, out + coded, 0.0f);
        audio_pending[c].erase(audio_pending[c].begin(), audio_pending[c].begin() + count);
      }
      audio_frame->pts = audio_next_pts;
      audio_next_pts += coded;
      encode(audio_codec, audio_stream, audio_frame);
    }
  }
};

VideoWriter::VideoWriter(const std::filesystem::path& path, const VideoWriterOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->options = options;
  throwIfInvalid(options.validate(), path.string() + ": video options");
  impl_->open();
}

VideoWriter::~VideoWriter() = default;

const VideoWriterOptions& VideoWriter::options() const { return impl_->options; }

void VideoWriter::writeFrame(const ImageView& image, std::int64_t time_ms) {
  Impl& m = *impl_;
  if (m.finished) throw std::logic_error("VideoWriter::writeFrame after finish");
  if (image.width != m.options.width || image.height != m.options.height) {
    throw std::invalid_argument("VideoWriter: frame is " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + ", the stream is " +
                                std::to_string(m.options.width) + "x" +
                                std::to_string(m.options.height));
  }
  if (time_ms <= m.last_time_ms || time_ms < 0) {
    throw std::invalid_argument("VideoWriter: frame time " + std::to_string(time_ms) +
                                " ms does not follow " + std::to_string(m.last_time_ms) + " ms");
  }
  m.check(av_frame_make_writable(m.video_frame), "preparing a picture");
  AVFrame* f = m.video_frame;
  const int w = image.width;
  const int h = image.height;
  switch (image.format) {
    case PixelFormat::bgr24: {
      if (m.bgr_to_yuv == nullptr) {
        m.bgr_to_yuv = sws_getContext(w, h, AV_PIX_FMT_BGR24, w, h, AV_PIX_FMT_YUV420P,
                                      SWS_BILINEAR | SWS_ACCURATE_RND | SWS_BITEXACT, nullptr,
                                      nullptr, nullptr);
        if (m.bgr_to_yuv == nullptr) m.fail("cannot convert BGR to YUV");
      }
      const std::uint8_t* src[1] = {image.planes[0]};
      const int src_stride[1] = {image.strides[0]};
      sws_scale(m.bgr_to_yuv, src, src_stride, 0, h, f->data, f->linesize);
      break;
    }
    case PixelFormat::gray8:
      av_image_copy_plane(f->data[0], f->linesize[0], image.planes[0], image.strides[0], w, h);
      for (int y = 0; y < h / 2; ++y) {
        std::memset(f->data[1] + y * f->linesize[1], 128, w / 2);
        std::memset(f->data[2] + y * f->linesize[2], 128, w / 2);
      }
      break;
    case PixelFormat::yuv420p:
      av_image_copy_plane(f->data[0], f->linesize[0], image.planes[0], image.strides[0], w, h);
      av_image_copy_plane(f->data[1], f->linesize[1], image.planes[1], image.strides[1], w / 2,
                          h / 2);
      av_image_copy_plane(f->data[2], f->linesize[2], image.planes[2], image.strides[2], w / 2,
                          h / 2);
      break;
  }
  f->pts = time_ms;
  m.encode(m.video_codec, m.video_stream, f);
  m.last_time_ms = time_ms;
  ++m.frames;
}

void VideoWriter::writeBgr(const std::uint8_t* bgr, std::int64_t time_ms) {
  ImageView view;
  view.format = PixelFormat::bgr24;
  view.width = impl_->options.width;
  view.height = impl_->options.height;
  view.planes[0] = bgr;
  view.strides[0] = view.width * 3;
  writeFrame(view, time_ms);
}

void VideoWriter::writeGray(const std::uint8_t* luma, std::int64_t time_ms) {
  ImageView view;
  view.format = PixelFormat::gray8;
  view.width = impl_->options.width;
  view.height = impl_->options.height;
  view.planes[0] = luma;
  view.strides[0] = view.width;
  writeFrame(view, time_ms);
}

void VideoWriter::writeAudio(const float* interleaved, std::size_t sample_frames) {
  Impl& m = *impl_;
  if (m.audio_codec == nullptr) {
    throw std::logic_error("VideoWriter::writeAudio without audio_channels in the options");
  }
  if (m.finished) throw std::logic_error("VideoWriter::writeAudio after finish");
  const std::size_t channels = m.audio_pending.size();
  for (std::size_t c = 0; c < channels; ++c) {
    auto& pending = m.audio_pending[c];
    pending.reserve(pending.size() + sample_frames);
    for (std::size_t i = 0; i < sample_frames; ++i) {
      pending.push_back(std::clamp(interleaved[i * channels + c], -1.0f, 1.0f));
    }
  }
  m.audio_samples += static_cast<std::int64_t>(sample_frames);
  m.encodeAudioFrames(false);
}

VideoWriteSummary VideoWriter::finish() {
  Impl& m = *impl_;
  if (m.finished) throw std::logic_error("VideoWriter::finish called twice");
  if (m.frames == 0) m.fail("no video frames were written");
  m.encode(m.video_codec, m.video_stream, nullptr);
  if (m.audio_codec != nullptr) {
    m.encodeAudioFrames(true);
    m.encode(m.audio_codec, m.audio_stream, nullptr);
  }
  m.check(av_write_trailer(m.format), "finishing the MP4 file");
  m.check(avio_closep(&m.format->pb), "closing the file");
  m.file_open = false;
  std::error_code ec;
  std::filesystem::rename(m.temp_path, m.path, ec);
  if (ec) m.fail("cannot rename the finished file into place: " + ec.message());
  m.finished = true;

  VideoWriteSummary summary;
  summary.path = m.path;
  summary.frames = m.frames;
  summary.duration_ms =
      m.last_time_ms + static_cast<std::int64_t>(std::lround(1000.0 / m.options.fps));
  summary.audio_samples = m.audio_samples;
  summary.bytes = static_cast<std::int64_t>(std::filesystem::file_size(m.path, ec));
  return summary;
}

}  // namespace ilme::media
