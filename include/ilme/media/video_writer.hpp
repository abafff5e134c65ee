// VideoWriter: an MP4 file the way a phone writes one (FFmpeg's libavcodec / libavformat).
//
// H.264 (libx264, yuv420p, a closed GOP, optional B-frames) plus an optional AAC audio stream from
// float PCM. Every frame carries its own presentation time in integer milliseconds, so the same
// writer makes constant-rate files (times round(i * 1000 / fps)) and variable-rate ones (any
// strictly increasing times). A display-rotation tag (the display-matrix side data a phone writes
// when it films in portrait) can be set; the frames handed to writeFrame are then the *coded*
// (stored) pictures: rotate the displayed image counter-clockwise by the tag's angle first.
//
// Times: the video stream's time base is 1 ms, so ffprobe's `pts_time` of frame i is exactly
// time_ms / 1000 (the first frame's time should be 0). Audio sample 0 is at time 0.
//
// The file is written under a temporary name beside `path` and renamed over it by finish(); if
// anything fails, or the writer is destroyed before finish(), nothing is left behind.
//
// Output is byte-identical for identical input on the same FFmpeg build: the encoders run with a
// fixed thread count and the muxer writes no creation time and no library version strings.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "ilme/model/status.hpp"

namespace ilme::media {

struct VideoWriterOptions {
  int width = 1280;      // coded picture width in pixels; even, >= 16
  int height = 720;      // coded picture height in pixels; even, >= 16
  double fps = 30.0;     // nominal frame rate, Hz; only a hint to rate control and players
                         // (times come from writeFrame); set the real mean rate for VFR
  int rotation_deg = 0;  // clockwise display rotation a player applies: 0, 90, 180 or 270
                         // (a phone held in portrait writes 90)
  int crf = 20;          // x264 constant rate factor: 0 lossless .. 51 worst; phones look
                         // like 18..23; lower keeps small bright markers crisper
  std::string preset = "veryfast";  // x264 preset: ultrafast (fastest) .. veryslow
  std::string tune;                 // x264 tune ("", "film", "fastdecode", ...); empty = none
  int gop_frames = 30;              // keyframe interval in frames (phones: about 1 s); >= 1
  int b_frames = 0;                 // consecutive B-frames, 0..4 (0 = none, as many phones)
  int encoder_threads = 2;          // fixed so the output is reproducible on any machine; >= 1
  // Audio: 0 channels = no audio stream.
  int audio_channels = 0;      // 0 (none), 1 or 2
  int audio_rate_hz = 48000;   // sample rate of the PCM given to writeAudio
  int audio_bitrate = 128000;  // AAC bit rate, bits per second
  Status validate() const;
};

// Pixel layouts writeFrame accepts.
enum class PixelFormat {
  bgr24,    // B,G,R interleaved, one plane (what OpenCV's Mat CV_8UC3 holds)
  gray8,    // luma only; chroma is written neutral (a grey picture)
  yuv420p,  // three planes: Y full size, U and V half width and half height
};

// A picture in memory, not owned. Plane 0 is the only plane for bgr24 and gray8.
struct ImageView {
  PixelFormat format = PixelFormat::bgr24;
  int width = 0;
  int height = 0;
  const std::uint8_t* planes[3] = {nullptr, nullptr, nullptr};
  int strides[3] = {0, 0, 0};  // bytes per row of each plane
};

// Summary of a finished file.
struct VideoWriteSummary {
  std::filesystem::path path;
  std::int64_t frames = 0;
  std::int64_t duration_ms = 0;    // last frame's time (+ its nominal duration)
  std::int64_t audio_samples = 0;  // per channel
  std::int64_t bytes = 0;
  std::string brief() const;  // "capture.mp4: 1800 frames, 60.0 s, 1280x720, 12.3 MB"
};

class VideoWriter {
 public:
  // Opens the encoders and the temporary file. Throws InputError naming `path` when the options
  // are invalid, the folder is not writable or an encoder is missing (install libavcodec-extra
  // or ffmpeg's libx264 support).
  VideoWriter(const std::filesystem::path& path, const VideoWriterOptions& options);
  // Without finish(): removes the temporary file.
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  const VideoWriterOptions& options() const;

  // Encodes one picture of exactly options().width x height shown from `time_ms` on. Times must
  // strictly increase. Throws std::invalid_argument on a wrong size or a time that does not
  // increase; InputError naming the file on an encoder or disk failure.
  void writeFrame(const ImageView& image, std::int64_t time_ms);
  // Convenience for the common layouts (stride = width * 3 / width).
  void writeBgr(const std::uint8_t* bgr, std::int64_t time_ms);
  void writeGray(const std::uint8_t* luma, std::int64_t time_ms);

  // Appends `sample_frames` frames of interleaved float PCM in [-1, 1] (audio_channels values
  // per frame), contiguous from time 0. Feed it in chunks alongside the video (say one video
  // frame's worth at a time) so the muxer does not have to buffer the whole stream.
  void writeAudio(const float* interleaved, std::size_t sample_frames);

  // Flushes the encoders, writes the index and renames the file into place. Call once.
  VideoWriteSummary finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ilme::media
