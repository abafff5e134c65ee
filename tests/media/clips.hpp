// Test clips made at test time with the ffmpeg CLI inside a TempDir, and ffprobe as the oracle for
// frame times. Frames carry their own number burnt in as bright blocks, so a test can tell which
// frame it got without trusting the code under test.
#pragma once

#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "ilme/media/video_source.hpp"

namespace ilme::test {

// Runs a shell command with its output discarded; returns its exit status.
inline int runQuiet(const std::string& command) {
  return std::system((command + " >/dev/null 2>&1").c_str());
}

// Runs a shell command and returns what it printed on stdout.
inline std::string captureOutput(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error("cannot run " + command);
  char buffer[4096];
  std::size_t got = 0;
  while ((got = fread(buffer, 1, sizeof(buffer), pipe)) > 0) out.append(buffer, got);
  pclose(pipe);
  return out;
}

inline std::string quoted(const std::filesystem::path& path) { return "'" + path.string() + "'"; }

// Every video frame's pts_time (seconds) in display order, as `ffprobe -show_frames` prints it.
inline std::vector<double> ffprobeFrameTimes(const std::filesystem::path& video) {
  const std::string text = captureOutput(
      "ffprobe -v error -select_streams v:0 -show_frames -show_entries frame=pts_time -of "
      "csv=p=0 " +
      quoted(video) + " 2>/dev/null");
  std::vector<double> times;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    if (line.empty() || !(std::isdigit(static_cast<unsigned char>(line[0])) || line[0] == '-')) {
      continue;
    }
    times.push_back(std::stod(line.substr(0, line.find(','))));
  }
  return times;
}

// The number burnt into a frame: kBits blocks of kBlock x kBlock pixels in a row starting at
// (kLeft, kTop), bright for a one bit, most significant first.
constexpr int kBits = 10;
constexpr int kBlock = 24;
constexpr int kLeft = 16;
constexpr int kTop = 96;

inline void burnNumber(std::vector<std::uint8_t>& luma, int width, int number) {
  for (int bit = 0; bit < kBits; ++bit) {
    const bool on = (number >> (kBits - 1 - bit)) & 1;
    for (int y = kTop; y < kTop + kBlock; ++y) {
      for (int x = kLeft + bit * kBlock; x < kLeft + (bit + 1) * kBlock; ++x) {
        luma[static_cast<std::size_t>(y) * width + x] = on ? 235 : 16;
      }
    }
  }
}

// Reads the burnt-in number back from a luma image in the orientation it was drawn.
inline int readNumber(const std::vector<std::uint8_t>& luma, int width) {
  int number = 0;
  for (int bit = 0; bit < kBits; ++bit) {
    int sum = 0;
    const int cx = kLeft + bit * kBlock + kBlock / 2;
    const int cy = kTop + kBlock / 2;
    for (int y = cy - 4; y < cy + 4; ++y) {
      for (int x = cx - 4; x < cx + 4; ++x) sum += luma[static_cast<std::size_t>(y) * width + x];
    }
    number = (number << 1) | (sum / 64 > 128 ? 1 : 0);
  }
  return number;
}

inline int readNumber(const media::VideoFrame& frame) {
  return readNumber(frame.luma, frame.width);
}

// Writes `count` grey 320x240 frames with their number burnt in as raw 8-bit video.
inline void writeNumberedRaw(const std::filesystem::path& raw, int count, int width = 320,
                             int height = 240) {
  std::ofstream out(raw, std::ios::binary);
  std::vector<std::uint8_t> luma(static_cast<std::size_t>(width) * height);
  for (int n = 0; n < count; ++n) {
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        luma[static_cast<std::size_t>(y) * width + x] =
            static_cast<std::uint8_t>(40 + (x + y + 3 * n) % 40);
      }
    }
    burnNumber(luma, width, n);
    out.write(reinterpret_cast<const char*>(luma.data()),
              static_cast<std::streamsize>(luma.size()));
  }
}

// Encodes `count` numbered frames at 30 fps input rate into `out` with extra ffmpeg arguments
// placed after the input (filters, codec, container options). Throws if ffmpeg fails.
inline std::filesystem::path makeNumberedClip(const std::filesystem::path& dir,
                                              const std::string& name, int count,
                                              const std::string& output_args) {
  const std::filesystem::path raw = dir / (name + ".gray");
  writeNumberedRaw(raw, count);
  const std::filesystem::path out = dir / name;
  const std::string command =
      "ffmpeg -nostdin -v error -y -f rawvideo -pix_fmt gray -s 320x240 "
      "-framerate 30 -i " +
      quoted(raw) + " " + output_args + " " + quoted(out);
  if (runQuiet(command) != 0) throw std::runtime_error("ffmpeg failed: " + command);
  std::filesystem::remove(raw);
  return out;
}

// A variable-frame-rate H.264 clip with B-frames: every fourth frame interval is 1.5x longer.
inline std::filesystem::path makeVfrClip(
    const std::filesystem::path& dir, const std::string& name, int count = 60,
    const std::string& codec = "-c:v libx264 -bf 3 -g 12 -qp 4 -pix_fmt yuv420p") {
  return makeNumberedClip(
      dir, name, count,
      "-vf \"settb=1/3000,setpts='(N+floor(N/4)*0.5)/(30*TB)'\" -fps_mode passthrough " + codec);
}

struct PacketPlace {
  std::size_t pos = 0;
  std::size_t size = 0;
};

// The video packets' byte positions and sizes in decode order (ffprobe -show_packets).
inline std::vector<PacketPlace> videoPackets(const std::filesystem::path& video) {
  const std::string text = captureOutput(
      "ffprobe -v error -select_streams v:0 -show_packets -show_entries packet=pos,size -of "
      "csv=p=0 " +
      quoted(video) + " 2>/dev/null");
  std::vector<PacketPlace> packets;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    const std::size_t comma = line.find(',');
    if (comma == std::string::npos) continue;
    // ffprobe prints size before pos.
    packets.push_back({std::stoul(line.substr(comma + 1)), std::stoul(line.substr(0, comma))});
  }
  return packets;
}

// Copies `video` to `out` with the start of packet `k` (its NAL length prefix and header) turned to
// garbage, so the decoder rejects that packet.
inline void corruptPacket(const std::filesystem::path& video, const std::filesystem::path& out,
                          std::size_t k) {
  const auto packets = videoPackets(video);
  if (k >= packets.size()) throw std::runtime_error("no such packet");
  std::ifstream in(video, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (std::size_t i = 0; i < 16 && i < packets[k].size; ++i) bytes[packets[k].pos + i] = '\xff';
  std::ofstream(out, std::ios::binary) << bytes;
}

}  // namespace ilme::test
