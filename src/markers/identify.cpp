#include "ilme/markers/identify.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

#include "ilme/markers/assignment.hpp"

namespace ilme::markers {

namespace {

constexpr double kPi = std::numbers::pi;

struct Hypothesis {
  Similarity2d transform;
  double score = 0.0;
};

double spreadOf(const std::vector<Point2d>& points) {
  Point2d c;
  for (const auto& p : points) c = c + p;
  c = (1.0 / static_cast<double>(points.size())) * c;
  double sum = 0.0;
  for (const auto& p : points) sum += distSq(p, c);
  return std::sqrt(sum / static_cast<double>(points.size()));
}

bool withinLimits(const Similarity2d& t, const IdentifyOptions& o) {
  const double s = t.scale();
  if (!(s >= o.min_scale && s <= o.max_scale)) return false;
  return std::abs(t.rotationDeg()) <= o.max_rotation_deg + 1e-9;
}

// Cheap score of a transform: each reference point's squared distance (reference units) to its
// nearest candidate, capped at tau^2.
double quickScore(const Similarity2d& t, const std::vector<Point2d>& reference,
                  const std::vector<Point2d>& points, double tau_sq) {
  const double s2 = t.a * t.a + t.b * t.b;
  double score = 0.0;
  for (const auto& r : reference) {
    const Point2d q = t.apply(r);
    double best = tau_sq * s2;
    for (const auto& p : points) best = std::min(best, distSq(q, p));
    score += best / s2;
  }
  return score;
}

struct Matching {
  std::vector<std::optional<std::size_t>> candidate_of_marker;
  double score = 0.0;  // reference units squared, tau^2 per missing marker
};

Matching assignUnder(const Similarity2d& t, const std::vector<Point2d>& reference,
                     const std::vector<Point2d>& points, double tau_sq) {
  const std::size_t m = reference.size(), n = points.size();
  const std::size_t cols = n + m;  // n candidates, then m "not found" columns
  const double s2 = t.a * t.a + t.b * t.b;
  std::vector<double> cost(m * cols, tau_sq);
  for (std::size_t i = 0; i < m; ++i) {
    const Point2d q = t.apply(reference[i]);
    for (std::size_t j = 0; j < n; ++j) {
      const double d = distSq(q, points[j]) / s2;
      cost[i * cols + j] = d <= tau_sq ? d : 10.0 * tau_sq;
    }
  }
  const auto cols_of = minCostAssignment(cost, m, cols);
  Matching out;
  out.candidate_of_marker.resize(m);
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t j = cols_of[i];
    if (j < n && cost[i * cols + j] <= tau_sq) {
      out.candidate_of_marker[i] = j;
      out.score += cost[i * cols + j];
    } else {
      out.score += tau_sq;
    }
  }
  return out;
}

struct Fitted {
  Similarity2d transform;
  Matching matching;
};

Fitted refine(Similarity2d t, const std::vector<Point2d>& reference,
              const std::vector<Point2d>& points, double tau_sq, const IdentifyOptions& o) {
  Matching matching = assignUnder(t, reference, points, tau_sq);
  for (int iteration = 0; iteration < 8; ++iteration) {
    std::vector<Point2d> from, to;
    for (std::size_t i = 0; i < reference.size(); ++i) {
      if (matching.candidate_of_marker[i]) {
        from.push_back(reference[i]);
        to.push_back(points[*matching.candidate_of_marker[i]]);
      }
    }
    if (from.size() < 2) break;
    const Similarity2d next = Similarity2d::fit(from, to, t.mirrored);
    if (!withinLimits(next, o)) break;
    Matching next_matching = assignUnder(next, reference, points, tau_sq);
    const bool same = next_matching.candidate_of_marker == matching.candidate_of_marker;
    if (next_matching.score > matching.score + 1e-12 && !same) break;
    t = next;
    matching = std::move(next_matching);
    if (same) break;
  }
  return {t, std::move(matching)};
}

Fitted bestFit(const std::vector<Point2d>& reference, const std::vector<Point2d>& points,
               bool mirrored, double tau_sq, const IdentifyOptions& o) {
  const std::size_t m = reference.size(), n = points.size();
  // Reference pairs far apart give well-conditioned hypotheses; several, so a missing marker
  // does not leave us without one.
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < m; ++i) {
    for (std::size_t k = i + 1; k < m; ++k) pairs.emplace_back(i, k);
  }
  std::sort(pairs.begin(), pairs.end(), [&](const auto& p, const auto& q) {
    return distSq(reference[p.first], reference[p.second]) >
           distSq(reference[q.first], reference[q.second]);
  });
  std::vector<int> uses(m, 0);
  std::vector<std::pair<std::size_t, std::size_t>> chosen;
  for (const auto& p : pairs) {
    if (chosen.size() >= 12) break;
    if (uses[p.first] >= 3 || uses[p.second] >= 3) continue;
    ++uses[p.first];
    ++uses[p.second];
    chosen.push_back(p);
  }

  std::vector<Hypothesis> hypotheses;
  auto consider = [&](const Similarity2d& t) {
    if (!withinLimits(t, o)) return;
    hypotheses.push_back({t, quickScore(t, reference, points, tau_sq)});
  };
  // The identity (same camera as the reference) when the limits allow it.
  Similarity2d identity;
  identity.mirrored = mirrored;
  if (!mirrored) consider(identity);
  for (const auto& [i1, i2] : chosen) {
    for (std::size_t j1 = 0; j1 < n; ++j1) {
      for (std::size_t j2 = 0; j2 < n; ++j2) {
        if (j1 == j2) continue;
        consider(Similarity2d::fromTwoPoints(reference[i1], reference[i2], points[j1], points[j2],
                                             mirrored));
      }
    }
  }
  std::sort(hypotheses.begin(), hypotheses.end(),
            [](const Hypothesis& a, const Hypothesis& b) { return a.score < b.score; });
  Fitted best;
  best.matching.score = std::numeric_limits<double>::infinity();
  const std::size_t tries = std::min<std::size_t>(hypotheses.size(), 24);
  for (std::size_t h = 0; h < tries; ++h) {
    Fitted fitted = refine(hypotheses[h].transform, reference, points, tau_sq, o);
    if (fitted.matching.score < best.matching.score) best = std::move(fitted);
  }
  if (!std::isfinite(best.matching.score)) {
    best.transform = identity;
    best.matching.candidate_of_marker.assign(m, std::nullopt);
    best.matching.score = tau_sq * static_cast<double>(m);
  }
  return best;
}

void finish(Identification& id, const std::vector<Point2d>& reference,
            const std::vector<Point2d>& points) {
  std::vector<char> used(points.size(), 0);
  std::vector<Point2d> from, to;
  for (std::size_t i = 0; i < id.candidate_of_marker.size(); ++i) {
    if (!id.candidate_of_marker[i]) continue;
    used[*id.candidate_of_marker[i]] = 1;
    from.push_back(reference[i]);
    to.push_back(points[*id.candidate_of_marker[i]]);
  }
  for (std::size_t j = 0; j < points.size(); ++j) {
    if (!used[j]) id.extra_candidates.push_back(j);
  }
  if (from.size() >= 2) {
    const Similarity2d& t = id.image_from_reference;
    double sum = 0.0;
    for (std::size_t k = 0; k < from.size(); ++k) sum += distSq(t.apply(from[k]), to[k]);
    id.rms_residual = std::sqrt(sum / static_cast<double>(from.size())) / t.scale();
  }
}

Identification identifySimilarity(const std::vector<Point2d>& reference,
                                  const std::vector<Point2d>& points, const IdentifyOptions& o) {
  const double spread = spreadOf(reference);
  const double tau = o.outlier_fraction * spread;
  const double tau_sq = tau * tau;
  Fitted chosen;
  if (o.mirror == MirrorMode::no) {
    chosen = bestFit(reference, points, false, tau_sq, o);
  } else if (o.mirror == MirrorMode::yes) {
    chosen = bestFit(reference, points, true, tau_sq, o);
  } else {
    Fitted proper = bestFit(reference, points, false, tau_sq, o);
    Fitted mirrored = bestFit(reference, points, true, tau_sq, o);
    // A symmetric layout fits both equally: keep the unmirrored reading unless the mirrored one is
    // clearly better.
    chosen = mirrored.matching.score < 0.7 * proper.matching.score - 1e-12 ? std::move(mirrored)
                                                                           : std::move(proper);
  }
  Identification id;
  id.candidate_of_marker = std::move(chosen.matching.candidate_of_marker);
  id.image_from_reference = chosen.transform;
  finish(id, reference, points);
  return id;
}

// Angle of v in [0, 2 pi) measured from `cut`.
double angleFrom(Point2d v, double cut) {
  double a = std::atan2(v.y, v.x) - cut;
  while (a < 0) a += 2 * kPi;
  while (a >= 2 * kPi) a -= 2 * kPi;
  return a;
}

Identification identifyThesis(const MarkerLayout& layout, const std::vector<Point2d>& reference,
                              const std::vector<Point2d>& points, const IdentifyOptions& o) {
  Identification id;
  const std::size_t m = layout.size();
  id.candidate_of_marker.assign(m, std::nullopt);
  id.image_from_reference = o.image_from_face;
  if (points.size() != m) {
    id.problem = "the thesis procedure needs exactly " + std::to_string(m) + " points, got " +
                 std::to_string(points.size());
    for (std::size_t j = 0; j < points.size(); ++j) id.extra_candidates.push_back(j);
    return id;
  }
  // Work in face axes: +x the actor's left, +y toward the chin (scale does not matter).
  const Similarity2d face_from_image = o.image_from_face.inverse();
  std::vector<Point2d> f(points.size());
  for (std::size_t j = 0; j < points.size(); ++j) f[j] = face_from_image.applyVector(points[j]);

  // 1. Control marker: the thesis takes the point nearest the mean. Generalized: the point nearest
  //    where the layout puts its (first) control marker relative to the mean, scaled by the
  //    points' spread (the same thing when the control marker is at the layout's centre).
  const std::size_t control_marker = layout.indexOf(layout.control_markers.front());
  Point2d mean, reference_mean;
  for (const auto& p : f) mean = mean + p;
  for (const auto& r : reference) reference_mean = reference_mean + r;
  mean = (1.0 / static_cast<double>(f.size())) * mean;
  reference_mean = (1.0 / static_cast<double>(reference.size())) * reference_mean;
  const double ratio = spreadOf(f) / std::max(spreadOf(reference), 1e-12);
  const Point2d expected_control = mean + ratio * (reference[control_marker] - reference_mean);
  std::size_t control = 0;
  for (std::size_t j = 1; j < f.size(); ++j) {
    if (distSq(f[j], expected_control) < distSq(f[control], expected_control)) control = j;
  }
  id.candidate_of_marker[control_marker] = control;

  // 2. Split at the midpoint of the extent along the face's vertical axis.
  double lo = f[0].y, hi = f[0].y;
  for (const auto& p : f) {
    lo = std::min(lo, p.y);
    hi = std::max(hi, p.y);
  }
  const double mid = 0.5 * (lo + hi);
  std::vector<std::size_t> upper_points, lower_points, upper_markers, lower_markers;
  for (std::size_t j = 0; j < f.size(); ++j) {
    if (j == control) continue;
    (f[j].y < mid ? upper_points : lower_points).push_back(j);
  }
  for (std::size_t i = 0; i < m; ++i) {
    if (i == control_marker) continue;
    (layout.markers[i].region == FaceRegion::upper ? upper_markers : lower_markers).push_back(i);
  }
  if (upper_points.size() != upper_markers.size()) {
    id.problem = "the points split " + std::to_string(upper_points.size()) + " upper / " +
                 std::to_string(lower_points.size()) +
                 " lower besides the control marker; the "
                 "layout has " +
                 std::to_string(upper_markers.size()) + " / " +
                 std::to_string(lower_markers.size());
    id.candidate_of_marker.assign(m, std::nullopt);
    return id;
  }
  const Point2d c_ref = reference[control_marker];

  // 3. Upper face: order by the angle (3.1) of P - C, measured from the middle of the widest
  //    angular gap of the layout's own upper markers (so no marker sits near the cut).
  if (!upper_markers.empty()) {
    std::vector<double> angles;
    for (auto i : upper_markers) angles.push_back(angleFrom(reference[i] - c_ref, 0.0));
    std::sort(angles.begin(), angles.end());
    double cut = 0.0, widest = -1.0;
    for (std::size_t k = 0; k < angles.size(); ++k) {
      const double next = k + 1 < angles.size() ? angles[k + 1] : angles[0] + 2 * kPi;
      if (next - angles[k] > widest) {
        widest = next - angles[k];
        cut = angles[k] + 0.5 * widest;
      }
    }
    std::sort(upper_markers.begin(), upper_markers.end(), [&](auto a, auto b) {
      return angleFrom(reference[a] - c_ref, cut) < angleFrom(reference[b] - c_ref, cut);
    });
    std::sort(upper_points.begin(), upper_points.end(), [&](auto a, auto b) {
      return angleFrom(f[a] - f[control], cut) < angleFrom(f[b] - f[control], cut);
    });
    for (std::size_t k = 0; k < upper_markers.size(); ++k) {
      id.candidate_of_marker[upper_markers[k]] = upper_points[k];
    }
  }

  // 4. Lower face: nearest to C first, farthest last, the rest across the face (+x).
  auto order_lower = [](std::vector<std::size_t>& items, auto position, Point2d c) {
    if (items.size() < 2) return;
    std::sort(items.begin(), items.end(),
              [&](auto a, auto b) { return distSq(position(a), c) < distSq(position(b), c); });
    std::sort(items.begin() + 1, items.end() - 1,
              [&](auto a, auto b) { return position(a).x < position(b).x; });
  };
  order_lower(
      lower_markers, [&](std::size_t i) { return reference[i]; }, c_ref);
  order_lower(
      lower_points, [&](std::size_t j) { return f[j]; }, f[control]);
  for (std::size_t k = 0; k < lower_markers.size(); ++k) {
    id.candidate_of_marker[lower_markers[k]] = lower_points[k];
  }

  // For the residual: the fit of the reference onto the points under this assignment.
  std::vector<Point2d> to(m);
  for (std::size_t i = 0; i < m; ++i) to[i] = points[*id.candidate_of_marker[i]];
  id.image_from_reference = Similarity2d::fit(reference, to, o.image_from_face.mirrored);
  finish(id, reference, points);
  id.image_from_reference = o.image_from_face;
  return id;
}

}  // namespace

IdentifyOptions identifyAgainstNeutral(AgainstNeutral purpose) {
  IdentifyOptions o;
  o.method = IdentifyMethod::similarity;
  o.mirror = MirrorMode::no;
  o.outlier_fraction = purpose == AgainstNeutral::expression ? 0.9 : 0.6;
  o.max_rotation_deg = 25.0;
  o.min_scale = 0.75;
  o.max_scale = 1.33;
  return o;
}

Status IdentifyOptions::validate() const {
  if (!(outlier_fraction > 0.0 && outlier_fraction <= 5.0)) {
    return Status::invalid("outlier_fraction " + std::to_string(outlier_fraction) +
                           " must be in (0, 5]");
  }
  if (!(max_rotation_deg >= 0.0 && max_rotation_deg <= 180.0)) {
    return Status::invalid("max_rotation_deg " + std::to_string(max_rotation_deg) +
                           " must be in [0, 180]");
  }
  if (!(min_scale > 0.0 && max_scale >= min_scale)) {
    return Status::invalid("min_scale/max_scale must satisfy 0 < min_scale <= max_scale");
  }
  if (image_from_face.scale() <= 0.0) return Status::invalid("image_from_face has zero scale");
  return Status::ok();
}

std::size_t Identification::foundCount() const {
  return static_cast<std::size_t>(std::count_if(candidate_of_marker.begin(),
                                                candidate_of_marker.end(),
                                                [](const auto& c) { return c.has_value(); }));
}

std::vector<std::size_t> Identification::missingMarkers() const {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < candidate_of_marker.size(); ++i) {
    if (!candidate_of_marker[i]) out.push_back(i);
  }
  return out;
}

std::vector<Point2d> nominalPositions(const MarkerLayout& layout) {
  std::vector<Point2d> out;
  out.reserve(layout.size());
  for (const auto& m : layout.markers) out.push_back({m.neutral_x, m.neutral_y});
  return out;
}

std::vector<Point2d> centres(const std::vector<Candidate>& candidates) {
  std::vector<Point2d> out;
  out.reserve(candidates.size());
  for (const auto& c : candidates) out.push_back({c.x, c.y});
  return out;
}

Identification identifyPoints(const MarkerLayout& layout, const std::vector<Point2d>& reference,
                              const std::vector<Point2d>& points, const IdentifyOptions& options) {
  throwIfInvalid(options.validate(), "identification options");
  if (reference.size() != layout.size()) {
    throw std::logic_error("identifyPoints: reference size differs from the layout's");
  }
  if (points.empty()) {
    Identification id;
    id.candidate_of_marker.assign(layout.size(), std::nullopt);
    id.problem = "no candidate points";
    return id;
  }
  if (options.method == IdentifyMethod::thesis) {
    return identifyThesis(layout, reference, points, options);
  }
  return identifySimilarity(reference, points, options);
}

Identification identifyCandidates(const MarkerLayout& layout,
                                  const std::vector<Candidate>& candidates,
                                  const IdentifyOptions& options) {
  return identifyPoints(layout, nominalPositions(layout), centres(candidates), options);
}

}  // namespace ilme::markers
