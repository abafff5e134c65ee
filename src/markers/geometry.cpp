#include "ilme/markers/geometry.hpp"

#include <algorithm>
#include <numbers>

namespace ilme::markers {

double distSqToSegment(Point2d p, Point2d a, Point2d b, double* t01) {
  const Point2d ab = b - a;
  const double length_sq = dot(ab, ab);
  double t = 0.0;
  if (length_sq > 0.0) t = std::clamp(dot(p - a, ab) / length_sq, 0.0, 1.0);
  if (t01 != nullptr) *t01 = t;
  return distSq(p, a + t * ab);
}

double Similarity2d::rotationDeg() const { return std::atan2(b, a) * 180.0 / std::numbers::pi; }

Similarity2d Similarity2d::inverse() const {
  // x = M R^T (q - t) / s; with M a flip of x, the inverse keeps the same mirroring flag.
  const double s2 = a * a + b * b;
  Similarity2d inv;
  inv.mirrored = mirrored;
  if (!mirrored) {
    inv.a = a / s2;
    inv.b = -b / s2;
  } else {
    // T(p) = R M p: inverse is M R^T = R' M with R' = M R^T M = rotation by +theta.
    inv.a = a / s2;
    inv.b = b / s2;
  }
  const Point2d t = inv.applyVector({tx, ty});
  inv.tx = -t.x;
  inv.ty = -t.y;
  return inv;
}

Similarity2d Similarity2d::fit(const std::vector<Point2d>& from, const std::vector<Point2d>& to,
                               bool mirrored, const std::vector<double>& weights) {
  const std::size_t n = std::min(from.size(), to.size());
  double wsum = 0.0;
  Point2d cf, ct;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const Point2d f{mirrored ? -from[i].x : from[i].x, from[i].y};
    cf = cf + w * f;
    ct = ct + w * to[i];
    wsum += w;
  }
  Similarity2d s;
  s.mirrored = mirrored;
  if (wsum <= 0.0) return s;
  cf = (1.0 / wsum) * cf;
  ct = (1.0 / wsum) * ct;
  double sxx = 0.0, num_a = 0.0, num_b = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    const Point2d f = Point2d{mirrored ? -from[i].x : from[i].x, from[i].y} - cf;
    const Point2d t = to[i] - ct;
    sxx += w * dot(f, f);
    num_a += w * (f.x * t.x + f.y * t.y);
    num_b += w * (f.x * t.y - f.y * t.x);
  }
  if (sxx > 1e-12) {
    s.a = num_a / sxx;
    s.b = num_b / sxx;
  }
  // t = ct - A cf (cf is already mirrored).
  s.tx = ct.x - (s.a * cf.x - s.b * cf.y);
  s.ty = ct.y - (s.b * cf.x + s.a * cf.y);
  return s;
}

Similarity2d Similarity2d::fromTwoPoints(Point2d from0, Point2d from1, Point2d to0, Point2d to1,
                                         bool mirrored) {
  return fit({from0, from1}, {to0, to1}, mirrored);
}

}  // namespace ilme::markers
