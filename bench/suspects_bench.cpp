// The review list against the truth (issue 14, "Finding the errors"): how many of the tracker's
// wrong runs the studio's suspects point at, and how many suspects point at nothing wrong.
//
// Renders a synthetic capture with hazards (`ilme synth --hazards normal`: teeth rows, tucks,
// rectangular tape, glints, placement off the template; seed 1, 20 s, cached under
// /tmp/ilme-suspects-bench/), calibrates on its truth's calibration frames and tracks it as the
// studio's Track does (windowed detection, candidates kept, gaps filled), then:
//   wrong run   consecutive frames where a marker is found more than 3 px from its truth (or
//               found while hidden), per marker
//   caught      a suspect span of that marker overlaps the run (any reason; and per reason)
//   idle        a suspect span (other than lost / filled) overlapping no wrong run of its marker
//
// Usage: suspects_bench [--hazards none|normal|hard] [--duration S] [--seed N] [--fresh]
#include <QCoreApplication>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "capture_truth.hpp"
#include "ilme/markers/calibrate_video.hpp"
#include "ilme/model/clip_csv.hpp"
#include "ilme/studio/suspects.hpp"
#include "ilme/synth/capture.hpp"

namespace fs = std::filesystem;
using namespace ilme;
using namespace ilme::markers;

namespace {

struct Run {
  std::size_t marker, first, last;
};

bool wrongAt(const Clip& tracks, const Clip& truth, std::size_t f, std::size_t m) {
  const std::size_t c = m * 3;
  if (tracks[f].states[c] != ValueState::observed) return false;
  if (truth[f].states[c] != ValueState::observed) return true;
  return std::hypot(tracks[f].values[c] - truth[f].values[c],
                    tracks[f].values[c + 1] - truth[f].values[c + 1]) > 3.0;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::string hazards_word = "normal";
  double duration_s = 20.0;
  int seed = 1;
  bool fresh = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--hazards") && i + 1 < argc) {
      hazards_word = argv[++i];
    } else if (!std::strcmp(argv[i], "--duration") && i + 1 < argc) {
      duration_s = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc) {
      seed = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--fresh")) {
      fresh = true;
    } else {
      std::fprintf(stderr,
                   "usage: suspects_bench [--hazards none|normal|hard] [--duration S] [--seed N] "
                   "[--fresh]\n");
      return 2;
    }
  }
  const std::optional<synth::Hazards> hazards = synth::hazardsFromString(hazards_word);
  if (!hazards) {
    std::fprintf(stderr, "suspects_bench: unknown hazards '%s'\n", hazards_word.c_str());
    return 2;
  }
  int app_argc = 1;
  char app_name[] = "suspects_bench";
  char* app_argv[] = {app_name, nullptr};
  QCoreApplication app(app_argc, app_argv);  // describeSuspect's translations

  char name[96];
  std::snprintf(name, sizeof name, "seed%d-%gs-%s", seed, duration_s, hazards_word.c_str());
  const fs::path dir = fs::temp_directory_path() / "ilme-suspects-bench" / name;
  const fs::path video = dir / "capture.mp4";
  if (fresh || !fs::exists(video) || !fs::exists(dir / "truth" / "markers.csv")) {
    synth::CaptureOptions capture;
    capture.seed = static_cast<std::uint64_t>(seed);
    capture.duration_s = duration_s;
    capture.audio = false;
    capture.sensors = false;
    synth::applyHazardPreset(capture, *hazards);
    const auto summary = synth::generateCapture(capture, dir);
    std::printf("generated %s\n", summary.brief().c_str());
  }
  CalibrateVideoOptions cal;
  cal.layout = defaultMarkerLayout();
  cal.times_ms = bench::calibrationTimes(dir / "truth" / "capture.json");
  Calibration calibration;
  try {
    calibration = calibrateVideo(video, cal);
  } catch (const InputError& e) {
    std::printf("automatic calibration FAILED: %s\n", e.what());
    return 1;
  }
  TrackVideoOptions options;
  options.keep_candidates = true;
  const TrackVideoResult tracked = trackVideo(video, calibration, options);
  const Clip truth = readTracksCsv(dir / "truth" / "markers.csv");
  const Clip& tracks = tracked.tracks;
  const std::size_t frames = std::min(tracks.size(), truth.size());
  const std::vector<std::string> ids = calibration.layout.ids();
  std::printf("%s, %zu frames: %s\n", name, frames, tracked.summary.brief().c_str());

  std::vector<Run> runs;
  for (std::size_t m = 0; m < ids.size(); ++m) {
    for (std::size_t f = 0; f < frames; ++f) {
      if (!wrongAt(tracks, truth, f, m)) continue;
      std::size_t last = f;
      while (last + 1 < frames && wrongAt(tracks, truth, last + 1, m)) ++last;
      runs.push_back({m, f, last});
      f = last;
    }
  }
  // Each wrong run: its marker, frames, error, the tracker's confidence, and the blob nearest
  // the truth on its first frame (whether the right blob was there to take).
  std::printf(
      "| marker | frames | error px (first frame) | confidence | nearest blob to the truth "
      "px | its area / taken's |\n|---|---|---:|---:|---:|---:|\n");
  for (const Run& r : runs) {
    const Frame& t = tracks[r.first];
    const Frame& g = truth[r.first];
    const std::size_t c = r.marker * 3;
    const bool hidden = g.states[c] != ValueState::observed;
    const double error =
        hidden ? -1.0 : std::hypot(t.values[c] - g.values[c], t.values[c + 1] - g.values[c + 1]);
    double nearest = 1e9, ratio = 0.0, taken_area = t.values[c + 2];
    for (const Candidate& k : tracked.candidates[r.first].candidates) {
      const double d = std::hypot(k.x - g.values[c], k.y - g.values[c + 1]);
      if (d < nearest) {
        nearest = d;
        ratio = taken_area > 0 ? k.area_px2 / taken_area : 0.0;
      }
    }
    std::printf("| %s | %zu-%zu | %s | %.2f | %s | %.2f |\n", ids[r.marker].c_str(), r.first,
                r.last, hidden ? "hidden" : std::to_string(error).c_str(),
                r.marker < t.confidence.size() ? t.confidence[r.marker] : -1.0f,
                hidden ? "-" : std::to_string(nearest).c_str(), ratio);
  }
  const std::vector<studio::SuspectSpan> suspects =
      studio::findSuspects(tracks, &calibration, {}, &tracked.candidates);
  auto overlaps = [](const studio::SuspectSpan& s, const Run& r) {
    return s.marker == r.marker && s.first_frame <= r.last && s.last_frame >= r.first;
  };
  const studio::SuspectReason reasons[] = {studio::SuspectReason::lost,
                                           studio::SuspectReason::filled,
                                           studio::SuspectReason::jump,
                                           studio::SuspectReason::neighbours,
                                           studio::SuspectReason::low_confidence,
                                           studio::SuspectReason::close_second,
                                           studio::SuspectReason::swap};
  std::size_t caught = 0;
  std::map<int, std::size_t> caught_by;
  for (const Run& r : runs) {
    bool any = false;
    for (studio::SuspectReason reason : reasons) {
      bool by = false;
      for (const auto& s : suspects) by = by || (s.reason == reason && overlaps(s, r));
      if (by) ++caught_by[static_cast<int>(reason)];
      any = any || by;
    }
    if (any) ++caught;
  }
  std::printf(
      "wrong runs (found > 3 px from the truth, or while hidden): %zu; caught by a "
      "suspect of the same marker: %zu (%.1f %%)\n",
      runs.size(), caught, runs.empty() ? 0.0 : 100.0 * caught / runs.size());
  std::printf(
      "| reason | suspects | wrong runs caught | suspects on no wrong run "
      "|\n|---|---:|---:|---:|\n");
  for (studio::SuspectReason reason : reasons) {
    std::size_t count = 0, idle = 0;
    for (const auto& s : suspects) {
      if (s.reason != reason) continue;
      ++count;
      bool on_one = false;
      for (const Run& r : runs) on_one = on_one || overlaps(s, r);
      if (!on_one) ++idle;
    }
    std::printf("| %s | %zu | %zu | %zu |\n", studio::describeSuspect(reason).toStdString().c_str(),
                count, caught_by[static_cast<int>(reason)], idle);
  }
  std::printf("suspects in all: %zu\n", suspects.size());
  return 0;
}
