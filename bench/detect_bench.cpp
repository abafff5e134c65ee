// Detection speed: decode-only against decode + detect, with 1 and 2 detection threads, on
// synthetic 1280x720 30 fps and 1920x1080 60 fps H.264 captures of 20 s (ilme synth), and peak
// memory for a short and a long clip. Goal (issue 3): decode + detect >= 0.9 of decode-only on
// 2 cores; memory flat with clip length. Prints figures only; never fails on timing.
//
//   build/bench/detect_bench [--clips DIR] [--seconds S] [--track-only]
//   build/bench/detect_bench [--clips DIR] [--seconds S] --once decode|windowed|full 720|1080
//
// The clips are rendered once into DIR (default /tmp/ilme-detect-bench) and reused. --once runs
// one pass of one mode on one clip (calibration included for the tracking modes) and prints its
// fps and CPU time: a command to profile, e.g. under valgrind --tool=callgrind.
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "ilme/markers/calibrate_video.hpp"
#include "ilme/markers/detect_video.hpp"
#include "ilme/markers/detector.hpp"
#include "ilme/media/video_source.hpp"
#include "ilme/synth/capture.hpp"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// CPU seconds (user + system) of this process so far, all threads.
double cpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
         1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

// CPU ms per frame of the last measured run (the machine is shared: CPU time is what the two
// cores would be busy with if they were ours alone).
double g_cpu_ms_per_frame = 0.0;

fs::path ensureClip(const fs::path& dir, int width, int height, double fps, double seconds) {
  const std::string name = std::to_string(width) + "x" + std::to_string(height) + "_" +
                           std::to_string(static_cast<int>(fps)) + "fps_" +
                           std::to_string(static_cast<int>(seconds)) + "s";
  const fs::path folder = dir / name;
  const fs::path video = folder / "capture.mp4";
  if (fs::exists(video)) return video;
  ilme::synth::CaptureOptions options;
  options.width = width;
  options.height = height;
  options.fps = fps;
  options.duration_s = seconds;
  options.audio = false;
  options.sensors = false;
  std::printf("rendering %s with ilme synth ...\n", name.c_str());
  std::fflush(stdout);
  const auto summary = ilme::synth::generateCapture(options, folder);
  std::printf("  %s\n", summary.brief().c_str());
  return video;
}

// Frames per second of decoding alone (luma, the detection fast path).
double decodeOnlyFps(const fs::path& video, std::int64_t* frames_out) {
  const auto start = Clock::now();
  const double cpu = cpuSeconds();
  ilme::media::VideoSource source(video, {.colour = false, .decoder_threads = 2});
  std::int64_t frames = 0;
  ilme::media::VideoFrame frame;  // reused, as the detection pipeline does
  while (source.next(frame)) ++frames;
  *frames_out = frames;
  g_cpu_ms_per_frame = 1000.0 * (cpuSeconds() - cpu) / frames;
  return frames / secondsSince(start);
}

ilme::markers::DetectVideoSummary decodeDetect(const fs::path& video, int threads) {
  ilme::markers::DetectVideoOptions options;
  options.threads = threads;
  options.decoder_threads = 2;
  const double cpu = cpuSeconds();
  auto summary =
      ilme::markers::detectVideo(video, options, [](ilme::markers::FrameCandidates&&) {});
  g_cpu_ms_per_frame = 1000.0 * (cpuSeconds() - cpu) / summary.frames;
  return summary;
}

// Detection alone on frames already in memory, one thread: ms per frame.
double detectOnlyMs(const fs::path& video, int frames) {
  ilme::media::VideoSource source(video);
  std::vector<ilme::media::VideoFrame> images;
  while (static_cast<int>(images.size()) < frames) {
    auto frame = source.next();
    if (!frame) break;
    images.push_back(std::move(*frame));
  }
  ilme::markers::MarkerDetector detector;
  std::size_t candidates = 0;
  timespec t0{}, t1{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t0);  // CPU time: robust on a shared machine
  for (int pass = 0; pass < 3; ++pass) {
    for (const auto& image : images) candidates += detector.detect(image).size();
  }
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t1);
  const double ms =
      (1000.0 * (t1.tv_sec - t0.tv_sec) + 1e-6 * (t1.tv_nsec - t0.tv_nsec)) / (3.0 * images.size());
  if (candidates == 0) std::printf("  (no candidates found)\n");
  return ms;
}

// Peak resident memory (MB) of detecting `video` in a child process.
double peakRssMb(const fs::path& video, int threads) {
  std::fflush(stdout);
  const pid_t child = fork();
  if (child == 0) {
    try {
      decodeDetect(video, threads);
    } catch (...) {
      _exit(1);
    }
    _exit(0);
  }
  int status = 0;
  rusage usage{};
  wait4(child, &status, 0, &usage);
  return usage.ru_maxrss / 1024.0;
}

fs::path makeLongerClip(const fs::path& source, const fs::path& out, int repeats, double seconds) {
  if (fs::exists(out)) return out;
  std::string command = "ffmpeg -nostdin -v error -y ";
  if (repeats > 1) command += "-stream_loop " + std::to_string(repeats - 1) + " ";
  command += "-i '" + source.string() + "' ";
  if (seconds > 0) command += "-t " + std::to_string(seconds) + " ";
  command += "-c copy '" + out.string() + "'";
  if (std::system(command.c_str()) != 0) std::printf("ffmpeg failed: %s\n", command.c_str());
  return out;
}

ilme::markers::Calibration calibrateBenchClip(const fs::path& video) {
  ilme::markers::CalibrateVideoOptions cal;
  cal.layout = ilme::markers::defaultMarkerLayout();
  cal.times_ms = {1250, 1950, 2600};  // the synthetic capture's calibration holds
  return ilme::markers::calibrateVideo(video, cal);
}

// One pass of one mode, timed from after the calibration: what a profiler should look at.
int runOnce(const fs::path& video, const std::string& mode) {
  std::int64_t frames = 0;
  double fps = 0.0;
  if (mode == "decode") {
    fps = decodeOnlyFps(video, &frames);
  } else {
    const ilme::markers::Calibration calibration = calibrateBenchClip(video);
    ilme::markers::TrackVideoOptions options;
    options.windowed = mode == "windowed";
    const auto started = Clock::now();
    const double cpu = cpuSeconds();
    const auto result = ilme::markers::trackVideo(video, calibration, options, {}, "bench");
    frames = static_cast<std::int64_t>(result.tracks.size());
    g_cpu_ms_per_frame = 1000.0 * (cpuSeconds() - cpu) / static_cast<double>(frames);
    fps = static_cast<double>(frames) / secondsSince(started);
  }
  std::printf("%s %s: %lld frames, %.0f fps, %.2f CPU ms per frame\n", mode.c_str(),
              video.string().c_str(), static_cast<long long>(frames), fps, g_cpu_ms_per_frame);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  fs::path dir = "/tmp/ilme-detect-bench";
  double seconds = 20.0;
  bool track_only = false;  // --track-only: only the tracking-speed table
  std::string once_mode;    // --once MODE HEIGHT: one pass, for a profiler
  int once_height = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--track-only") {
      track_only = true;
    } else if (flag == "--once" && i + 2 < argc) {
      once_mode = argv[++i];
      once_height = std::atoi(argv[++i]);
      if ((once_mode != "decode" && once_mode != "windowed" && once_mode != "full") ||
          (once_height != 720 && once_height != 1080)) {
        std::fprintf(stderr, "--once takes decode, windowed or full, then 720 or 1080\n");
        return 2;
      }
    } else if (flag == "--clips" && i + 1 < argc) {
      dir = argv[++i];
    } else if (flag == "--seconds" && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: detect_bench [--clips DIR] [--seconds S] [--track-only | --once "
                   "decode|windowed|full 720|1080]\n");
      return 2;
    }
  }
  fs::create_directories(dir);
  struct Case {
    int width, height;
    double fps;
  };
  const Case cases[] = {{1280, 720, 30.0}, {1920, 1080, 60.0}};
  std::vector<fs::path> clips;
  for (const Case& c : cases) clips.push_back(ensureClip(dir, c.width, c.height, c.fps, seconds));
  if (!once_mode.empty()) return runOnce(clips[once_height == 720 ? 0 : 1], once_mode);

  if (!track_only) {
    std::printf("\nDetection speed (%u cores; thesis: 38 fps for 720p30 on one core, table 4.1)\n",
                std::thread::hardware_concurrency());
    std::printf("%-16s %10s %12s %12s %8s %8s %10s %10s\n", "clip", "decode fps", "detect 1 thr",
                "detect 2 thr", "ratio 1", "ratio 2", "x realtime", "x thesis");
    for (std::size_t i = 0; i < clips.size(); ++i) {
      const Case& c = cases[i];
      std::int64_t frames = 0;
      // Warm the file cache, then measure each mode twice and keep the best run.
      decodeOnlyFps(clips[i], &frames);
      double decode = 0.0, one = 0.0, two = 0.0;
      double cpu_decode = 1e9, cpu_one = 1e9, cpu_two = 1e9;
      double candidates = 0.0;
      for (int run = 0; run < 3; ++run) {
        decode = std::max(decode, decodeOnlyFps(clips[i], &frames));
        cpu_decode = std::min(cpu_decode, g_cpu_ms_per_frame);
        const auto s1 = decodeDetect(clips[i], 1);
        one = std::max(one, s1.fps());
        cpu_one = std::min(cpu_one, g_cpu_ms_per_frame);
        const auto s2 = decodeDetect(clips[i], 2);
        two = std::max(two, s2.fps());
        cpu_two = std::min(cpu_two, g_cpu_ms_per_frame);
        candidates = s2.candidatesPerFrame();
      }
      char label[64];
      std::snprintf(label, sizeof(label), "%dx%d@%.0f", c.width, c.height, c.fps);
      std::printf("%-16s %10.0f %12.0f %12.0f %8.2f %8.2f %10.1f %10.1f\n", label, decode, one, two,
                  one / decode, two / decode, two / c.fps, two / 38.0);
      std::printf(
          "  %lld frames, %.1f candidates per frame, detection alone %.2f ms/frame on one "
          "thread\n",
          static_cast<long long>(frames), candidates, detectOnlyMs(clips[i], 60));
      std::printf(
          "  CPU ms per frame: decode %.2f, decode+detect %.2f (1 thr) %.2f (2 thr); "
          "CPU ratio %.2f / %.2f\n",
          cpu_decode, cpu_one, cpu_two, cpu_decode / cpu_one, cpu_decode / cpu_two);
      std::fflush(stdout);
    }
  }

  // Tracking at the decoder's speed (issue 11): `ilme track`'s path, decode + detect + track,
  // with windowed detection (default) and full-frame detection on all cores, against
  // decode-only. Calibrated on the capture's own calibration holds.
  std::printf("\nTracking speed (decode + detect + track, as ilme track; goal >= 0.9 of decode)\n");
  std::printf("%-16s %10s %14s %14s %8s %8s\n", "clip", "decode fps", "track windowed",
              "track full", "ratio w", "ratio f");
  for (std::size_t i = 0; i < clips.size(); ++i) {
    const Case& c = cases[i];
    const ilme::markers::Calibration calibration = calibrateBenchClip(clips[i]);
    std::int64_t frames = 0;
    double decode = 0.0, windowed = 0.0, full = 0.0;
    double cpu_decode = 1e9, cpu_windowed = 1e9;
    ilme::markers::TrackVideoResult last;
    for (int run = 0; run < 3; ++run) {
      decode = std::max(decode, decodeOnlyFps(clips[i], &frames));
      cpu_decode = std::min(cpu_decode, g_cpu_ms_per_frame);
      for (bool window : {true, false}) {
        ilme::markers::TrackVideoOptions options;
        options.windowed = window;
        const auto started = std::chrono::steady_clock::now();
        const double cpu = cpuSeconds();
        auto result = ilme::markers::trackVideo(clips[i], calibration, options, {}, "bench");
        const double took =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        const double fps = static_cast<double>(result.tracks.size()) / took;
        (window ? windowed : full) = std::max(window ? windowed : full, fps);
        if (window) {
          cpu_windowed = std::min(cpu_windowed, 1000.0 * (cpuSeconds() - cpu) /
                                                    static_cast<double>(result.tracks.size()));
          last = std::move(result);
        }
      }
    }
    char label[64];
    std::snprintf(label, sizeof(label), "%dx%d@%.0f", c.width, c.height, c.fps);
    std::printf("%-16s %10.0f %14.0f %14.0f %8.2f %8.2f\n", label, decode, windowed, full,
                windowed / decode, full / decode);
    std::printf(
        "  windowed: %lld of %lld frames in full, %.1f %% of the pixels detected; CPU ms per "
        "frame: decode %.2f, windowed track %.2f (CPU ratio %.2f)\n",
        static_cast<long long>(last.frames_full), static_cast<long long>(last.frames_detected),
        100.0 * last.pixels_detected_share, cpu_decode, cpu_windowed, cpu_decode / cpu_windowed);
    std::fflush(stdout);
  }

  if (track_only) return 0;
  // Memory: the 720p clip cut to 5 s against the same clip looped to 6x its length.
  const fs::path short_clip = makeLongerClip(clips[0], dir / "short_5s.mp4", 1, 5.0);
  const fs::path long_clip = makeLongerClip(clips[0], dir / "long_6x.mp4", 6, 0.0);
  std::int64_t short_frames = 0, long_frames = 0;
  decodeOnlyFps(short_clip, &short_frames);
  decodeOnlyFps(long_clip, &long_frames);
  const double short_mb = peakRssMb(short_clip, 2);
  const double long_mb = peakRssMb(long_clip, 2);
  std::printf("\nPeak memory, decode + detect with 2 threads, 1280x720:\n");
  std::printf("  %6lld frames: %6.1f MB\n  %6lld frames: %6.1f MB  (ratio %.2f)\n",
              static_cast<long long>(short_frames), short_mb, static_cast<long long>(long_frames),
              long_mb, long_mb / short_mb);
  return 0;
}
