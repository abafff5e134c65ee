// Small 2D geometry for identification and tracking: points, point-to-segment distances (the
// calibration segments of weight (3.2)) and similarity transforms (scale, rotation, optional
// mirroring, translation) fitted by least squares.
#pragma once

#include <cmath>
#include <vector>

namespace ilme::markers {

struct Point2d {
  double x = 0.0;
  double y = 0.0;
};

inline Point2d operator+(Point2d a, Point2d b) { return {a.x + b.x, a.y + b.y}; }
inline Point2d operator-(Point2d a, Point2d b) { return {a.x - b.x, a.y - b.y}; }
inline Point2d operator*(double s, Point2d a) { return {s * a.x, s * a.y}; }
inline double dot(Point2d a, Point2d b) { return a.x * b.x + a.y * b.y; }
inline double distSq(Point2d a, Point2d b) { return dot(a - b, a - b); }
inline double dist(Point2d a, Point2d b) { return std::sqrt(distSq(a, b)); }

// Squared distance from p to the segment a-b, and (in t01) where the nearest point lies along it
// (0 at a, 1 at b). A zero-length segment is the point a.
double distSqToSegment(Point2d p, Point2d a, Point2d b, double* t01 = nullptr);

// image = s * R(theta) * M * reference + t, where M flips x when `mirrored`. Stored as
// a = s cos(theta), b = s sin(theta). Image coordinates have y down, so a positive theta turns
// clockwise on screen.
struct Similarity2d {
  double a = 1.0;
  double b = 0.0;
  bool mirrored = false;
  double tx = 0.0;
  double ty = 0.0;

  Point2d apply(Point2d p) const {
    const double px = mirrored ? -p.x : p.x;
    return {a * px - b * p.y + tx, b * px + a * p.y + ty};
  }
  // The direction only (no translation): where the reference vector v points in the image.
  Point2d applyVector(Point2d v) const {
    const double px = mirrored ? -v.x : v.x;
    return {a * px - b * v.y, b * px + a * v.y};
  }
  double scale() const { return std::hypot(a, b); }
  double rotationDeg() const;
  Similarity2d inverse() const;

  // Least-squares fit of `to` ~ T(from) with the mirroring fixed (Umeyama without scale
  // constraint). `weights` (same size, >= 0) may be empty. Needs >= 2 distinct points; with fewer
  // it returns a pure translation.
  static Similarity2d fit(const std::vector<Point2d>& from, const std::vector<Point2d>& to,
                          bool mirrored, const std::vector<double>& weights = {});
  // The exact transform mapping from0->to0 and from1->to1 (from0 != from1).
  static Similarity2d fromTwoPoints(Point2d from0, Point2d from1, Point2d to0, Point2d to1,
                                    bool mirrored);
};

}  // namespace ilme::markers
