#include "ilme/studio/suspects.hpp"

#include <QCoreApplication>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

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

std::vector<Jump> jumpsOf(const Clip& tracks, std::size_t marker, std::size_t markers,
                          double jump_px) {
  std::vector<Jump> jumps;
  std::vector<double> others;
  for (std::size_t f = 1; f < tracks.size(); ++f) {
    if (!observed(tracks, f, marker) || !observed(tracks, f - 1, marker)) continue;
    double dx = 0.0;
    double dy = 0.0;
    const double move = moveOf(tracks, f, marker, dx, dy);
    if (move <= jump_px) continue;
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

}  // namespace

std::vector<SuspectSpan> findSuspects(const Clip& tracks, const markers::Calibration* calibration,
                                      const SuspectOptions& options) {
  std::vector<SuspectSpan> suspects;
  if (tracks.empty()) return suspects;
  const std::size_t markers = trackMarkers(tracks.channels()).size();
  auto add = [&](std::size_t marker, std::size_t first, std::size_t last, SuspectReason reason) {
    suspects.push_back({marker, first, last, tracks[first].time_ms, tracks[last].time_ms, reason});
  };
  for (std::size_t m = 0; m < markers; ++m) {
    for (const StateSpan& span : markerStateSpans(tracks, m)) {
      if (span.state == ValueState::lost || span.state == ValueState::interpolated) {
        add(m, span.first_frame, span.last_frame,
            span.state == ValueState::lost ? SuspectReason::lost : SuspectReason::filled);
      }
    }
    // A jump out and, within max_jump_run frames, one roughly back: the run between is suspect.
    const std::vector<Jump> jumps = jumpsOf(tracks, m, markers, options.jump_px);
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
  }
  return {};
}

}  // namespace ilme::studio
