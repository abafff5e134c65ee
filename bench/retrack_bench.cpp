// Re-track speed after a correction (issue 14): the studio re-tracks a corrected marker at once,
// so a 10 s span at 720p should take at most 0.5 s.
//
// Renders a 14 s synthetic capture at 1280x720, 30 fps (seed 1, cached under
// /tmp/ilme-retrack-bench/), detects it once into a detections CSV, calibrates and tracks it,
// then corrects one marker (the lower lip) 6 px off its track on frame 30 and re-tracks it over
// 300 frames (10 s) with rejoining turned off, so the whole span is re-tracked:
//   from the detections in memory (the studio after it tracked the clip, CandidateList), and
//   from the video, decoding and detecting the span (videoCandidates, what the studio does on a
//   project tracked earlier).
// Also the usual case: the same correction with the default rejoin (1 px for 5 frames).
// Then the studio's own drag (StudioDocument::correct: re-track, gap filling, one undo step),
// after the studio's Track pass kept the candidates the tracker saw (keep_candidates), and
// without them (decoding the video around the correction). Both include writing the unsaved
// project's recovery (atomic, synced to disk), as every studio edit does.
//
// Usage: retrack_bench [--fresh]
#include <QCoreApplication>
#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "capture_truth.hpp"
#include "ilme/markers/calibrate_video.hpp"
#include "ilme/markers/corrections.hpp"
#include "ilme/markers/detect_video.hpp"
#include "ilme/markers/detections_csv.hpp"
#include "ilme/markers/tracker.hpp"
#include "ilme/model/clip_csv.hpp"
#include "ilme/studio/studio_document.hpp"
#include "ilme/synth/capture.hpp"

namespace fs = std::filesystem;
using namespace ilme;
using namespace ilme::markers;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

int main(int argc, char** argv) {
  const bool fresh = argc > 1 && !std::strcmp(argv[1], "--fresh");
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  const fs::path dir = fs::temp_directory_path() / "ilme-retrack-bench";
  const fs::path video = dir / "capture.mp4";
  const fs::path detections = dir / "detections.csv";
  if (fresh || !fs::exists(video) || !fs::exists(dir / "truth" / "capture.json")) {
    synth::CaptureOptions capture;
    capture.seed = 1;
    capture.duration_s = 14.0;
    capture.audio = false;
    capture.sensors = false;
    const double t0 = now();
    const auto summary = synth::generateCapture(capture, dir);
    std::printf("generated %s in %.1f s\n", summary.brief().c_str(), now() - t0);
    fs::remove(detections);
  }
  if (!fs::exists(detections)) detectVideoToCsv(video, detections, DetectVideoOptions{});
  CalibrateVideoOptions cal;
  cal.layout = defaultMarkerLayout();
  cal.times_ms = bench::calibrationTimes(dir / "truth" / "capture.json");
  const Calibration calibration = calibrateVideo(video, cal);
  const std::vector<FrameCandidates> frames = readDetectionsCsv(detections);
  const Clip tracks = trackFrames(calibration, frames, {}, Progress{}, nullptr);

  const std::string marker =
      calibration.layout.find("lip_lower") ? "lip_lower" : calibration.layout.ids()[0];
  const std::size_t m = calibration.layout.indexOf(marker);
  constexpr std::int64_t kFrame = 30;
  constexpr std::int64_t kSpan = 300;  // 10 s at 30 fps
  Corrections corrections;
  corrections.set({kFrame, marker, false, tracks[kFrame].values[m * 3] + 6.0,
                   tracks[kFrame].values[m * 3 + 1]});

  RetrackOptions whole;
  whole.rejoin_frames = 1000000;  // never rejoin: the whole span is re-tracked
  whole.max_span = kSpan;
  auto run = [&](const char* what, CandidateSource& source, const RetrackOptions& options) {
    Clip copy = tracks;
    const double t0 = now();
    const RetrackSummary summary =
        applyCorrections(copy, calibration, corrections, source, options);
    const double seconds = now() - t0;
    std::printf("%-58s %6.3f s  (%lld frames re-tracked; %s)\n", what, seconds,
                static_cast<long long>(summary.frames_retracked), summary.brief().c_str());
  };
  std::printf("re-track after one correction, 1280x720 @ 30 fps, marker %s, frame %lld:\n",
              marker.c_str(), static_cast<long long>(kFrame));
  CandidateList list(frames);
  run("10 s span, detections in memory (goal <= 0.5 s):", list, whole);
  auto decoded = videoCandidates(video, calibration);
  run("10 s span, decoding and detecting the video:", *decoded, whole);
  CandidateList list_again(frames);
  run("default rejoin (1 px for 5 frames), detections in memory:", list_again, RetrackOptions{});
  auto decoded_again = videoCandidates(video, calibration);
  run("default rejoin, decoding the video:", *decoded_again, RetrackOptions{});

  // The studio: Track keeps the candidates, then a drag corrects on the document.
  int app_argc = 1;
  char app_name[] = "retrack_bench";
  char* app_argv[] = {app_name, nullptr};
  QCoreApplication app(app_argc, app_argv);
  // The document writes a recovery of the unsaved project on every edit (as the studio does);
  // into the bench's folder, not the user's.
  qputenv("ILME_RECOVERY_DIR", QByteArray::fromStdString((dir / "recovery").string()));
  TrackVideoOptions keep;
  keep.keep_candidates = true;
  double t0 = now();
  TrackVideoResult tracked = trackVideo(video, calibration, keep);
  const double track_s = now() - t0;
  std::printf("studio Track pass keeping the candidates: %.2f s (%zu frames kept)\n", track_s,
              tracked.candidates.size());
  auto dragMs = [&](bool kept) {
    studio::StudioDocument document;
    document.newFromVideo(video);
    document.setCalibration(calibration);
    if (kept) document.keepCandidates(tracked.candidates);
    document.setTracks(tracked.tracks, tracked.summary);
    const Frame& at = document.tracks()[kFrame];
    const double start = now();
    document.correct({{kFrame, marker, false, at.values[m * 3] + 6.0, at.values[m * 3 + 1]}});
    return (now() - start) * 1000.0;
  };
  std::printf("%-58s %8.2f ms\n", "studio drag, detections kept:", dragMs(true));
  std::printf("%-58s %8.2f ms\n", "studio drag, decoding the video:", dragMs(false));
  return 0;
}
