#include "ilme/studio/suspects.hpp"

#include <QCoreApplication>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "ilme/markers/tracker.hpp"
#include "ilme/model/clip_csv.hpp"
#include "ilme/model/track_states.hpp"

namespace ilme::studio {

namespace {

bool observed(const Clip& tracks, std::size_t frame, std::size_t marker) {
  return markerState(tracks[frame], marker) == ValueState::observed;
}

double moveOf(const Clip& tracks, std::size_t frame, std::size_t marker, double& dx, double& dy) {
  const std::vector<double>& a = tracks[frame - 1].values;
  const std::vector<double>& b = tracks[frame].values;
  dx = b[marker * 3] - a[marker * 3];
  dy = b[marker * 3 + 1] - a[marker * 3 + 1];
  return std::hypot(dx, dy);
}

// Frames f where marker m moved from f-1 much more than the others did: {f, dx, dy}.
struct Jump {
  std::size_t frame;
  double dx;
  double dy;
};

// Each marker's two nearest markers: at neutral with a calibration, else on the first frame.
std::vector<std::vector<std::size_t>> nearestNeighbours(const Clip& tracks,
                                                        const markers::Calibration* calibration,
                                                        std::size_t markers) {
  std::vector<markers::Point2d> at(markers);
  if (calibration != nullptr && calibration->layout.size() == markers) {
    at = calibration->positions(markers::Expression::neutral);
  } else {
    for (std::size_t m = 0; m < markers; ++m) {
      at[m] = {tracks[0].values[m * 3], tracks[0].values[m * 3 + 1]};
    }
  }
  std::vector<std::vector<std::size_t>> near(markers);
  for (std::size_t m = 0; m < markers; ++m) {
    for (std::size_t n = 0; n < markers; ++n) {
      if (n != m) near[m].push_back(n);
    }
    std::sort(near[m].begin(), near[m].end(), [&](std::size_t a, std::size_t b) {
      return std::hypot(at[a].x - at[m].x, at[a].y - at[m].y) <
             std::hypot(at[b].x - at[m].x, at[b].y - at[m].y);
    });
    if (near[m].size() > 2) near[m].resize(2);
  }
  return near;
}

// A jump must also be a move its nearest neighbours do not share (markers on the jaw move
// together while the upper face stays still): the smallest difference between its move and a
// neighbour's, px; none observed: no limit.
double relativeMove(const Clip& tracks, std::size_t f, const std::vector<std::size_t>& near,
                    double dx, double dy) {
  double smallest = 1e300;
  for (std::size_t n : near) {
    if (!observed(tracks, f, n) || !observed(tracks, f - 1, n)) continue;
    double nx = 0.0;
    double ny = 0.0;
    moveOf(tracks, f, n, nx, ny);
    smallest = std::min(smallest, std::hypot(dx - nx, dy - ny));
  }
  return smallest;
}

std::vector<Jump> jumpsOf(const Clip& tracks, std::size_t marker, std::size_t markers,
                          const std::vector<std::size_t>& near, double jump_px) {
  std::vector<Jump> jumps;
  std::vector<double> others;
  for (std::size_t f = 1; f < tracks.size(); ++f) {
    if (!observed(tracks, f, marker) || !observed(tracks, f - 1, marker)) continue;
    double dx = 0.0;
    double dy = 0.0;
    const double move = moveOf(tracks, f, marker, dx, dy);
    if (move <= jump_px || relativeMove(tracks, f, near, dx, dy) <= jump_px) continue;
    others.clear();
    for (std::size_t n = 0; n < markers; ++n) {
      if (n == marker || !observed(tracks, f, n) || !observed(tracks, f - 1, n)) continue;
      double ox = 0.0;
      double oy = 0.0;
      others.push_back(moveOf(tracks, f, n, ox, oy));
    }
    if (others.empty()) continue;
    std::nth_element(others.begin(),
                     others.begin() + static_cast<std::ptrdiff_t>(others.size() / 2), others.end());
    if (move - others[others.size() / 2] > jump_px) jumps.push_back({f, dx, dy});
  }
  return jumps;
}

// Runs of frames where `flagged(f)` holds, each added as one span.
template <typename Flagged, typename Add>
void addRuns(std::size_t frames, Flagged flagged, Add add) {
  std::size_t start = 0;
  bool open = false;
  for (std::size_t f = 0; f <= frames; ++f) {
    const bool on = f < frames && flagged(f);
    if (on && !open) {
      start = f;
      open = true;
    }
    if (!on && open) {
      add(start, f - 1);
      open = false;
    }
  }
}

}  // namespace

int takenCandidate(const Clip& tracks, std::size_t frame, std::size_t marker,
                   const std::vector<markers::Candidate>& candidates) {
  if (frame >= tracks.size() || !observed(tracks, frame, marker)) return -1;
  const std::vector<double>& v = tracks[frame].values;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (std::hypot(candidates[i].x - v[marker * 3], candidates[i].y - v[marker * 3 + 1]) < 1e-6) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

std::vector<CandidateScore> scoreCandidates(const markers::Calibration& calibration,
                                            std::size_t marker, markers::Point2d previous,
                                            const std::vector<markers::Candidate>& candidates) {
  std::vector<CandidateScore> scores(candidates.size());
  if (marker >= calibration.layout.size()) return scores;
  const markers::CalibratedMarker& neutral =
      calibration.marker(markers::Expression::neutral, marker);
  const markers::Point2d lo = calibration.marker(markers::Expression::min, marker).position();
  const markers::Point2d hi = calibration.marker(markers::Expression::max, marker).position();
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const markers::Candidate& c = candidates[i];
    scores[i].distance_px = std::hypot(c.x - previous.x, c.y - previous.y);
    scores[i].area_ratio = neutral.area_px2 > 0.0 ? c.area_px2 / neutral.area_px2 : 0.0;
    scores[i].weight = markers::thesisWeight(lo, neutral.position(), hi, neutral.area_px2, previous,
                                             {c.x, c.y}, c.area_px2);
  }
  for (std::size_t i = 0; i < scores.size(); ++i) {
    scores[i].rank = 1 + static_cast<std::size_t>(std::count_if(
                             scores.begin(), scores.end(),
                             [&](const auto& other) { return other.weight < scores[i].weight; }));
  }
  return scores;
}

std::vector<SuspectSpan> findSuspects(const Clip& tracks, const markers::Calibration* calibration,
                                      const SuspectOptions& options,
                                      const std::vector<markers::FrameCandidates>* candidates) {
  std::vector<SuspectSpan> suspects;
  if (tracks.empty()) return suspects;
  const std::size_t markers = trackMarkers(tracks.channels()).size();
  auto add = [&](std::size_t marker, std::size_t first, std::size_t last, SuspectReason reason) {
    suspects.push_back({marker, first, last, tracks[first].time_ms, tracks[last].time_ms, reason});
  };
  const std::vector<std::vector<std::size_t>> neighbours =
      nearestNeighbours(tracks, calibration, markers);
  for (std::size_t m = 0; m < markers; ++m) {
    for (const StateSpan& span : markerStateSpans(tracks, m)) {
      if (span.state == ValueState::lost || span.state == ValueState::interpolated) {
        add(m, span.first_frame, span.last_frame,
            span.state == ValueState::lost ? SuspectReason::lost : SuspectReason::filled);
      }
    }
    // A jump out and, within max_jump_run frames, one roughly back: the run between is suspect.
    const std::vector<Jump> jumps = jumpsOf(tracks, m, markers, neighbours[m], options.jump_px);
    for (std::size_t j = 0; j < jumps.size(); ++j) {
      const std::size_t first = jumps[j].frame;
      std::size_t last = first;
      if (j + 1 < jumps.size() && jumps[j + 1].frame - first <= options.max_jump_run &&
          jumps[j].dx * jumps[j + 1].dx + jumps[j].dy * jumps[j + 1].dy < 0.0) {
        last = jumps[j + 1].frame - 1;
        ++j;
      }
      add(m, first, last, SuspectReason::jump);
    }
  }
  // The tracker's doubt.
  if (options.low_confidence > 0.0) {
    for (std::size_t m = 0; m < markers; ++m) {
      addRuns(
          tracks.size(),
          [&](std::size_t f) {
            const Frame& frame = tracks[f];
            return m < frame.confidence.size() && observed(tracks, f, m) &&
                   frame.confidence[m] < options.low_confidence;
          },
          [&](std::size_t first, std::size_t last) {
            add(m, first, last, SuspectReason::low_confidence);
          });
    }
  }
  // Swaps: a and b both jump, each landing where the other was; up to the swap back.
  for (std::size_t a = 0; a < markers; ++a) {
    for (std::size_t b = a + 1; b < markers; ++b) {
      auto exchanged = [&](std::size_t f) {
        if (!observed(tracks, f, a) || !observed(tracks, f - 1, a) || !observed(tracks, f, b) ||
            !observed(tracks, f - 1, b)) {
          return false;
        }
        const std::vector<double>& p = tracks[f - 1].values;
        const std::vector<double>& n = tracks[f].values;
        auto d = [](const std::vector<double>& u, std::size_t i, const std::vector<double>& w,
                    std::size_t j) {
          return std::hypot(u[i * 3] - w[j * 3], u[i * 3 + 1] - w[j * 3 + 1]);
        };
        const double move_a = d(n, a, p, a);
        const double move_b = d(n, b, p, b);
        return move_a > options.jump_px && move_b > options.jump_px &&
               d(n, a, p, b) < options.swap_share * move_a &&
               d(n, b, p, a) < options.swap_share * move_b;
      };
      for (std::size_t f = 1; f < tracks.size(); ++f) {
        if (!exchanged(f)) continue;
        std::size_t last = f;
        for (std::size_t g = f + 1; g < tracks.size() && g - f <= options.max_jump_run; ++g) {
          if (exchanged(g)) {
            last = g - 1;
            break;
          }
        }
        add(a, f, last, SuspectReason::swap);
        add(b, f, last, SuspectReason::swap);
        f = last + 1;
      }
    }
  }
  // Close seconds: another blob, which no marker took, as near and as big as the taken one.
  if (candidates != nullptr && candidates->size() == tracks.size() &&
      options.close_second_px > 0.0) {
    const double scale = calibration != nullptr && calibration->video_height > 0
                             ? calibration->video_height / 720.0
                             : 1.0;
    const double slack = options.close_second_px * scale;
    std::vector<std::vector<int>> taken(tracks.size());
    for (std::size_t f = 0; f < tracks.size(); ++f) {
      for (std::size_t m = 0; m < markers; ++m) {
        taken[f].push_back(takenCandidate(tracks, f, m, (*candidates)[f].candidates));
      }
    }
    for (std::size_t m = 0; m < markers; ++m) {
      addRuns(
          tracks.size(),
          [&](std::size_t f) {
            if (f == 0 || taken[f][m] < 0 || !observed(tracks, f - 1, m)) return false;
            const std::vector<markers::Candidate>& blobs = (*candidates)[f].candidates;
            const markers::Candidate& own = blobs[static_cast<std::size_t>(taken[f][m])];
            const std::vector<double>& p = tracks[f - 1].values;
            const double own_d = std::hypot(own.x - p[m * 3], own.y - p[m * 3 + 1]);
            for (std::size_t i = 0; i < blobs.size(); ++i) {
              if (std::find(taken[f].begin(), taken[f].end(), static_cast<int>(i)) !=
                  taken[f].end()) {
                continue;
              }
              const markers::Candidate& c = blobs[i];
              const double ratio = c.area_px2 / std::max(own.area_px2, 1e-9);
              if (ratio > options.close_second_area || ratio < 1.0 / options.close_second_area) {
                continue;
              }
              if (std::hypot(c.x - p[m * 3], c.y - p[m * 3 + 1]) <= own_d + slack &&
                  std::hypot(c.x - own.x, c.y - own.y) <= 4.0 * slack) {
                return true;
              }
            }
            return false;
          },
          [&](std::size_t first, std::size_t last) {
            add(m, first, last, SuspectReason::close_second);
          });
    }
  }
  if (calibration != nullptr && calibration->layout.size() == markers && markers >= 3) {
    // Each marker's two nearest neighbours at neutral, and the distance range the poses showed.
    const std::vector<markers::Point2d> neutral =
        calibration->positions(markers::Expression::neutral);
    for (std::size_t m = 0; m < markers; ++m) {
      std::vector<std::size_t> order;
      for (std::size_t n = 0; n < markers; ++n) {
        if (n != m) order.push_back(n);
      }
      auto distance = [&](const std::vector<markers::Point2d>& p, std::size_t a, std::size_t b) {
        return std::hypot(p[a].x - p[b].x, p[a].y - p[b].y);
      };
      std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return distance(neutral, m, a) < distance(neutral, m, b);
      });
      std::array<std::size_t, 2> near{order[0], order[1]};
      std::array<std::pair<double, double>, 2> range;
      for (std::size_t k = 0; k < 2; ++k) {
        double lo = 1e300;
        double hi = 0.0;
        for (markers::Expression e : markers::kExpressions) {
          const double d = distance(calibration->positions(e), m, near[k]);
          lo = std::min(lo, d);
          hi = std::max(hi, d);
        }
        range[k] = {lo * (1.0 - options.neighbour_margin) - options.neighbour_margin_px,
                    hi * (1.0 + options.neighbour_margin) + options.neighbour_margin_px};
      }
      std::optional<std::size_t> start;
      for (std::size_t f = 0; f <= tracks.size(); ++f) {
        bool out = f < tracks.size() && observed(tracks, f, m);
        for (std::size_t k = 0; out && k < 2; ++k) {
          const std::size_t n = near[k];
          if (!observed(tracks, f, n)) {
            out = false;
            break;
          }
          const std::vector<double>& v = tracks[f].values;
          const double d = std::hypot(v[m * 3] - v[n * 3], v[m * 3 + 1] - v[n * 3 + 1]);
          out = d < range[k].first || d > range[k].second;
        }
        if (out && !start) start = f;
        if (!out && start) {
          add(m, *start, f - 1, SuspectReason::neighbours);
          start.reset();
        }
      }
    }
  }
  std::sort(suspects.begin(), suspects.end(), [](const SuspectSpan& a, const SuspectSpan& b) {
    return a.start_ms != b.start_ms ? a.start_ms < b.start_ms : a.marker < b.marker;
  });
  return suspects;
}

QString describeSuspect(SuspectReason reason) {
  switch (reason) {
    case SuspectReason::lost:
      return QCoreApplication::translate("Suspects", "lost");
    case SuspectReason::filled:
      return QCoreApplication::translate("Suspects", "filled in");
    case SuspectReason::jump:
      return QCoreApplication::translate("Suspects", "a jump the others do not share");
    case SuspectReason::neighbours:
      return QCoreApplication::translate("Suspects", "too far from or near its neighbours");
    case SuspectReason::low_confidence:
      return QCoreApplication::translate("Suspects", "low tracking confidence");
    case SuspectReason::close_second:
      return QCoreApplication::translate("Suspects", "another blob as likely");
    case SuspectReason::swap:
      return QCoreApplication::translate("Suspects", "swapped with another marker");
  }
  return {};
}

}  // namespace ilme::studio
