// Hand-made faces for the identification, calibration and tracking tests: a layout's nominal
// positions placed in an image by a known similarity transform, with known per-marker offsets.
#pragma once

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "ilme/markers/calibration.hpp"
#include "ilme/markers/candidate.hpp"
#include "ilme/markers/geometry.hpp"
#include "ilme/markers/layout.hpp"
#include "test_support.hpp"

namespace ilme::test {

inline markers::MarkerLayout thesisLayout() {
  return markers::loadMarkerLayout(assets() / "layouts/thesis-12.json");
}
inline markers::MarkerLayout brows3Layout() {
  return markers::loadMarkerLayout(assets() / "layouts/brows3-15.json");
}

// Face units -> pixels: `scale_px` per face unit, rotated by `rotation_deg` (clockwise on
// screen), optionally mirrored, the control marker at (cx, cy).
inline markers::Similarity2d placement(double scale_px, double rotation_deg, bool mirrored,
                                       double cx, double cy) {
  const double r = rotation_deg * std::numbers::pi / 180.0;
  markers::Similarity2d t;
  t.a = scale_px * std::cos(r);
  t.b = scale_px * std::sin(r);
  t.mirrored = mirrored;
  t.tx = cx;
  t.ty = cy;
  return t;
}

// The layout's markers placed by `t`, each moved by a deterministic jitter of up to `jitter`
// face units (actors differ from the nominal face).
inline std::vector<markers::Candidate> placeFace(const markers::MarkerLayout& layout,
                                                 const markers::Similarity2d& t,
                                                 double jitter = 0.0, unsigned seed = 7,
                                                 double area_px2 = 60.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  std::vector<markers::Candidate> out;
  for (const auto& m : layout.markers) {
    const markers::Point2d p = t.apply({m.neutral_x + u(rng), m.neutral_y + u(rng)});
    markers::Candidate c;
    c.x = p.x;
    c.y = p.y;
    c.area_px2 = area_px2;
    c.box_width = c.box_height = std::sqrt(area_px2);
    c.mean_luma = 240.0;
    c.peak_luma = 255.0;
    c.elongation = 1.1;
    out.push_back(c);
  }
  return out;
}

// A calibration built directly (no identification): neutral at `t`; min pulls every marker 8 %
// toward the control marker, max pushes it 12 % out and opens the mouth (lower lip and chin down
// by 0.15 face units).
inline markers::Calibration handMadeCalibration(const markers::MarkerLayout& layout,
                                                const markers::Similarity2d& t, int width = 1280,
                                                int height = 720) {
  markers::Calibration c;
  c.layout = layout;
  c.video_width = width;
  c.video_height = height;
  c.image_from_face = t;
  c.threshold_parameters = {{"block_size", 41}, {"offset", -30}};
  for (markers::Expression e : markers::kExpressions) {
    auto& ex = c.at(e);
    ex.time_ms = 1000 * static_cast<int>(e);
    for (const auto& m : layout.markers) {
      double x = m.neutral_x, y = m.neutral_y;
      if (e == markers::Expression::min) {
        x *= 0.92;
        y *= 0.92;
      } else if (e == markers::Expression::max) {
        x *= 1.12;
        y *= 1.12;
        if (m.id == "lip_lower" || m.id == "chin") y += 0.15;
      }
      const markers::Point2d p = t.apply({x, y});
      markers::CalibratedMarker cm;
      cm.x = p.x;
      cm.y = p.y;
      cm.area_px2 = e == markers::Expression::max && m.id == "lip_lower" ? 40.0 : 60.0;
      cm.mean_luma = 240.0;
      cm.peak_luma = 255.0;
      cm.elongation = 1.1;
      ex.markers.push_back(cm);
    }
  }
  return c;
}

}  // namespace ilme::test
