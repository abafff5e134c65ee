#include "ilme/media/video_source.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <queue>

#include "ffmpeg_util.hpp"
#include "ilme/model/status.hpp"

extern "C" {
#include <libavutil/display.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

namespace ilme::media {

namespace fs = std::filesystem;
using detail::CodecPtr;
using detail::FormatPtr;

std::string DecodeSummary::brief() const {
  std::string text = std::to_string(frames) + " frames";
  if (corrupt_packets > 0) text += ", " + std::to_string(corrupt_packets) + " corrupt packets";
  if (corrupt_frames > 0) text += ", " + std::to_string(corrupt_frames) + " damaged frames";
  if (truncated) text += ", file cut short";
  return text;
}

namespace {

struct FrameDeleter {
  void operator()(AVFrame* frame) const { av_frame_free(&frame); }
};
struct PacketDeleter {
  void operator()(AVPacket* packet) const { av_packet_free(&packet); }
};
using FramePtr = std::unique_ptr<AVFrame, FrameDeleter>;
using PacketPtr = std::unique_ptr<AVPacket, PacketDeleter>;

// Clockwise display rotation in degrees (0, 90, 180, 270) the way ffmpeg's autorotate reads the
// display matrix; anything not near a right angle is ignored.
int displayRotation(const AVStream* stream) {
  size_t size = 0;
  const std::uint8_t* data = av_stream_get_side_data(stream, AV_PKT_DATA_DISPLAYMATRIX, &size);
  if (data == nullptr || size < 9 * sizeof(std::int32_t)) return 0;
  double theta = -std::round(av_display_rotation_get(reinterpret_cast<const std::int32_t*>(data)));
  if (std::isnan(theta)) return 0;
  theta -= 360.0 * std::floor(theta / 360.0 + 0.9 / 360.0);
  for (int right : {0, 90, 180, 270, 360}) {
    if (std::abs(theta - right) < 2.0) return right % 360;
  }
  return 0;
}

// Rotates an interleaved 8-bit image (channels 1 or 3) clockwise by `rotation` degrees.
void rotateImage(const std::uint8_t* src, int width, int height, int channels, int rotation,
                 std::vector<std::uint8_t>& dst) {
  dst.resize(static_cast<std::size_t>(width) * height * channels);
  const int c = channels;
  if (rotation == 180) {
    for (int y = 0; y < height; ++y) {
      const std::uint8_t* s = src + static_cast<std::size_t>(y) * width * c;
      std::uint8_t* d = dst.data() + static_cast<std::size_t>(height - 1 - y) * width * c;
      for (int x = 0; x < width; ++x) std::memcpy(d + (width - 1 - x) * c, s + x * c, c);
    }
    return;
  }
  // 90 and 270: the displayed image is height wide and width tall; walk it in tiles so both
  // reads and writes stay in cache.
  const int out_width = height;
  constexpr int kTile = 32;
  for (int y0 = 0; y0 < height; y0 += kTile) {
    for (int x0 = 0; x0 < width; x0 += kTile) {
      const int y1 = std::min(height, y0 + kTile);
      const int x1 = std::min(width, x0 + kTile);
      for (int y = y0; y < y1; ++y) {
        const std::uint8_t* s = src + static_cast<std::size_t>(y) * width * c;
        for (int x = x0; x < x1; ++x) {
          // 90 clockwise: source (x, y) lands at (height-1-y, x); 270: at (y, width-1-x).
          const int ox = rotation == 90 ? height - 1 - y : y;
          const int oy = rotation == 90 ? x : width - 1 - x;
          std::memcpy(dst.data() + (static_cast<std::size_t>(oy) * out_width + ox) * c, s + x * c,
                      c);
        }
      }
    }
  }
}

// True when plane 0 of the format is 8-bit luma with one byte per pixel (the fast path).
bool hasPlainLumaPlane(AVPixelFormat format) {
  const AVPixFmtDescriptor* desc = av_pix_fmt_desc_get(format);
  if (desc == nullptr) return false;
  if (desc->flags & (AV_PIX_FMT_FLAG_RGB | AV_PIX_FMT_FLAG_PAL | AV_PIX_FMT_FLAG_BITSTREAM |
                     AV_PIX_FMT_FLAG_HWACCEL)) {
    return false;
  }
  if (!(desc->flags & AV_PIX_FMT_FLAG_PLANAR) && desc->nb_components > 1) return false;
  const AVComponentDescriptor& y = desc->comp[0];
  return y.plane == 0 && y.depth == 8 && y.step == 1 && y.shift == 0 && y.offset == 0;
}

}  // namespace

struct VideoSource::Impl {
  fs::path path;
  std::shared_ptr<const std::string> bytes;  // a video held in memory, else null (the file)
  VideoSourceOptions options;
  VideoInfo info;
  DecodeSummary summary;

  FormatPtr format;
  CodecPtr decoder;
  int stream_index = -1;
  AVStream* stream = nullptr;
  AVRational time_base{1, 1000};
  PacketPtr packet{av_packet_alloc()};
  FramePtr frame{av_frame_alloc()};
  FramePtr held{av_frame_alloc()};  // a reference kept while seeking
  SwsContext* sws_gray = nullptr;
  SwsContext* sws_bgr = nullptr;
  std::vector<std::uint8_t> scratch;  // unrotated image before rotation

  bool demux_done = false;
  std::int64_t packets_read = 0;  // video packets read, discarded ones included
  // Display index without the frame table: packets read but not yet passed by the decoder's
  // output (a min-heap of pts). Every packet displayed before a frame has been read by the time
  // that frame comes out, so index = packets passed, which counts frames the decoder dropped.
  std::priority_queue<std::int64_t, std::vector<std::int64_t>, std::greater<>> pending_pts;
  std::int64_t next_index = 0;
  std::int64_t last_pts = AV_NOPTS_VALUE;
  std::optional<std::int64_t> last_returned_index;

  // Every frame's pts in display order, from one pass over the packets (frameAt, stepping).
  bool table_built = false;
  bool table_valid = false;
  std::vector<std::int64_t> table_pts;
  std::vector<std::int64_t> table_ms;
  std::int64_t end_ms = 0;

  ~Impl() {
    sws_freeContext(sws_gray);
    sws_freeContext(sws_bgr);
  }

  std::int64_t toMs(std::int64_t pts) const {
    return av_rescale_q_rnd(pts, time_base, AVRational{1, 1000},
                            static_cast<AVRounding>(AV_ROUND_NEAR_INF | AV_ROUND_PASS_MINMAX));
  }

  FormatPtr openFormat() const {
    return bytes ? detail::openMediaMemory(bytes, path.string()) : detail::openMediaFile(path);
  }

  void open() {
    format = openFormat();
    const std::string name = path.string();
    stream_index = av_find_best_stream(format.get(), AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
    if (stream_index < 0) {
      const bool audio =
          av_find_best_stream(format.get(), AVMEDIA_TYPE_AUDIO, -1, -1, nullptr, 0) >= 0;
      throw InputError(name + (audio ? ": has audio but no video stream; give the video recording "
                                       "itself, not an audio file"
                                     : ": has no video stream; give an MP4, MOV or MKV video"));
    }
    stream = format->streams[stream_index];
    if (stream->disposition & AV_DISPOSITION_ATTACHED_PIC) {
      throw InputError(name + ": holds only a still picture (cover art), no video");
    }
    for (unsigned i = 0; i < format->nb_streams; ++i) {
      if (static_cast<int>(i) != stream_index) format->streams[i]->discard = AVDISCARD_ALL;
    }
    time_base = stream->time_base;
    decoder = detail::openDecoder(path, stream, options.decoder_threads);

    info.path = path;
    info.coded_width = stream->codecpar->width;
    info.coded_height = stream->codecpar->height;
    if (info.coded_width <= 0 || info.coded_height <= 0) {
      throw InputError(name + ": the video stream has no picture size; the file is damaged");
    }
    info.rotation_deg = displayRotation(stream);
    const bool swap = info.rotation_deg == 90 || info.rotation_deg == 270;
    info.width = swap ? info.coded_height : info.coded_width;
    info.height = swap ? info.coded_width : info.coded_height;
    if (stream->avg_frame_rate.num > 0 && stream->avg_frame_rate.den > 0) {
      info.nominal_fps = av_q2d(stream->avg_frame_rate);
    } else if (stream->r_frame_rate.num > 0 && stream->r_frame_rate.den > 0) {
      info.nominal_fps = av_q2d(stream->r_frame_rate);
    }
    if (stream->duration != AV_NOPTS_VALUE && stream->duration > 0) {
      info.duration_ms = av_rescale_q(stream->duration, time_base, AVRational{1, 1000});
    } else if (format->duration != AV_NOPTS_VALUE && format->duration > 0) {
      info.duration_ms = av_rescale_q(format->duration, AV_TIME_BASE_Q, AVRational{1, 1000});
    }
    if (stream->start_time != AV_NOPTS_VALUE) info.start_time_ms = toMs(stream->start_time);
    info.frame_count_estimate = std::max<std::int64_t>(0, stream->nb_frames);
    info.codec = avcodec_get_name(stream->codecpar->codec_id);
    info.has_audio = av_find_best_stream(format.get(), AVMEDIA_TYPE_AUDIO, -1, -1, nullptr, 0) >= 0;
  }

  // Feeds the decoder until it gives a frame (into `out`); false at the end of the stream.
  bool receive(AVFrame* out) {
    for (;;) {
      const int got = avcodec_receive_frame(decoder.get(), out);
      if (got == 0) {
        if (out->flags & AV_FRAME_FLAG_DISCARD) {
          av_frame_unref(out);
          continue;
        }
        return true;
      }
      if (got == AVERROR_EOF) return false;
      if (got != AVERROR(EAGAIN)) {
        ++summary.corrupt_packets;  // frame-threaded decoders report bad packets here
        if (demux_done) {
          // A failure while draining: the decoder may not recover; give up on what is left.
          continue;
        }
      }
      if (demux_done) return false;
      readOnePacket();
    }
  }

  void readOnePacket() {
    for (;;) {
      const int read = av_read_frame(format.get(), packet.get());
      if (read < 0) {
        if (read != AVERROR_EOF) {
          summary.truncated = true;
          summary.read_error = detail::errorText(read);
        } else if (info.frame_count_estimate > 0 && packets_read < info.frame_count_estimate &&
                   (format->pb == nullptr || avio_feof(format->pb))) {
          // The index lists more samples than the file holds: cut short mid-stream.
          summary.truncated = true;
          summary.read_error = "the file ends before its last frames";
        }
        demux_done = true;
        avcodec_send_packet(decoder.get(), nullptr);
        return;
      }
      if (packet->stream_index != stream_index) {
        av_packet_unref(packet.get());
        continue;
      }
      ++packets_read;
      if (!(packet->flags & AV_PKT_FLAG_DISCARD) && packet->pts != AV_NOPTS_VALUE) {
        pending_pts.push(packet->pts);
      }
      const int sent = avcodec_send_packet(decoder.get(), packet.get());
      av_packet_unref(packet.get());
      if (sent < 0 && sent != AVERROR(EAGAIN)) ++summary.corrupt_packets;
      return;
    }
  }

  std::int64_t framePts(const AVFrame* f) {
    std::int64_t pts = f->pts != AV_NOPTS_VALUE ? f->pts : f->best_effort_timestamp;
    if (pts == AV_NOPTS_VALUE) {
      // No timestamp at all (raw streams): one nominal frame after the previous one.
      const AVRational rate =
          stream->avg_frame_rate.num > 0 ? stream->avg_frame_rate : AVRational{30, 1};
      const std::int64_t step =
          std::max<std::int64_t>(1, av_rescale_q(1, av_inv_q(rate), time_base));
      pts = last_pts == AV_NOPTS_VALUE ? 0 : last_pts + step;
    }
    return pts;
  }

  std::optional<std::int64_t> tableIndex(std::int64_t pts) const {
    if (!table_valid) return std::nullopt;
    const auto it = std::lower_bound(table_pts.begin(), table_pts.end(), pts);
    if (it == table_pts.end() || *it != pts) return std::nullopt;
    return it - table_pts.begin();
  }

  VideoFrame convert(AVFrame* f, std::int64_t pts) {
    VideoFrame out;
    convertInto(f, pts, out);
    return out;
  }

  // Fills `out`, reusing its buffers' memory (the detection pipeline recycles frames).
  void convertInto(AVFrame* f, std::int64_t pts, VideoFrame& out) {
    while (!pending_pts.empty() && pending_pts.top() < pts) {
      pending_pts.pop();
      ++next_index;  // a frame shown before this one that the decoder dropped
    }
    if (!pending_pts.empty() && pending_pts.top() == pts) pending_pts.pop();
    const auto index = tableIndex(pts);
    out.index = index ? *index : next_index;
    next_index = out.index + 1;
    last_pts = pts;
    out.time_ms = toMs(pts);
    if (f->decode_error_flags != 0 || (f->flags & AV_FRAME_FLAG_CORRUPT)) ++summary.corrupt_frames;
    ++summary.frames;
    last_returned_index = out.index;

    const int w = f->width;
    const int h = f->height;
    const int rotation = info.rotation_deg;
    out.width = (rotation == 90 || rotation == 270) ? h : w;
    out.height = (rotation == 90 || rotation == 270) ? w : h;
    const auto format_id = static_cast<AVPixelFormat>(f->format);

    std::vector<std::uint8_t>& luma_target = rotation == 0 ? out.luma : scratch;
    luma_target.resize(static_cast<std::size_t>(w) * h);
    if (hasPlainLumaPlane(format_id)) {
      // Fast path: copy the Y plane row by row.
      for (int y = 0; y < h; ++y) {
        std::memcpy(luma_target.data() + static_cast<std::size_t>(y) * w,
                    f->data[0] + static_cast<std::ptrdiff_t>(y) * f->linesize[0], w);
      }
    } else {
      sws_gray = sws_getCachedContext(sws_gray, w, h, format_id, w, h, AV_PIX_FMT_GRAY8, SWS_POINT,
                                      nullptr, nullptr, nullptr);
      std::uint8_t* planes[1] = {luma_target.data()};
      const int strides[1] = {w};
      sws_scale(sws_gray, f->data, f->linesize, 0, h, planes, strides);
    }
    if (rotation != 0) rotateImage(scratch.data(), w, h, 1, rotation, out.luma);

    if (!options.colour) {
      out.bgr.clear();
    } else {
      std::vector<std::uint8_t>& bgr_target = rotation == 0 ? out.bgr : scratch;
      bgr_target.resize(static_cast<std::size_t>(w) * h * 3);
      sws_bgr = sws_getCachedContext(sws_bgr, w, h, format_id, w, h, AV_PIX_FMT_BGR24, SWS_BILINEAR,
                                     nullptr, nullptr, nullptr);
      std::uint8_t* planes[1] = {bgr_target.data()};
      const int strides[1] = {w * 3};
      sws_scale(sws_bgr, f->data, f->linesize, 0, h, planes, strides);
      if (rotation != 0) rotateImage(scratch.data(), w, h, 3, rotation, out.bgr);
    }
    av_frame_unref(f);
  }

  void buildTable() {
    if (table_built) return;
    table_built = true;
    FormatPtr scan = openFormat();
    for (unsigned i = 0; i < scan->nb_streams; ++i) {
      if (static_cast<int>(i) != stream_index) scan->streams[i]->discard = AVDISCARD_ALL;
    }
    PacketPtr p(av_packet_alloc());
    bool valid = true;
    std::int64_t last_end = AV_NOPTS_VALUE;
    while (av_read_frame(scan.get(), p.get()) >= 0) {
      if (p->stream_index == stream_index && !(p->flags & AV_PKT_FLAG_DISCARD)) {
        if (p->pts == AV_NOPTS_VALUE) {
          valid = false;
        } else {
          table_pts.push_back(p->pts);
          const std::int64_t end = p->pts + std::max<std::int64_t>(p->duration, 0);
          if (last_end == AV_NOPTS_VALUE || end > last_end) last_end = end;
        }
      }
      av_packet_unref(p.get());
    }
    std::sort(table_pts.begin(), table_pts.end());
    table_pts.erase(std::unique(table_pts.begin(), table_pts.end()), table_pts.end());
    table_valid = valid && !table_pts.empty();
    if (!table_valid) {
      table_pts.clear();
      return;
    }
    table_ms.reserve(table_pts.size());
    for (std::int64_t pts : table_pts) table_ms.push_back(toMs(pts));
    end_ms = std::max(toMs(last_end), table_ms.back());
  }

  void seekDecoder(std::int64_t target_pts, bool to_start) {
    if (to_start ||
        av_seek_frame(format.get(), stream_index, target_pts, AVSEEK_FLAG_BACKWARD) < 0) {
      // Back to the very start: reopening is the one way every demuxer supports.
      decoder.reset();
      format = openFormat();
      for (unsigned i = 0; i < format->nb_streams; ++i) {
        if (static_cast<int>(i) != stream_index) format->streams[i]->discard = AVDISCARD_ALL;
      }
      stream = format->streams[stream_index];
      decoder = detail::openDecoder(path, stream, options.decoder_threads);
      packets_read = 0;
    } else {
      avcodec_flush_buffers(decoder.get());
    }
    demux_done = false;
    last_pts = AV_NOPTS_VALUE;
    pending_pts = {};
  }

  // Decodes from a seek point to the frame with exactly `target_pts` (or the last one before it
  // when that frame cannot be decoded).
  VideoFrame seekTo(std::int64_t target_index) {
    const std::int64_t target_pts = table_pts[target_index];
    // Close ahead of the decoder: just decode forward.
    if (last_returned_index && *last_returned_index < target_index &&
        table_ms[target_index] - table_ms[*last_returned_index] <= 1000) {
      while (receive(frame.get())) {
        const std::int64_t pts = framePts(frame.get());
        if (pts >= target_pts) return convert(frame.get(), pts);
        last_pts = pts;
        av_frame_unref(frame.get());
      }
    }
    // Seek to a keyframe at or before the target; if the decoder's first frame still lies after
    // the target (B-frames: a keyframe's dts is before its pts), seek further back.
    const std::int64_t one_second =
        std::max<std::int64_t>(1, av_rescale_q(1000, {1, 1000}, time_base));
    std::int64_t back = 0;
    for (int attempt = 0;; ++attempt) {
      const bool to_start = attempt >= 6 || target_index == 0;
      seekDecoder(target_pts - back, to_start);
      bool have_held = false;
      bool overshoot = false;
      while (receive(frame.get())) {
        const std::int64_t pts = framePts(frame.get());
        if (pts == target_pts) return convert(frame.get(), pts);
        if (pts > target_pts) {
          if (have_held) return convert(held.get(), framePts(held.get()));
          if (!to_start) {
            overshoot = true;
            av_frame_unref(frame.get());
            break;
          }
          return convert(frame.get(), pts);  // the very first frame of the file
        }
        av_frame_unref(held.get());
        av_frame_move_ref(held.get(), frame.get());
        have_held = true;
        last_pts = pts;
      }
      if (!overshoot) {
        if (have_held) return convert(held.get(), framePts(held.get()));
        if (to_start) {
          throw InputError(path.string() + ": no frame could be decoded near " +
                           std::to_string(table_ms[target_index]) +
                           " ms; the file is damaged there");
        }
      }
      back = back == 0 ? one_second : back * 2;
    }
  }

  VideoFrame frameAtIndex(std::int64_t index) {
    if (last_returned_index && *last_returned_index == index && last_frame) return *last_frame;
    last_frame = seekTo(index);
    return *last_frame;
  }

  std::optional<VideoFrame> last_frame;  // the frame last returned (repeat requests are free)
};

VideoSource::VideoSource(const fs::path& path, VideoSourceOptions options)
    : impl_(std::make_unique<Impl>()) {
  if (options.decoder_threads < 0 || options.decoder_threads > 64) {
    throw InputError("VideoSourceOptions.decoder_threads = " +
                     std::to_string(options.decoder_threads) + ": must be 0 (auto) to 64");
  }
  impl_->path = path;
  impl_->options = options;
  impl_->open();
}

VideoSource::VideoSource(std::shared_ptr<const std::string> bytes, const std::string& name,
                         VideoSourceOptions options)
    : impl_(std::make_unique<Impl>()) {
  if (options.decoder_threads < 0 || options.decoder_threads > 64) {
    throw InputError("VideoSourceOptions.decoder_threads = " +
                     std::to_string(options.decoder_threads) + ": must be 0 (auto) to 64");
  }
  impl_->path = name;
  impl_->bytes = std::move(bytes);
  impl_->options = options;
  impl_->open();
}

VideoSource::~VideoSource() = default;
VideoSource::VideoSource(VideoSource&&) noexcept = default;
VideoSource& VideoSource::operator=(VideoSource&&) noexcept = default;

const VideoInfo& VideoSource::info() const { return impl_->info; }
const DecodeSummary& VideoSource::summary() const { return impl_->summary; }

std::optional<VideoFrame> VideoSource::next() {
  VideoFrame out;
  if (!next(out)) return std::nullopt;
  return out;
}

bool VideoSource::next(VideoFrame& frame) {
  Impl& s = *impl_;
  if (!s.receive(s.frame.get())) return false;
  s.convertInto(s.frame.get(), s.framePts(s.frame.get()), frame);
  if (s.table_built) s.last_frame = frame;
  return true;
}

const std::vector<std::int64_t>& VideoSource::frameTimesMs() {
  impl_->buildTable();
  return impl_->table_ms;
}

VideoFrame VideoSource::frameAt(std::int64_t time_ms) {
  Impl& s = *impl_;
  s.buildTable();
  if (!s.table_valid) {
    throw InputError(s.path.string() +
                     ": its packets carry no presentation timestamps, so frames cannot be "
                     "found by time; remux it into MP4 or MKV (ffmpeg -i IN -c copy OUT.mp4)");
  }
  if (time_ms > s.end_ms) {
    throw InputError(s.path.string() + ": " + std::to_string(time_ms) +
                     " ms is beyond the end of the video (" + std::to_string(s.end_ms) +
                     " ms); pick an earlier time");
  }
  const auto it = std::upper_bound(s.table_ms.begin(), s.table_ms.end(), time_ms);
  const std::int64_t index = it == s.table_ms.begin() ? 0 : (it - s.table_ms.begin()) - 1;
  return s.frameAtIndex(index);
}

std::optional<VideoFrame> VideoSource::nextFrame() {
  Impl& s = *impl_;
  s.buildTable();
  if (s.table_valid && s.last_returned_index) {
    const std::int64_t index = *s.last_returned_index + 1;
    if (index >= static_cast<std::int64_t>(s.table_pts.size())) return std::nullopt;
    return s.frameAtIndex(index);
  }
  return next();
}

std::optional<VideoFrame> VideoSource::previousFrame() {
  Impl& s = *impl_;
  s.buildTable();
  if (!s.table_valid || !s.last_returned_index || *s.last_returned_index <= 0) return std::nullopt;
  return s.frameAtIndex(*s.last_returned_index - 1);
}

}  // namespace ilme::media
