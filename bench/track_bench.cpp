// Tracking reliability on synthetic captures (issue 4, bench/README.md "Tracking reliability").
//
// For each seed: render a synthetic capture (teeth, lower-lip tucks, glints, helmet wobble) with
// `ilme synth`'s generator, detect it once into a detections CSV (both cached under
// /tmp/ilme-track-bench/ so later runs skip them), calibrate on the capture's three calibration
// frames, track from the detections with the optimal method and with the thesis method, and score
// against the truth (truth/markers.csv):
//   identifications  frames a marker is reported `found`
//   wrong            found farther than 3 px from that marker's truth (or found while hidden)
//   RMS              position error over the found frames that are right, px
//   lost             share of frames where the marker is truly visible but reported `lost`
// Speed: tracking alone (detections in memory) and reading the detections CSV + tracking, fps.
//
// Usage: track_bench [--seeds N] [--seed FIRST] [--duration S] [--fresh] [--stress]
//                    [--hazards normal|hard] [--corrections] [--misses] [--tune NAME=VALUE]
//                    [--one-direction]
//   defaults 3 seeds from seed 1 (--seed 4 --seeds 3: seeds 4, 5, 6), 100 s = 3000 frames each;
//   --stress renders poorer conditions (3x wobble, twice the noise, brighter skin, uneven light);
//   --hazards renders footage the tracker was not tuned to (issue 11: teeth rows, tucks behind the
//   teeth, rectangular tape, glints, placement off the template; synth::applyHazardPreset). A
//   capture whose automatic calibration fails is reported and skipped.
#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "capture_truth.hpp"
#include "ilme/markers/calibrate_video.hpp"
#include "ilme/markers/detect_video.hpp"
#include "ilme/markers/detections_csv.hpp"
#include "ilme/markers/gap_fill.hpp"
#include "ilme/markers/tracker.hpp"
#include "ilme/model/clip_csv.hpp"
#include "ilme/synth/capture.hpp"
#include "track_bench_corrections.hpp"

namespace fs = std::filesystem;
using namespace ilme;
using namespace ilme::markers;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Score {
  std::int64_t identifications = 0, wrong = 0, wrong_hidden = 0, visible = 0, lost_visible = 0;
  double sum_sq = 0.0;
  std::int64_t right = 0;
  double sum_dx = 0.0, sum_dy = 0.0;
  void add(const Score& o) {
    identifications += o.identifications;
    wrong += o.wrong;
    wrong_hidden += o.wrong_hidden;
    visible += o.visible;
    lost_visible += o.lost_visible;
    sum_sq += o.sum_sq;
    right += o.right;
    sum_dx += o.sum_dx;
    sum_dy += o.sum_dy;
  }
};

// Truly visible: the truth shows the marker and its centre lies inside the image (the
// generator's truth keeps a marker carried past the image's edge as shown).
bool trulyVisible(const Frame& g, std::size_t c, double width, double height) {
  return g.states[c] == ValueState::observed && g.values[c] >= 0.0 && g.values[c] < width &&
         g.values[c + 1] >= 0.0 && g.values[c + 1] < height;
}

std::vector<Score> score(const Clip& tracks, const Clip& truth, std::size_t markers, double width,
                         double height) {
  std::vector<Score> out(markers);
  const std::size_t frames = std::min(tracks.size(), truth.size());
  for (std::size_t f = 0; f < frames; ++f) {
    const Frame& t = tracks[f];
    const Frame& g = truth[f];
    for (std::size_t m = 0; m < markers; ++m) {
      const std::size_t c = m * 3;
      Score& s = out[m];
      const bool visible = trulyVisible(g, c, width, height);
      if (visible) ++s.visible;
      if (t.states[c] == ValueState::observed) {
        ++s.identifications;
        const double dx = t.values[c] - g.values[c], dy = t.values[c + 1] - g.values[c + 1];
        const double d = std::hypot(dx, dy);
        if (!visible) {
          ++s.wrong;
          ++s.wrong_hidden;
        } else if (d > 3.0) {
          ++s.wrong;
        } else {
          s.sum_sq += d * d;
          s.sum_dx += dx;
          s.sum_dy += dy;
          ++s.right;
        }
      } else if (visible) {
        ++s.lost_visible;
      }
    }
  }
  return out;
}

// --misses: each marker's runs of wrong frames and of frames lost while truly visible, one line
// per run (first frame, length, largest error, mean confidence), to study what goes wrong.
void printMisses(int seed, const Clip& tracks, const Clip& truth,
                 const std::vector<std::string>& ids, double width, double height) {
  const std::size_t frames = std::min(tracks.size(), truth.size());
  for (std::size_t m = 0; m < ids.size(); ++m) {
    const std::size_t c = m * 3;
    int kind = 0;  // 0 right/lost-hidden, 1 wrong, 2 lost while visible
    std::size_t start = 0;
    double worst = 0.0, confidence = 0.0;
    for (std::size_t f = 0; f <= frames; ++f) {
      int k = 0;
      double d = 0.0;
      if (f < frames) {
        const Frame& t = tracks[f];
        const Frame& g = truth[f];
        const bool visible = trulyVisible(g, c, width, height);
        if (t.states[c] == ValueState::observed) {
          d = visible ? std::hypot(t.values[c] - g.values[c], t.values[c + 1] - g.values[c + 1])
                      : 1e9;
          k = d > 3.0 ? 1 : 0;
        } else if (visible) {
          k = 2;
        }
      }
      if (k != kind) {
        if (kind != 0) {
          std::printf("miss seed %d %s %s frames %zu..%zu (%zu) worst %.1f px conf %.2f\n", seed,
                      ids[m].c_str(), kind == 1 ? "WRONG" : "lost", start, f - 1, f - start,
                      worst >= 1e9 ? -1.0 : worst, confidence / double(f - start));
        }
        kind = k;
        start = f;
        worst = 0.0;
        confidence = 0.0;
      }
      if (k != 0) {
        worst = std::max(worst, d);
        const Frame& t = tracks[f];
        if (m < t.confidence.size()) confidence += t.confidence[m];
      }
    }
  }
}

std::string pct(std::int64_t part, std::int64_t whole) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f %%", whole ? 100.0 * double(part) / double(whole) : 0.0);
  return b;
}

void printTable(const char* title, const std::vector<std::string>& ids,
                const std::vector<Score>& per_marker) {
  std::printf("\n%s\n\n", title);
  std::printf("| marker | identifications | wrong | wrong %% | RMS px | lost / visible |\n");
  std::printf("|---|---:|---:|---:|---:|---:|\n");
  Score total;
  for (std::size_t m = 0; m < ids.size(); ++m) {
    const Score& s = per_marker[m];
    total.add(s);
    std::printf("| %s | %lld | %lld | %s | %.3f | %s |\n", ids[m].c_str(),
                static_cast<long long>(s.identifications), static_cast<long long>(s.wrong),
                pct(s.wrong, s.identifications).c_str(),
                s.right ? std::sqrt(s.sum_sq / double(s.right)) : 0.0,
                pct(s.lost_visible, s.visible).c_str());
  }
  std::printf("| **all** | %lld | %lld | %s | %.3f | %s |\n",
              static_cast<long long>(total.identifications), static_cast<long long>(total.wrong),
              pct(total.wrong, total.identifications).c_str(),
              total.right ? std::sqrt(total.sum_sq / double(total.right)) : 0.0,
              pct(total.lost_visible, total.visible).c_str());
  std::printf(
      "(found while truly hidden: %lld; mean error of right finds dx %+.3f px, dy %+.3f px)\n",
      static_cast<long long>(total.wrong_hidden),
      total.right ? total.sum_dx / double(total.right) : 0.0,
      total.right ? total.sum_dy / double(total.right) : 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 3;
  int first_seed = 1;  // --seed: the first seed, for captures other than the default ones
  double duration_s = 100.0;
  bool fresh = false;
  bool stress = false;
  bool corrections = false;  // --corrections: one correction per wrong run, then re-tracked
  bool misses = false;       // --misses: list each marker's runs of wrong and lost frames
  TrackerOptions tuned;      // --tune NAME=VALUE, --one-direction
  synth::Hazards hazards = synth::Hazards::none;
  std::string hazards_word = "none";
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  for (int i = 1; i < argc; ++i) {
    if ((!std::strcmp(argv[i], "--seeds") || !std::strcmp(argv[i], "--seed")) && i + 1 < argc) {
      // A count or a first seed: a whole number, at least 1 (a typo must not score seed 0).
      const char* flag = argv[i];
      char* end = nullptr;
      const long value = std::strtol(argv[++i], &end, 10);
      if (end == argv[i] || *end != '\0' || value < 1 || value > 1000000) {
        std::fprintf(stderr, "track_bench: %s %s: give a whole number from 1 (e.g. %s 4)\n", flag,
                     argv[i], flag);
        return 2;
      }
      (!std::strcmp(flag, "--seeds") ? seeds : first_seed) = static_cast<int>(value);
    } else if (!std::strcmp(argv[i], "--duration") && i + 1 < argc)
      duration_s = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--fresh"))
      fresh = true;
    else if (!std::strcmp(argv[i], "--stress"))
      stress = true;
    else if (!std::strcmp(argv[i], "--corrections"))
      corrections = true;
    else if (!std::strcmp(argv[i], "--misses"))
      misses = true;
    else if (!std::strcmp(argv[i], "--tune") && i + 1 < argc && std::strchr(argv[i + 1], '=')) {
      // --tune NAME=VALUE: one of the tracker's tunables (as ilme track --tune), for experiments.
      const std::string text = argv[++i];
      const std::size_t eq = text.find('=');
      const Status set = tuned.set(text.substr(0, eq), std::atof(text.c_str() + eq + 1));
      if (!set || !tuned.validate()) {
        std::fprintf(stderr, "track_bench: --tune %s: %s\n", text.c_str(),
                     (!set ? set : tuned.validate()).message().c_str());
        return 2;
      }
    } else if (!std::strcmp(argv[i], "--one-direction"))
      tuned.both_directions = false;
    else if (!std::strcmp(argv[i], "--hazards") && i + 1 < argc &&
             synth::hazardsFromString(argv[i + 1])) {
      hazards_word = argv[++i];
      hazards = *synth::hazardsFromString(hazards_word);
    } else {
      std::fprintf(
          stderr,
          "usage: track_bench [--seeds N] [--seed FIRST] [--duration S] [--fresh] [--stress] "
          "[--hazards none|normal|hard] [--corrections] [--misses] [--tune NAME=VALUE] "
          "[--one-direction]\n");
      return 2;
    }
  }
  try {
    const fs::path root = fs::temp_directory_path() / "ilme-track-bench";
    std::vector<std::string> ids;
    std::vector<Score> optimal_total, thesis_total;
    double track_seconds = 0.0, read_track_seconds = 0.0;
    std::int64_t tracked_frames = 0;
    TrackSummary last_summary;
    bench::CorrectionRun corrected_total;
    double retrack_10s_seconds = -1.0, retrack_10s_cached_seconds = -1.0;
    int calibration_failures = 0;
    for (int seed = first_seed; seed < first_seed + seeds; ++seed) {
      char name[64];
      // The names carry the generator's and the detector's revisions, so a cache made by an
      // older build is not scored as if this one had made it ("-v2": hazards vignetting before
      // the clip; "d2": saturated-core centre only on a plateau it is pulled off; "d3": that
      // plateau judged against the region's bright part, not against teeth merged into it).
      std::snprintf(name, sizeof name, "seed%d-%gs%s%s%s%s", seed, duration_s,
                    stress ? "-stress" : "", hazards == synth::Hazards::none ? "" : "-hazards-",
                    hazards == synth::Hazards::none ? "" : hazards_word.c_str(),
                    hazards == synth::Hazards::none ? "" : "-v2");
      const fs::path dir = root / name;
      const fs::path video = dir / "capture.mp4";
      const fs::path detections = dir / "detections-d3.csv";
      if (fresh || !fs::exists(dir / "truth" / "markers.csv") || !fs::exists(video)) {
        synth::CaptureOptions capture;
        capture.seed = static_cast<std::uint64_t>(seed);
        capture.duration_s = duration_s;
        capture.audio = false;
        capture.sensors = false;
        if (stress) {
          // Poor conditions: 3x the helmet wobble, twice the sensor noise, brighter skin under
          // uneven light (markers stand out less, teeth and skin glints more).
          capture.face.wobble_px = 7.5;
          capture.face.wobble_deg = 4.0;
          capture.face.noise_luma = 4.0;
          capture.face.face_luma = 95.0;
          capture.face.lighting_gradient = 0.6;
        }
        synth::applyHazardPreset(capture, hazards);
        const double t0 = now();
        const auto summary = synth::generateCapture(capture, dir);
        std::printf("seed %d: generated %s in %.1f s\n", seed, summary.brief().c_str(), now() - t0);
        fs::remove(detections);
      }
      if (!fs::exists(detections)) {
        const double t0 = now();
        DetectVideoOptions detect;
        const auto summary = detectVideoToCsv(video, detections, detect);
        std::printf("seed %d: detected %s in %.1f s\n", seed, summary.brief().c_str(), now() - t0);
      }
      CalibrateVideoOptions cal;
      cal.layout = defaultMarkerLayout();
      cal.times_ms = bench::calibrationTimes(dir / "truth" / "capture.json");
      Calibration calibration;
      try {
        calibration = calibrateVideo(video, cal);
      } catch (const InputError& e) {
        ++calibration_failures;
        std::printf("seed %d: automatic calibration FAILED: %s\n", seed, e.what());
        continue;
      }
      const Clip truth = readTracksCsv(dir / "truth" / "markers.csv");
      ids = calibration.layout.ids();

      double t0 = now();
      const std::vector<FrameCandidates> frames = readDetectionsCsv(detections);
      const double read_s = now() - t0;
      t0 = now();
      TrackSummary summary;
      const Clip tracks = trackFrames(calibration, frames, tuned, Progress{}, &summary);
      const double track_s = now() - t0;
      track_seconds += track_s;
      read_track_seconds += read_s + track_s;
      tracked_frames += static_cast<std::int64_t>(frames.size());
      last_summary = summary;
      std::printf("seed %d: %s\n", seed, summary.brief().c_str());
      if (tracks.size() != truth.size()) {
        std::printf("seed %d: WARNING %zu tracked frames, %zu truth frames\n", seed, tracks.size(),
                    truth.size());
      }
      const double width = calibration.video_width, height = calibration.video_height;
      if (misses) printMisses(seed, tracks, truth, ids, width, height);
      if (corrections) {
        const bench::CorrectionRun run =
            bench::correctWrongRuns(tracks, truth, calibration, frames);
        std::printf(
            "seed %d: %lld corrections (one per wrong run): wrong %lld -> %lld of %lld -> "
            "%lld found, %lld of them exact, re-tracked in %.3f s\n",
            seed, static_cast<long long>(run.corrections), static_cast<long long>(run.wrong_before),
            static_cast<long long>(run.wrong_after), static_cast<long long>(run.found_before),
            static_cast<long long>(run.found_after), static_cast<long long>(run.exact),
            run.seconds);
        corrected_total.corrections += run.corrections;
        corrected_total.wrong_before += run.wrong_before;
        corrected_total.wrong_after += run.wrong_after;
        corrected_total.found_before += run.found_before;
        corrected_total.found_after += run.found_after;
        corrected_total.exact += run.exact;
        corrected_total.seconds += run.seconds;
        if (retrack_10s_seconds < 0 && tracks.size() >= 300) {
          CandidateList cached(frames);
          retrack_10s_cached_seconds = bench::timeRetrack(cached, tracks, calibration, 300);
          // The video opened (its frame times listed) before the clock starts, as in the studio.
          const std::unique_ptr<CandidateSource> decoded = videoCandidates(video, calibration);
          retrack_10s_seconds = bench::timeRetrack(*decoded, tracks, calibration, 300);
        }
      }
      TrackerOptions thesis;
      thesis.method = AssignmentMethod::thesis;
      TrackSummary thesis_summary;
      const Clip thesis_tracks =
          trackFrames(calibration, frames, thesis, Progress{}, &thesis_summary);

      const auto s = score(tracks, truth, ids.size(), width, height);
      const auto st = score(thesis_tracks, truth, ids.size(), width, height);
      if (optimal_total.empty()) {
        optimal_total.resize(ids.size());
        thesis_total.resize(ids.size());
      }
      for (std::size_t m = 0; m < ids.size(); ++m) {
        optimal_total[m].add(s[m]);
        thesis_total[m].add(st[m]);
      }
      Score all;
      for (const auto& x : s) all.add(x);
      std::printf("seed %d: optimal wrong %s, lost %s of visible; ", seed,
                  pct(all.wrong, all.identifications).c_str(),
                  pct(all.lost_visible, all.visible).c_str());
      Score allt;
      for (const auto& x : st) allt.add(x);
      std::printf("thesis wrong %s, lost %s\n", pct(allt.wrong, allt.identifications).c_str(),
                  pct(allt.lost_visible, allt.visible).c_str());
      // One row of the goal table per seed (optimal method).
      const auto at = [&](const char* id) {
        for (std::size_t m = 0; m < ids.size(); ++m) {
          if (ids[m] == id) return s[m];
        }
        return Score{};
      };
      const Score lip = at("lip_lower"), chin = at("chin");
      std::printf(
          "| seed %d | %s | %s | %s | %s (lower lip %s) | %.3f |\n", seed,
          pct(all.wrong, all.identifications).c_str(), pct(lip.wrong, lip.identifications).c_str(),
          pct(chin.wrong, chin.identifications).c_str(), pct(all.lost_visible, all.visible).c_str(),
          pct(lip.lost_visible, lip.visible).c_str(),
          all.right ? std::sqrt(all.sum_sq / double(all.right)) : 0.0);
    }
    char title[224];
    std::snprintf(title, sizeof title,
                  "Optimal method (default), %d seeds (from %d) x %g s 1280x720 @ 30 fps%s%s%s, "
                  "%lld frames (%d calibrations failed):",
                  seeds, first_seed, duration_s, stress ? " (stress: wobble, noise, light)" : "",
                  hazards == synth::Hazards::none ? "" : ", hazards ",
                  hazards == synth::Hazards::none ? "" : hazards_word.c_str(),
                  static_cast<long long>(tracked_frames), calibration_failures);
    printTable(title, ids, optimal_total);
    printTable("Thesis method (weight (3.2), greedy loop, re-identification), same frames:", ids,
               thesis_total);
    std::printf(
        "\ntracking alone: %.0f fps (%lld frames in %.3f s); reading the detections CSV + "
        "tracking: %.0f fps\n",
        double(tracked_frames) / track_seconds, static_cast<long long>(tracked_frames),
        track_seconds, double(tracked_frames) / read_track_seconds);
    std::printf("last seed's rejections: %s\n", last_summary.brief().c_str());
    if (corrections) {
      std::printf(
          "\ncorrections (one per wrong run, its first frame): %lld corrections; wrong %s -> %s "
          "of the found; %lld of %lld corrected frames exact; applyCorrections on cached "
          "detections %.3f s in all\n",
          static_cast<long long>(corrected_total.corrections),
          pct(corrected_total.wrong_before, corrected_total.found_before).c_str(),
          pct(corrected_total.wrong_after, corrected_total.found_after).c_str(),
          static_cast<long long>(corrected_total.exact),
          static_cast<long long>(corrected_total.corrections), corrected_total.seconds);
      std::printf(
          "re-track of a 10 s span (300 frames; goal <= 0.5 s): %.3f s on the detections "
          "in memory, %.3f s decoding and detecting the frames on demand\n",
          retrack_10s_cached_seconds, retrack_10s_seconds);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "track_bench: %s\n", e.what());
    return 1;
  }
}
