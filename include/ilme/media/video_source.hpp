// VideoSource: frames of a phone video with exact times (FFmpeg's libraries).
//
// Times come from presentation timestamps (variable frame rate, B-frames, streams that do not
// start at 0, edit lists), never from index / fps: `time_ms` is the frame's `pts_time` exactly as
// `ffprobe -show_frames` prints it (pts x stream time base, after the container's edit list),
// rounded to the nearest millisecond. For a phone MP4 the first frame is at 0; a stream that
// starts later (a cut MPEG-TS, `-output_ts_offset`) keeps its offset, see VideoInfo::start_time_ms.
// The display rotation of a portrait phone video (the stream's display matrix, as ffmpeg's
// autorotate reads it) is applied: every image and coordinate is in the displayed orientation,
// origin top-left. Mirroring in the display matrix is not applied.
//
// Frames whose packets are flagged for discard by an edit list are not returned (as ffprobe).
// Decoding goes on past corrupt packets; they are counted in summary().
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ilme::media {

struct VideoInfo {
  std::filesystem::path path;
  int width = 0;        // displayed width in pixels (after rotation)
  int height = 0;       // displayed height in pixels (after rotation)
  int coded_width = 0;  // as stored in the stream
  int coded_height = 0;
  int rotation_deg = 0;                   // clockwise display rotation applied: 0, 90, 180 or 270
  double nominal_fps = 0.0;               // the container's average frame rate (for display only)
  std::int64_t duration_ms = 0;           // container duration; 0 when unknown
  std::int64_t start_time_ms = 0;         // the stream's start time (first frame's pts_time)
  std::int64_t frame_count_estimate = 0;  // from the container; 0 when unknown
  std::string codec;                      // "h264", "hevc", ...
  bool has_audio = false;
};

// One decoded picture. `luma` is always filled (8-bit, width x height, stride == width); `bgr`
// (8-bit B,G,R interleaved, stride == 3 * width) only when colour was asked for.
struct VideoFrame {
  std::int64_t index = 0;    // 0-based display order
  std::int64_t time_ms = 0;  // presentation time, see above
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> luma;
  std::vector<std::uint8_t> bgr;
};

struct VideoSourceOptions {
  bool colour = false;      // also fill VideoFrame::bgr (the studio); detection needs luma only
  int decoder_threads = 2;  // libavcodec threads; 2 measured fastest on 2 cores, 0 = FFmpeg's
                            // choice (cores + 1); raise on bigger machines
};

// Counts of what went wrong while decoding; decoding goes on past corrupt frames.
struct DecodeSummary {
  std::int64_t frames = 0;           // frames returned so far
  std::int64_t corrupt_packets = 0;  // packets the decoder rejected (their frames are missing)
  std::int64_t corrupt_frames = 0;   // frames returned with decoder concealment (damaged image)
  bool truncated = false;            // the file ended before its index said (cut short)
  std::string read_error;            // the demuxer's message when reading stopped early
  std::int64_t decodeErrors() const { return corrupt_packets + corrupt_frames; }
  std::string brief() const;
};

class VideoSource {
 public:
  // Opens the file. Throws InputError naming the file and the problem: missing, empty, not a
  // video, no video stream (audio only), truncated beyond use.
  explicit VideoSource(const std::filesystem::path& path, VideoSourceOptions options = {});
  // The same for a video held in memory (FFmpeg reads it through custom I/O, with no protocol);
  // `name` stands for the file in messages.
  VideoSource(std::shared_ptr<const std::string> bytes, const std::string& name,
              VideoSourceOptions options = {});
  ~VideoSource();
  VideoSource(VideoSource&&) noexcept;
  VideoSource& operator=(VideoSource&&) noexcept;

  const VideoInfo& info() const;

  // The next frame in display order, or nullopt at the end of the stream (or where a truncated
  // file stops; see summary().truncated).
  std::optional<VideoFrame> next();
  // The same into `frame`, reusing its buffers (no allocation per frame); false at the end.
  bool next(VideoFrame& frame);

  // Accurate seek: the frame shown at time_ms (the last frame whose time is <= time_ms; the first
  // frame for earlier times). Throws InputError when time_ms is beyond the end of the video (after
  // the last frame's time plus its duration). After frameAt, next() continues with the following
  // frame. The first call scans the file's packets once (no decoding) to list every frame's time.
  VideoFrame frameAt(std::int64_t time_ms);
  // Stepping from the last frame returned by next() / frameAt (nullopt at either end).
  std::optional<VideoFrame> nextFrame();
  std::optional<VideoFrame> previousFrame();

  // Every frame's time in display order (index i -> times[i]); scans the packets once, as frameAt.
  const std::vector<std::int64_t>& frameTimesMs();

  const DecodeSummary& summary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ilme::media
