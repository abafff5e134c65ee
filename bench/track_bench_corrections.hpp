// track_bench --corrections (issue 14): the animator's fixes, simulated. For each marker's run of
// wrong frames (found more than 3 px from the truth, or found while hidden) one correction on the
// run's first frame (the truth's position, or `hidden`), as an animator stepping through the
// review list would make; then applyCorrections re-tracks and the tracks are scored again. Also
// times a re-track over a 10 s span, on the clip's detections in memory (the studio keeps them from
// tracking) and with frames decoded and detected on demand (no detections kept).
#pragma once

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include "ilme/markers/corrections.hpp"
#include "ilme/model/clip.hpp"

namespace ilme::bench {

struct CorrectionRun {
  std::int64_t corrections = 0;
  std::int64_t wrong_before = 0;
  std::int64_t wrong_after = 0;
  std::int64_t found_before = 0;
  std::int64_t found_after = 0;
  std::int64_t exact = 0;  // corrected frames exactly as given
  double seconds = 0.0;    // applyCorrections on the cached detections
};

inline bool wrongAt(const Clip& tracks, const Clip& truth, std::size_t f, std::size_t c) {
  if (tracks[f].states[c] != ValueState::observed) return false;
  if (truth[f].states[c] != ValueState::observed) return true;
  return std::hypot(tracks[f].values[c] - truth[f].values[c],
                    tracks[f].values[c + 1] - truth[f].values[c + 1]) > 3.0;
}

inline std::int64_t countWrong(const Clip& tracks, const Clip& truth, std::int64_t* found) {
  std::int64_t wrong = 0;
  *found = 0;
  const std::size_t frames = std::min(tracks.size(), truth.size());
  for (std::size_t f = 0; f < frames; ++f) {
    for (std::size_t c = 0; c < tracks.channelCount(); c += 3) {
      *found += tracks[f].states[c] == ValueState::observed ? 1 : 0;
      wrong += wrongAt(tracks, truth, f, c) ? 1 : 0;
    }
  }
  return wrong;
}

// One correction per wrong run of `tracks` against `truth`, applied on the detections `frames`.
inline CorrectionRun correctWrongRuns(Clip tracks, const Clip& truth,
                                      const markers::Calibration& calibration,
                                      const std::vector<markers::FrameCandidates>& frames) {
  CorrectionRun run;
  run.wrong_before = countWrong(tracks, truth, &run.found_before);
  const std::vector<std::string> ids = calibration.layout.ids();
  markers::Corrections corrections;
  const std::size_t n = std::min(tracks.size(), truth.size());
  for (std::size_t m = 0; m < ids.size(); ++m) {
    const std::size_t c = m * 3;
    for (std::size_t f = 0; f < n; ++f) {
      if (!wrongAt(tracks, truth, f, c) || (f > 0 && wrongAt(tracks, truth, f - 1, c))) continue;
      const bool hidden = truth[f].states[c] != ValueState::observed;
      corrections.set({static_cast<std::int64_t>(f), ids[m], hidden,
                       hidden ? 0.0 : truth[f].values[c], hidden ? 0.0 : truth[f].values[c + 1]});
    }
  }
  run.corrections = static_cast<std::int64_t>(corrections.size());
  markers::CandidateList candidates(frames);
  const auto t0 = std::chrono::steady_clock::now();
  markers::applyCorrections(tracks, calibration, corrections, candidates);
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.wrong_after = countWrong(tracks, truth, &run.found_after);
  for (const markers::Correction& k : corrections.items()) {
    const std::size_t c = calibration.layout.indexOf(k.marker) * 3;
    const Frame& fr = tracks[static_cast<std::size_t>(k.frame)];
    const bool ok = k.hidden ? fr.states[c] != ValueState::observed
                             : fr.values[c] == k.x && fr.values[c + 1] == k.y;
    run.exact += ok ? 1 : 0;
  }
  return run;
}

// Seconds to re-track one marker over the `span_frames` frames after a correction on the first
// frame (no rejoin: the whole span is tracked), on `source`.
inline double timeRetrack(markers::CandidateSource& source, Clip tracks,
                          const markers::Calibration& calibration, std::int64_t span_frames) {
  const std::string id = calibration.layout.ids().front();
  markers::Corrections corrections;
  corrections.set({0, id, false, tracks[0].values[0] + 0.5, tracks[0].values[1]});
  markers::RetrackOptions options;
  options.rejoin_frames = static_cast<int>(span_frames) + 1;  // never rejoins: the whole span
  options.max_span = span_frames;
  const auto t0 = std::chrono::steady_clock::now();
  markers::applyCorrections(tracks, calibration, corrections, source, options);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace ilme::bench
