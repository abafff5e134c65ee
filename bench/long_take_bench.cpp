// Memory of long takes (issue 16): a one-hour 1080p60 capture through `ilme process`, and the
// studio opening and scrubbing it, against a one-minute capture of the same kind.
//
// Usage: long_take_bench [WORK_DIR] [--minutes M] [--process-minutes P]
//        (default /tmp/ilme-long-take, M = P = 60; the studio rows use M, the process rows P)
//
// The hour is real 1080p60 H.264 with AAC sound, decoded by the real pipeline, made cheaply: a
// 10 s synthetic capture (synth, 1920x1080 at 60 fps, x264 ultrafast) is calibrated, then copied
// end to end without re-encoding (ffmpeg -stream_loop -c copy) into 1 and M minutes. The face
// repeats every 10 s; every frame is still decoded, detected and tracked. Each run is a child
// process, so its peak RSS (wait4's ru_maxrss) is its own:
//   - process: `ilme process` of a project with that video, one take over all of it;
//   - studio:  a StudioDocument opens the project (not processed: the video, its frame times) and
//              scrubs 60 positions spread over the video, decoding each frame in colour.
// Prints the peak RSS of each and the ratio 60 min / 1 min (goal: at most 1.10). Runs niced;
// takes about as long as decoding and detecting the hour once.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <QCoreApplication>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "ilme/markers/calibrate_video.hpp"
#include "ilme/studio/studio_document.hpp"
#include "ilme/synth/capture.hpp"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

fs::path selfDir() { return fs::read_symlink("/proc/self/exe").parent_path(); }

struct ChildRun {
  int exit_code = -1;
  double peak_rss_mb = 0.0;
  double seconds = 0.0;
};

// Runs argv as a niced child; its peak RSS from wait4.
ChildRun runChild(const std::vector<std::string>& argv, const fs::path& log) {
  const auto start = Clock::now();
  std::fflush(stdout);  // or the child prints what the parent had buffered
  const pid_t pid = ::fork();
  if (pid == 0) {
    (void)::nice(10);
    std::FILE* out = std::freopen(log.c_str(), "w", stdout);
    (void)out;
    ::dup2(::fileno(stdout), 2);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    std::_Exit(127);
  }
  int status = 0;
  rusage usage{};
  ::wait4(pid, &status, 0, &usage);
  ChildRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.peak_rss_mb = usage.ru_maxrss / 1024.0;
  run.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return run;
}

int shell(const std::string& command) { return std::system(command.c_str()); }

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

// The 10 s segment and its calibration, made once.
void makeSegment(const fs::path& dir) {
  if (fs::exists(dir / "segment" / "capture.mp4") && fs::exists(dir / "calibration.json")) return;
  ilme::synth::CaptureOptions options;
  options.seed = 16;
  options.duration_s = 10.0;
  options.width = 1920;
  options.height = 1080;
  options.fps = 60.0;
  options.preset = "ultrafast";
  options.sensors = false;
  const auto made = ilme::synth::generateCapture(options, dir / "segment");
  std::printf("segment: %s\n", made.brief().c_str());
  ilme::markers::CalibrateVideoOptions calibrate;
  calibrate.layout = ilme::synth::captureLayout(options);
  for (const auto& pose : made.calibration) {
    const std::string name = pose.name;
    calibrate.times_ms[name == "neutral" ? 0
                       : name == "min"   ? 1
                                         : 2] =
        static_cast<std::int64_t>(std::llround(pose.time_s * 1000.0));
  }
  ilme::markers::writeCalibration(
      ilme::markers::calibrateVideo(dir / "segment" / "capture.mp4", calibrate),
      dir / "calibration.json");
}

// `minutes` of the segment end to end, stream-copied, and a project on it.
fs::path makeLong(const fs::path& dir, int minutes) {
  const std::string name = std::to_string(minutes) + "min";
  const fs::path video = dir / (name + ".mp4");
  if (!fs::exists(video)) {
    const int loops = minutes * 6;
    const std::string command =
        "nice ffmpeg -v error -y -stream_loop " + std::to_string(loops - 1) + " -i " +
        quoted(dir / "segment" / "capture.mp4") + " -c copy -movflags +faststart " + quoted(video);
    if (shell(command) != 0) throw std::runtime_error("ffmpeg failed: " + command);
  }
  const fs::path project = dir / (name + ".json");
  std::ofstream(project) << "{\"format\": \"ilme-project\", \"version\": 1, \"name\": \"" << name
                         << "\", \"sources\": {\"video\": \"" << video.filename().string()
                         << "\"}, \"calibration\": \"calibration.json\"}\n";
  return project;
}

// Child mode: open the project in a StudioDocument and scrub it.
int studioScrub(const fs::path& project) {
  int argc = 1;
  char name[] = "long_take_bench";
  char* argv[] = {name, nullptr};
  QCoreApplication app(argc, argv);
  ilme::studio::StudioDocument document;
  const auto start = Clock::now();
  document.open(project);
  const double open_s = std::chrono::duration<double>(Clock::now() - start).count();
  const auto& times = document.frameTimesMs();
  const std::int64_t duration = document.durationMs();
  const auto scrub_start = Clock::now();
  std::int64_t decoded = 0;
  for (int i = 0; i < 60; ++i) {
    document.setTimeMs(duration * i / 60);
    decoded += document.currentFrame().bgr.empty() ? 0 : 1;
  }
  const double scrub_s = std::chrono::duration<double>(Clock::now() - scrub_start).count();
  std::printf("frames %zu, duration %.1f s, opened in %.2f s, 60 seeks in %.2f s, %lld decoded\n",
              times.size(), duration / 1000.0, open_s, scrub_s, static_cast<long long>(decoded));
  return decoded == 60 ? 0 : 1;
}

std::string lastLine(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--studio-scrub") return studioScrub(argv[2]);
  fs::path dir = "/tmp/ilme-long-take";
  int minutes = 60;
  int process_minutes = 60;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--minutes" && i + 1 < argc) {
      minutes = std::atoi(argv[++i]);
    } else if (a == "--process-minutes" && i + 1 < argc) {
      process_minutes = std::atoi(argv[++i]);
    } else {
      dir = a;
    }
  }
  fs::create_directories(dir);
  const fs::path ilme = selfDir().parent_path() / "ilme";
  const fs::path self = fs::read_symlink("/proc/self/exe");
  makeSegment(dir);

  // The studio: open and scrub 1 and M minutes.
  ChildRun studio[2];
  for (int k = 0; k < 2; ++k) {
    const int m = k == 0 ? 1 : minutes;
    const fs::path project = makeLong(dir, m);
    const fs::path log = dir / ("studio-" + std::to_string(m) + ".log");
    studio[k] = runChild({self.string(), "--studio-scrub", project.string()}, log);
    std::printf("studio  %3d min: %s\n", m, lastLine(log).c_str());
  }
  // ilme process: 1 and P minutes.
  ChildRun process[2];
  for (int k = 0; k < 2; ++k) {
    const int m = k == 0 ? 1 : process_minutes;
    const fs::path project = makeLong(dir, m);
    const fs::path log = dir / ("process-" + std::to_string(m) + ".log");
    process[k] = runChild({ilme.string(), "process", project.string(), "-o",
                           (dir / ("out-" + std::to_string(m))).string()},
                          log);
    std::printf("process %3d min: exit %d in %.0f s: %s\n", m, process[k].exit_code,
                process[k].seconds, lastLine(log).c_str());
  }
  std::printf("\n| run | 1 min peak RSS | longer take | its peak RSS | ratio (goal <= 1.10) |\n");
  std::printf("|---|---|---|---|---|\n");
  std::printf("| ilme process | %.0f MB | %d min | %.0f MB | %.2f |\n", process[0].peak_rss_mb,
              process_minutes, process[1].peak_rss_mb,
              process[1].peak_rss_mb / process[0].peak_rss_mb);
  std::printf("| studio: open + 60 seeks | %.0f MB | %d min | %.0f MB | %.2f |\n",
              studio[0].peak_rss_mb, minutes, studio[1].peak_rss_mb,
              studio[1].peak_rss_mb / studio[0].peak_rss_mb);
  std::printf("process: %.1f MB more per extra minute of 1080p60; wall %.0f s and %.0f s\n",
              (process[1].peak_rss_mb - process[0].peak_rss_mb) / std::max(1, process_minutes - 1),
              process[0].seconds, process[1].seconds);
  const bool ok = process[0].exit_code == 0 && process[1].exit_code == 0 &&
                  studio[0].exit_code == 0 && studio[1].exit_code == 0;
  return ok ? 0 : 1;
}
