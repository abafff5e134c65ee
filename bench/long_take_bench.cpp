// Memory of long takes (issue 16): a one-hour 1080p60 capture through `ilme process`, and the
// studio opening and scrubbing it, against a one-minute capture of the same kind.
//
// Usage: long_take_bench [WORK_DIR] [--minutes M] [--decode-minutes D] [--ilme PATH]
//        (default /tmp/ilme-long-take, M = 60, D = 3; 0 skips the decoding rows; --ilme runs
//        another build's ilme, e.g. main's, for the figures before a change)
//
// The input is real 1080p60 H.264 with AAC sound, made cheaply: a 10 s synthetic capture (synth,
// 1920x1080 at 60 fps, x264 ultrafast) is calibrated, then copied end to end without re-encoding
// (ffmpeg -stream_loop -c copy) into 1 and M minutes. Its detections (`ilme detect`'s CSV of the
// 10 s, every candidate of every frame) are repeated the same way, frame numbers and times shifted.
// Each run is a child process, so its peak RSS (wait4's ru_maxrss) is its own:
//   - process, from detections: `ilme process --detections` of a project with that video, one take
//     over all of it. Everything after detection runs on every frame of the hour: tracking, gap
//     filling, smoothing, normalization, the rig, the take's samples and the animation file, the
//     tracks CSV, and the take's audio decoded from the hour's AAC and written as WAV. Decoding and
//     detecting the frames is left out only because an hour of 1080p60 takes an hour or more on
//     this machine; that step hands on one frame at a time (a bounded queue of decoded frames), so
//     its memory does not grow with the take, which the next row checks:
//   - process, decoding: plain `ilme process` of 1 and D minutes (decode, detect, track, all);
//   - studio:  a StudioDocument opens the M-minute project (not processed: the video, its frame
//              times) and scrubs 60 positions spread over the video, decoding each frame in colour;
//              then the same after processing (its tracks.csv loaded); then also computing what the
//              panes show (smoothed tracks, face, bones, animation, review list) with three
//              corrections undone and redone; then, instead of the panes, keeping a Track pass's
//              candidates.
//              Each studio row's last line gives its resident memory after every stage.
// Prints the peak RSS of each, the ratio long / 1 min (goal: at most 1.10) and what each further
// frame adds (bytes per frame). Runs niced.
#include <malloc.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <QCoreApplication>
#include <QUndoStack>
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
#include "ilme/markers/detections_csv.hpp"
#include "ilme/media/video_source.hpp"
#include "ilme/model/clip_csv.hpp"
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

// The size of an MP4's top-level box (`moov`: the file's sample tables), bytes; 0 without one.
std::uint64_t mp4BoxBytes(const fs::path& file, const std::string& type) {
  std::ifstream in(file, std::ios::binary);
  const std::uint64_t file_bytes = fs::file_size(file);
  std::uint64_t at = 0;
  while (at + 8 <= file_bytes) {
    unsigned char head[16];
    in.seekg(static_cast<std::streamoff>(at));
    if (!in.read(reinterpret_cast<char*>(head), 8)) break;
    std::uint64_t size = 0;
    for (int i = 0; i < 4; ++i) size = size << 8 | head[i];
    if (size == 1 && in.read(reinterpret_cast<char*>(head + 8), 8)) {
      size = 0;
      for (int i = 8; i < 16; ++i) size = size << 8 | head[i];
    }
    if (size == 0) size = file_bytes - at;
    if (std::string(reinterpret_cast<char*>(head + 4), 4) == type) return size;
    if (size < 8) break;
    at += size;
  }
  return 0;
}

// The samples (packets) of each stream an MP4's header lists, e.g. "216000 video, 168750 audio".
std::string mp4Samples(const fs::path& file) {
  const std::string command =
      "ffprobe -v error -show_entries stream=codec_type,nb_frames -of "
      "csv=p=0 " +
      quoted(file);
  std::string text;
  if (std::FILE* pipe = ::popen(command.c_str(), "r")) {
    char line[256];
    while (std::fgets(line, sizeof line, pipe)) {
      std::string l(line);
      while (!l.empty() && (l.back() == '\n' || l.back() == '\r')) l.pop_back();
      const auto comma = l.find(',');
      if (comma == std::string::npos) continue;
      if (!text.empty()) text += ", ";
      text += l.substr(comma + 1) + " " + l.substr(0, comma);
    }
    ::pclose(pipe);
  }
  return text;
}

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

// The segment's detections, once, by `ilme detect`.
fs::path segmentDetections(const fs::path& dir, const fs::path& ilme) {
  const fs::path csv = dir / "segment" / "detections.csv";
  if (!fs::exists(csv)) {
    const std::string command = "nice " + quoted(ilme) + " detect " +
                                quoted(dir / "segment" / "capture.mp4") + " -o " + quoted(csv) +
                                " >/dev/null";
    if (shell(command) != 0) throw std::runtime_error("ilme detect failed: " + command);
  }
  return csv;
}

// The segment's detections repeated for `minutes`, as the stream-copied video repeats its frames:
// frame k * 600 + i has the segment's candidates of frame i, at the long video's own time of that
// frame (each copy of the segment starts a few ms later than k * 10 s, after the sound's longer
// end; the studio re-tracks a correction from the video and checks that the times agree).
fs::path makeLongDetections(const fs::path& dir, const fs::path& ilme, int minutes) {
  const fs::path csv = dir / (std::to_string(minutes) + "min-detections.csv");
  if (fs::exists(csv)) return csv;
  const std::vector<ilme::markers::FrameCandidates> segment =
      ilme::markers::readDetectionsCsv(segmentDetections(dir, ilme));
  ilme::media::VideoSource video(dir / (std::to_string(minutes) + "min.mp4"));
  const std::vector<std::int64_t>& times = video.frameTimesMs();
  const auto frames = static_cast<std::int64_t>(segment.size());
  ilme::markers::DetectionsCsvWriter writer(csv);
  for (std::int64_t f = 0; f < static_cast<std::int64_t>(times.size()); ++f) {
    ilme::markers::FrameCandidates frame = segment[static_cast<std::size_t>(f % frames)];
    frame.frame = f;
    frame.time_ms = times[static_cast<std::size_t>(f)];
    writer.write(frame);
  }
  writer.commit();
  return csv;
}

// This process's resident memory now and at its peak (MB), from /proc/self/status.
std::pair<double, double> rssMb() {
  std::ifstream in("/proc/self/status");
  std::string key;
  double rss = 0.0, peak = 0.0;
  while (in >> key) {
    double kb = 0.0;
    if (key == "VmRSS:" && in >> kb) rss = kb / 1024.0;
    if (key == "VmHWM:" && in >> kb) peak = kb / 1024.0;
  }
  return {rss, peak};
}

// Child mode: open the project in a StudioDocument and scrub it; with `panes`, then compute what
// the Filter, Map and Preview panes ask for (smoothed tracks, face, bones, the animation and the
// review list), make three corrections in the middle of the take (re-tracked from the video, as
// after a reopen) and undo and redo them; with a detections CSV, keep its candidates as a Track
// pass in the studio does (so a drag re-tracks from memory).
int studioScrub(const fs::path& project, bool panes, const fs::path& detections) {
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
  std::string stages;
  // Resident memory keeps what transient copies used (the heap is not given back); the live heap
  // (mallinfo2: bytes in use) is what the document holds after the stage.
  auto stage = [&](const char* what) {
    const auto [rss, peak] = rssMb();
    const struct mallinfo2 heap = ::mallinfo2();
    char text[128];
    std::snprintf(text, sizeof text, "; %s: live heap %.0f MB, RSS %.0f (peak %.0f) MB", what,
                  (heap.uordblks + heap.hblkhd) / 1048576.0, rss, peak);
    stages += text;
  };
  stage("opened");
  bool ok = decoded == 60;
  if (panes && document.hasTracks()) {
    ok = ok && !document.smoothedTracks().empty() && !document.face().empty() &&
         !document.bones().empty() && document.animation() != nullptr;
    (void)document.suspects();
    stage("panes");
    const auto ids = ilme::trackMarkers(document.tracks().channels());
    const std::size_t middle = document.tracks().size() / 2;
    for (std::size_t k = 0; k < 3; ++k) {
      const std::size_t f = middle + k * 600;
      const std::size_t m = 5 + k;
      const ilme::Frame& frame = document.tracks()[f];
      document.correct({{static_cast<std::int64_t>(f), ids[m], false, frame.values[m * 3] + 3.0,
                         frame.values[m * 3 + 1]}});
      (void)document.bones();
    }
    for (int k = 0; k < 3; ++k) document.undoStack()->undo();
    for (int k = 0; k < 3; ++k) document.undoStack()->redo();
    ok = ok && document.corrections().size() == 3 && !document.bones().empty();
    stage("3 corrections, undone, redone");
  }
  if (!detections.empty()) {
    document.keepCandidates(ilme::markers::readDetectionsCsv(detections));
    ok = ok && document.keptCandidates() != nullptr;
    stage("candidates kept");
  }
  std::printf("frames %zu, duration %.1f s, opened in %.2f s, 60 seeks in %.2f s, %lld decoded%s\n",
              times.size(), duration / 1000.0, open_s, scrub_s, static_cast<long long>(decoded),
              stages.c_str());
  return ok ? 0 : 1;
}

std::string lastLine(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

// A folder where the studio finds a processed take's tracks (tracks.csv beside the calibration).
fs::path makeProcessedStudioProject(const fs::path& dir, int minutes) {
  const std::string name = std::to_string(minutes) + "min";
  const fs::path folder = dir / ("studio-" + name);
  fs::create_directories(folder);
  fs::copy_file(dir / "calibration.json", folder / "calibration.json",
                fs::copy_options::overwrite_existing);
  fs::copy_file(dir / ("out-detections-" + name) / "tracks.csv", folder / "tracks.csv",
                fs::copy_options::overwrite_existing);
  const fs::path video = folder / (name + ".mp4");
  if (!fs::exists(video)) fs::create_symlink(dir / (name + ".mp4"), video);
  const fs::path project = folder / (name + ".json");
  std::ofstream(project) << "{\"format\": \"ilme-project\", \"version\": 1, \"name\": \"" << name
                         << "\", \"sources\": {\"video\": \"" << video.filename().string()
                         << "\"}, \"calibration\": \"calibration.json\"}\n";
  return project;
}

struct Row {
  std::string what;
  int long_minutes = 0;
  ChildRun one, longer;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 3 && std::string(argv[1]) == "--studio-scrub") {
    bool panes = false;
    fs::path detections;
    for (int i = 3; i < argc; ++i) {
      if (std::string(argv[i]) == "--panes") panes = true;
      if (std::string(argv[i]) == "--candidates" && i + 1 < argc) detections = argv[++i];
    }
    return studioScrub(argv[2], panes, detections);
  }
  fs::path dir = "/tmp/ilme-long-take";
  int minutes = 60;
  int decode_minutes = 3;
  fs::path ilme_override;  // another build's ilme (the figures before a change)
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--minutes" && i + 1 < argc) {
      minutes = std::atoi(argv[++i]);
    } else if (a == "--decode-minutes" && i + 1 < argc) {
      decode_minutes = std::atoi(argv[++i]);
    } else if (a == "--ilme" && i + 1 < argc) {
      ilme_override = argv[++i];
    } else {
      dir = a;
    }
  }
  fs::create_directories(dir);
  const fs::path ilme =
      ilme_override.empty() ? selfDir().parent_path() / "ilme" : fs::absolute(ilme_override);
  const fs::path self = fs::read_symlink("/proc/self/exe");
  makeSegment(dir);
  std::vector<Row> rows;
  bool ok = true;
  auto report = [&](const std::string& what, int m, const ChildRun& run, const fs::path& log) {
    std::printf("%-28s %3d min: exit %d in %4.0f s, peak RSS %6.1f MB: %s\n", what.c_str(), m,
                run.exit_code, run.seconds, run.peak_rss_mb, lastLine(log).c_str());
    ok = ok && run.exit_code == 0;
  };

  // The files' own index (the moov box) and FFmpeg's MP4 demuxer alone opening them: what any
  // program that reads the file needs, proportional to its samples.
  {
    Row row{"ffprobe -show_format (demuxer)", minutes, {}, {}};
    for (int k = 0; k < 2; ++k) {
      const int m = k == 0 ? 1 : minutes;
      makeLong(dir, m);
      const fs::path video = dir / (std::to_string(m) + "min.mp4");
      std::printf("%dmin.mp4: %.0f MB, moov box %.2f MB, samples: %s\n", m,
                  fs::file_size(video) / 1048576.0, mp4BoxBytes(video, "moov") / 1048576.0,
                  mp4Samples(video).c_str());
      const fs::path log = dir / ("ffprobe-" + std::to_string(m) + "min.log");
      ChildRun& run = k == 0 ? row.one : row.longer;
      run = runChild({"/usr/bin/ffprobe", "-v", "error", "-show_format", video.string()}, log);
      report(row.what, m, run, log);
    }
    rows.push_back(row);
  }
  // ilme process from detections: 1 and M minutes.
  {
    Row row{"ilme process --detections", minutes, {}, {}};
    for (int k = 0; k < 2; ++k) {
      const int m = k == 0 ? 1 : minutes;
      const std::string name = std::to_string(m) + "min";
      const fs::path project = makeLong(dir, m);
      const fs::path detections = makeLongDetections(dir, ilme, m);
      const fs::path log = dir / ("process-detections-" + name + ".log");
      ChildRun& run = k == 0 ? row.one : row.longer;
      run = runChild({ilme.string(), "process", project.string(), "--detections",
                      detections.string(), "-o", (dir / ("out-detections-" + name)).string()},
                     log);
      report(row.what, m, run, log);
    }
    rows.push_back(row);
  }
  // ilme process decoding every frame: 1 and D minutes.
  if (decode_minutes > 1) {
    Row row{"ilme process (decoding)", decode_minutes, {}, {}};
    for (int k = 0; k < 2; ++k) {
      const int m = k == 0 ? 1 : decode_minutes;
      const std::string name = std::to_string(m) + "min";
      const fs::path project = makeLong(dir, m);
      const fs::path log = dir / ("process-" + name + ".log");
      ChildRun& run = k == 0 ? row.one : row.longer;
      run = runChild(
          {ilme.string(), "process", project.string(), "-o", (dir / ("out-" + name)).string()},
          log);
      report(row.what, m, run, log);
    }
    rows.push_back(row);
  }
  // The studio: open and scrub 1 and M minutes, before and after processing; then with what the
  // panes compute and three corrections; then, instead, with a Track pass's candidates kept.
  const char* studio_rows[] = {"studio: open + 60 seeks", "studio, processed: open + seeks",
                               "studio, processed + panes, 3 fixes",
                               "studio, processed + candidates kept"};
  for (int kind = 0; kind < 4; ++kind) {
    Row row{studio_rows[kind], minutes, {}, {}};
    for (int k = 0; k < 2; ++k) {
      const int m = k == 0 ? 1 : minutes;
      const fs::path project = kind > 0 ? makeProcessedStudioProject(dir, m) : makeLong(dir, m);
      const fs::path log =
          dir / ("studio-" + std::to_string(kind) + "-" + std::to_string(m) + ".log");
      std::vector<std::string> args{self.string(), "--studio-scrub", project.string()};
      if (kind == 2) args.push_back("--panes");
      if (kind == 3) {
        args.push_back("--candidates");
        args.push_back(makeLongDetections(dir, ilme, m).string());
      }
      ChildRun& run = k == 0 ? row.one : row.longer;
      run = runChild(args, log);
      report(row.what, m, run, log);
    }
    rows.push_back(row);
  }

  // Bytes per frame: what each further frame of the longer take adds to the peak (60 fps).
  std::printf(
      "\n| run | 1 min peak RSS | longer take | its peak RSS | ratio (goal <= 1.10) | bytes per "
      "added frame |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (const Row& row : rows) {
    const double added_frames = (row.long_minutes - 1) * 3600.0;
    std::printf("| %s | %.1f MB | %d min | %.1f MB | %.2f | %.0f |\n", row.what.c_str(),
                row.one.peak_rss_mb, row.long_minutes, row.longer.peak_rss_mb,
                row.longer.peak_rss_mb / row.one.peak_rss_mb,
                added_frames > 0
                    ? (row.longer.peak_rss_mb - row.one.peak_rss_mb) * 1048576.0 / added_frames
                    : 0.0);
  }
  return ok ? 0 : 1;
}
