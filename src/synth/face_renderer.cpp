#include "ilme/synth/face_renderer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "random.hpp"

namespace ilme::synth {

namespace {

constexpr double kPi = 3.14159265358979323846;

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

double sq(double x) { return x * x; }

// Jaw weight of a face row: 0 above the mouth, 1 on the lower lip and below.
double jawWeight(double v) { return smoothstep((v - 0.62) / 0.14); }
constexpr double kJawTravel = 0.22;  // face units the lower lip and chin drop at jaw_open = 1

// Value noise in [0, 1) on an integer lattice, smoothly interpolated.
double latticeHash(std::int64_t x, std::int64_t y, std::uint64_t seed) {
  std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull ^
                    static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full ^ seed;
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 29;
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

double valueNoise(double x, double y, std::uint64_t seed) {
  const double fx = std::floor(x);
  const double fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx);
  const auto iy = static_cast<std::int64_t>(fy);
  const double tx = smoothstep(x - fx);
  const double ty = smoothstep(y - fy);
  const double a = latticeHash(ix, iy, seed);
  const double b = latticeHash(ix + 1, iy, seed);
  const double c = latticeHash(ix, iy + 1, seed);
  const double d = latticeHash(ix + 1, iy + 1, seed);
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

struct Similarity {  // p' = centre + shift + rot(angle) * scale * (p - centre)
  double cos_a = 1.0, sin_a = 0.0, scale = 1.0;
  double cx = 0.0, cy = 0.0, dx = 0.0, dy = 0.0;
  void apply(double x, double y, double& ox, double& oy) const {
    const double px = (x - cx) * scale;
    const double py = (y - cy) * scale;
    ox = cx + dx + cos_a * px - sin_a * py;
    oy = cy + dy + sin_a * px + cos_a * py;
  }
};

// Integer box around points (cv::boundingRect takes no doubles).
cv::Rect boxOf(const std::vector<cv::Point2d>& points) {
  double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
  for (const auto& p : points) {
    x0 = std::min(x0, p.x);
    y0 = std::min(y0, p.y);
    x1 = std::max(x1, p.x);
    y1 = std::max(y1, p.y);
  }
  const int i0 = static_cast<int>(std::floor(x0)) - 1;
  const int j0 = static_cast<int>(std::floor(y0)) - 1;
  return cv::Rect(i0, j0, static_cast<int>(std::ceil(x1)) + 2 - i0,
                  static_cast<int>(std::ceil(y1)) + 2 - j0);
}

struct Wave {
  double amplitude, frequency_hz, phase;
};

// The face's dark and bright features, in face units.
constexpr double kEyeU = 0.34;
constexpr double kEyeV = -0.105;
constexpr double kEyeHalfWidth = 0.10;
constexpr double kEyeHalfHeight = 0.036;
constexpr double kIrisRadius = 0.032;

}  // namespace

Status FaceRenderOptions::validate() const {
  if (width < 64 || width % 2 != 0 || height < 64 || height % 2 != 0) {
    return Status::invalid("size " + std::to_string(width) + "x" + std::to_string(height) +
                           " must be even and at least 64x64");
  }
  if (!(face_scale >= 0.3 && face_scale <= 1.5)) {
    return Status::invalid("face_scale must be in [0.3, 1.5]");
  }
  if (!(face_luma >= 5.0 && face_luma <= 200.0)) {
    return Status::invalid("face_luma must be in [5, 200]");
  }
  if (!(lighting_gradient >= 0.0 && lighting_gradient <= 1.0)) {
    return Status::invalid("lighting_gradient must be in [0, 1]");
  }
  if (!(noise_luma >= 0.0 && noise_luma <= 30.0)) {
    return Status::invalid("noise_luma must be in [0, 30]");
  }
  if (!(marker_size >= 0.3 && marker_size <= 3.0)) {
    return Status::invalid("marker_size must be in [0.3, 3]");
  }
  if (!(marker_gain >= 0.3 && marker_gain <= 4.0)) {
    return Status::invalid("marker_gain must be in [0.3, 4]");
  }
  if (!(exposure_ms >= 0.0 && exposure_ms <= 40.0)) {
    return Status::invalid("exposure_ms must be in [0, 40]");
  }
  if (!(wobble_px >= 0.0 && wobble_px <= 20.0) || !(wobble_deg >= 0.0 && wobble_deg <= 10.0)) {
    return Status::invalid("wobble_px must be in [0, 20] and wobble_deg in [0, 10]");
  }
  return Status::ok();
}

FacePointMotion faceDisplacement(double u, double v, const Expression& e) {
  FacePointMotion m;
  const double mouth_w = std::exp(-sq(u / 0.32) - sq((v - 0.68) / 0.16));
  const double jaw_w = jawWeight(v);
  const double corner = std::min(1.0, std::abs(u) / 0.2);
  const double side = u < 0.0 ? -1.0 : 1.0;
  const double cheek_w = std::exp(-sq((std::abs(u) - 0.5) / 0.2) - sq((v - 0.3) / 0.2));
  const double brow_w = smoothstep((-v - 0.12) / 0.1);

  // Jaw: everything below the mouth drops; corners come in a little; the upper lip lifts.
  m.dv += kJawTravel * e.jaw_open * jaw_w;
  m.du -= u * 0.12 * e.jaw_open * mouth_w;
  m.dv -= 0.02 * e.jaw_open * mouth_w * (1.0 - jaw_w);
  // Smile: corners out and up, cheeks up; frown: corners down and in.
  if (e.smile > 0.0) {
    m.du += side * e.smile * 0.08 * mouth_w * corner;
    m.dv -= e.smile * 0.05 * mouth_w * corner;
    m.dv -= e.smile * 0.012 * mouth_w * (1.0 - jaw_w);
    m.dv -= e.smile * 0.06 * cheek_w;
    m.du += side * e.smile * 0.02 * cheek_w;
  } else {
    const double f = -e.smile;
    m.du -= side * f * 0.03 * mouth_w * corner;
    m.dv += f * 0.05 * mouth_w * corner;
  }
  // Brows: raised up; frown down and toward the middle (inner points more).
  if (e.brow > 0.0) {
    m.dv -= e.brow * 0.08 * brow_w;
  } else {
    const double f = -e.brow;
    m.dv += f * 0.045 * brow_w;
    m.du -= side * f * 0.045 * brow_w * std::max(0.0, 1.0 - std::abs(u) / 0.7);
  }
  // Pucker: the mouth gathers toward its centre, the cheeks draw in.
  m.du -= e.pucker * 0.45 * u * mouth_w;
  m.dv -= e.pucker * 0.25 * (v - 0.68) * mouth_w;
  m.du -= side * e.pucker * 0.03 * cheek_w;

  // Tape on stretched skin looks smaller, on pushed-out lips bigger.
  m.size = 1.0 + 0.25 * e.pucker * mouth_w - 0.25 * std::max(e.smile, 0.0) * mouth_w * corner -
           0.12 * e.jaw_open * jaw_w + 0.08 * std::max(e.brow, 0.0) * brow_w;
  return m;
}

struct FaceRenderer::Impl {
  FaceRenderOptions o;
  markers::MarkerLayout layout;
  const CaptureScript& script;
  int W = 0, H = 0;
  double s = 0.0;             // pixels per face unit
  double cx = 0.0, cy = 0.0;  // image position of the face origin (control marker)
  double res = 1.0;           // s / 360: 1 at 720p
  cv::Mat base;               // neutral face, CV_8UC1, displayed orientation
  cv::Mat stretched;          // base with the jaw dropped
  cv::Mat mask;               // scratch alpha for features
  std::vector<std::int8_t> noise;
  std::vector<std::uint8_t> chroma_u, chroma_v;
  std::vector<double> marker_sigma_units;
  std::array<std::vector<Wave>, 4> wobble;  // dx, dy, angle, scale
  double skin_lid_luma = 0.0;

  // Hazards (issue 11); all empty / zero with Hazards::none.
  bool hz = false;
  struct Tooth {
    double u = 0.0;       // face units across the mouth
    double area = 0.0;    // px2
    double luma = 0.0;    // 0..255
    double jitter = 0.0;  // px along the face's up
  };
  std::vector<Tooth> upper_teeth, lower_teeth;
  double lower_gap_px = 0.0;   // lower row centre above the lower-lip tape
  double tuck_open = 0.0;      // jaw opening held while the lower lip is tucked
  std::vector<double> mu, mv;  // each marker's placed neutral position, face units
  struct Tape {
    double aspect = 1.0, cos_a = 1.0, sin_a = 0.0, area_scale = 1.0;
  };
  std::vector<Tape> tape;
  std::size_t lower_lip = 0, control = 0;
  double nose_glint_peak = 0.0, eye_glint_peak = 0.0, glint_phase = 0.0;
  std::vector<std::uint16_t> vignette;  // luma factor x 256
  // While markers and glints are added: the vignette they pass through before the sensor clips
  // at 255 (their radiance is dimmed, then clipped, as light through the lens is). Null = none.
  const std::uint16_t* additive_gain = nullptr;

  Impl(const FaceRenderOptions& options, const markers::MarkerLayout& l, const CaptureScript& sc)
      : o(options), layout(l), script(sc) {}

  double lightAt(double x, double y) const {
    return 1.0 - o.lighting_gradient * (0.5 * x / W + 0.2 * y / H);
  }

  void faceToBase(double u, double v, double& x, double& y) const {
    x = cx + s * u;
    y = cy + s * v;
  }

  Similarity wobbleAt(double t) const {
    auto sum = [t](const std::vector<Wave>& waves) {
      double value = 0.0;
      for (const Wave& w : waves)
        value += w.amplitude * std::sin(2.0 * kPi * w.frequency_hz * t + w.phase);
      return value;
    };
    Similarity w;
    w.cx = cx;
    w.cy = cy;
    w.dx = sum(wobble[0]);
    w.dy = sum(wobble[1]);
    double angle = sum(wobble[2]);
    w.scale = 1.0 + sum(wobble[3]);
    // Each tap jolts the phone on its arm: a damped shake.
    for (double tap : script.tapTimes()) {
      const double dt = t - tap;
      if (dt < 0.0 || dt > 0.4) continue;
      const double decay = std::exp(-dt / 0.07) * std::sin(2.0 * kPi * 14.0 * dt);
      w.dy += 2.0 * res * decay;
      angle += 0.4 * decay;
    }
    const double rad = angle * kPi / 180.0;
    w.cos_a = std::cos(rad);
    w.sin_a = std::sin(rad);
    return w;
  }

  // Image position of face point (u, v) (neutral coordinates) under expression e and wobble w.
  void facePoint(double u, double v, const Expression& e, const Similarity& w, double& x,
                 double& y) const {
    const FacePointMotion m = faceDisplacement(u, v, e);
    double bx, by;
    faceToBase(u + m.du, v + m.dv, bx, by);
    w.apply(bx, by, x, y);
  }

  void setup() {
    W = o.width;
    H = o.height;
    s = 0.5 * std::min(W, H) * o.face_scale;
    res = s / 360.0;
    cx = 0.5 * W;
    cy = 0.5 * H - 0.3 * s;
    Random root(o.seed);
    Random shapes = root.fork(11);
    Random motion = root.fork(12);
    Random noise_random = root.fork(13);

    for (const auto& spec : layout.markers) {
      const double mouth_w =
          std::exp(-sq(spec.neutral_x / 0.32) - sq((spec.neutral_y - 0.68) / 0.16));
      const double lip = mouth_w > 0.3 ? 0.8 : 1.0;
      marker_sigma_units.push_back(0.0105 * o.marker_size * lip * shapes.uniform(0.88, 1.12));
    }
    const double px = o.wobble_px * res;
    wobble[0] = {{0.6 * px, motion.uniform(0.2, 0.6), motion.uniform(0, 2 * kPi)},
                 {0.4 * px, motion.uniform(0.9, 1.8), motion.uniform(0, 2 * kPi)}};
    wobble[1] = {{0.6 * px, motion.uniform(0.2, 0.6), motion.uniform(0, 2 * kPi)},
                 {0.4 * px, motion.uniform(0.9, 1.8), motion.uniform(0, 2 * kPi)}};
    wobble[2] = {{0.6 * o.wobble_deg, motion.uniform(0.15, 0.5), motion.uniform(0, 2 * kPi)},
                 {0.4 * o.wobble_deg, motion.uniform(0.7, 1.5), motion.uniform(0, 2 * kPi)}};
    wobble[3] = {{0.006 * o.wobble_px / 2.5, motion.uniform(0.1, 0.4), motion.uniform(0, 2 * kPi)}};
    for (std::size_t mi = 0; mi < layout.markers.size(); ++mi) {
      mu.push_back(layout.markers[mi].neutral_x);
      mv.push_back(layout.markers[mi].neutral_y);
      if (layout.markers[mi].id == "lip_lower") lower_lip = mi;
    }
    if (!layout.control_markers.empty()) control = layout.indexOf(layout.control_markers.front());
    if (o.hazards != Hazards::none) setupHazards(root.fork(14));

    renderBase(shapes.next());

    // Noise: one table, read from a random offset each frame.
    noise.resize(static_cast<std::size_t>(W) * H + 8192);
    for (auto& n : noise) {
      n = static_cast<std::int8_t>(
          std::clamp(std::lround(noise_random.normal() * o.noise_luma), -127L, 127L));
    }
    stretched.create(H, W, CV_8UC1);
  }

  void setupHazards(Random r) {
    hz = true;
    const bool hard = o.hazards == Hazards::hard;
    wobble[3][0].amplitude = hard ? 0.03 : 0.015;
    // Placement off the template: brows and cheeks up to 12 % / 25 % of the face's size, the
    // mouth's tape less (it stays on the lip), the control marker on the nose in `hard`.
    const double deviation = hard ? 0.25 : 0.12;
    for (std::size_t mi = 0; mi < layout.markers.size(); ++mi) {
      const auto& spec = layout.markers[mi];
      const bool mouth =
          std::abs(spec.neutral_x) < 0.35 && spec.neutral_y > 0.5 && spec.neutral_y < 0.9;
      double limit = deviation;
      if (mouth) limit = (std::abs(spec.neutral_x) < 0.1 ? 0.2 : 0.35) * deviation;
      if (spec.neutral_y > 0.9) limit = 0.5 * deviation;  // chin
      if (mi == control) limit = 0.3 * deviation;
      const double angle = r.uniform(0.0, 2.0 * kPi);
      const double radius = limit * std::sqrt(r.uniform());
      double du = radius * std::cos(angle), dv = radius * std::sin(angle);
      if (mi == lower_lip) dv = std::clamp(dv, -0.02, 0.04);
      if (spec.neutral_y < -0.15) {
        // Brows stay above the eyes, and each brow's pieces in their order (inner, outer).
        dv = std::clamp(dv, -0.1, 0.08);
        du = std::clamp(du, -0.09, 0.09);
      }
      if (mi == control && hard) dv += 0.2;
      mu[mi] += du;
      mv[mi] += dv;
      Tape t;
      t.aspect = r.uniform(1.0, hard ? 2.6 : 2.0);
      const double a = r.uniform(0.0, kPi);
      t.cos_a = std::cos(a);
      t.sin_a = std::sin(a);
      t.area_scale = r.uniform(0.7, 1.4);
      tape.push_back(t);
    }
    // Teeth: a tape piece's area is about 10.8 sigma^2 (the pixels lifted by 64 or more).
    const double tape_area = 10.8 * sq(0.0105 * o.marker_size * s);
    const double luma_lo = hard ? 190.0 : 150.0, luma_hi = hard ? 245.0 : 225.0;
    for (int k = 0; k < 6; ++k) {
      upper_teeth.push_back({(k - 2.5) * 0.040, tape_area * r.uniform(0.7, 1.5),
                             r.uniform(luma_lo, luma_hi), r.uniform(-1.5, 1.5) * res});
    }
    for (int k = 0; k < 6; ++k) {
      lower_teeth.push_back({(k - 2.5) * 0.036, tape_area * r.uniform(0.5, 1.1),
                             r.uniform(luma_lo, luma_hi), r.uniform(-1.5, 1.5) * res});
    }
    lower_gap_px = r.uniform(10.0, 25.0) * res;
    tuck_open = r.uniform(0.12, 0.22);
    nose_glint_peak = hard ? r.uniform(225.0, 250.0) : r.uniform(170.0, 210.0);
    eye_glint_peak = hard ? 240.0 : 200.0;
    glint_phase = r.uniform(0.0, 2.0 * kPi);
    const double strength = hard ? 0.4 : 0.25;
    vignette.resize(static_cast<std::size_t>(W) * H);
    const double r2max = sq(0.5 * W) + sq(0.5 * H);
    for (int j = 0; j < H; ++j) {
      for (int i = 0; i < W; ++i) {
        const double r2 = (sq(i + 0.5 - 0.5 * W) + sq(j + 0.5 - 0.5 * H)) / r2max;
        vignette[static_cast<std::size_t>(j) * W + i] =
            static_cast<std::uint16_t>(std::lround(256.0 * (1.0 - strength * r2)));
      }
    }
  }

  // The script's face, with the jaw held a little open around lower-lip tucks (hazards).
  Expression expressionAt(double t) const {
    Expression e = script.at(t);
    if (!hz) return e;
    double hold = 0.0;
    for (const TimeSpan& span : script.lowerLipHidden()) {
      if (span.start_s > t + 0.2) break;
      hold = std::max(hold, std::min(smoothstep((t - span.start_s + 0.12) / 0.12),
                                     smoothstep((span.end_s + 0.12 - t) / 0.12)));
    }
    e.jaw_open = std::max(e.jaw_open, tuck_open * hold);
    return e;
  }

  // Coverage (0..1) of a soft-edged rotated rectangle at local offset (lx, ly).
  static double rectCoverage(double lx, double ly, double hw, double hh, double soft) {
    return smoothstep((hw - std::abs(lx) + soft) / (2.0 * soft)) *
           smoothstep((hh - std::abs(ly) + soft) / (2.0 * soft));
  }

  // Rectangular tape smeared over `centres` (added, like a blob); returns the pixels lifted by at
  // least 64 levels.
  int addRect(cv::Mat& frame, const std::vector<cv::Point2d>& centres, double hw, double hh,
              double cos_a, double sin_a, double peak) {
    const double soft = 0.9 * std::max(1.0, res);
    double min_x = 1e18, min_y = 1e18, max_x = -1e18, max_y = -1e18;
    for (const auto& c : centres) {
      min_x = std::min(min_x, c.x);
      max_x = std::max(max_x, c.x);
      min_y = std::min(min_y, c.y);
      max_y = std::max(max_y, c.y);
    }
    const double reach = std::hypot(hw, hh) + 2.0 * soft + 1.0;
    const int i0 = std::max(0, static_cast<int>(std::floor(min_x - reach)));
    const int i1 = std::min(W - 1, static_cast<int>(std::ceil(max_x + reach)));
    const int j0 = std::max(0, static_cast<int>(std::floor(min_y - reach)));
    const int j1 = std::min(H - 1, static_cast<int>(std::ceil(max_y + reach)));
    int area = 0;
    const double share = peak / static_cast<double>(centres.size());
    for (int j = j0; j <= j1; ++j) {
      auto* p = frame.ptr<std::uint8_t>(j);
      for (int i = i0; i <= i1; ++i) {
        double add = 0.0;
        for (const auto& c : centres) {
          const double dx = i + 0.5 - c.x, dy = j + 0.5 - c.y;
          add += rectCoverage(cos_a * dx + sin_a * dy, -sin_a * dx + cos_a * dy, hw, hh, soft);
        }
        add *= share;
        if (additive_gain) add *= additive_gain[static_cast<std::size_t>(j) * W + i] / 256.0;
        if (add >= 64.0) ++area;
        if (add < 0.5) continue;
        p[i] = static_cast<std::uint8_t>(std::min(255L, p[i] + std::lround(add)));
      }
    }
    return area;
  }

  // An opaque soft rectangle (a tooth) blended toward `luma` by `alpha`.
  void paintRect(cv::Mat& frame, cv::Point2d c, double hw, double hh, double cos_a, double sin_a,
                 double luma, double alpha) {
    if (alpha <= 0.0) return;
    const double soft = 1.2 * std::max(1.0, res);
    const double reach = std::hypot(hw, hh) + 2.0 * soft + 1.0;
    const int i0 = std::max(0, static_cast<int>(std::floor(c.x - reach)));
    const int i1 = std::min(W - 1, static_cast<int>(std::ceil(c.x + reach)));
    const int j0 = std::max(0, static_cast<int>(std::floor(c.y - reach)));
    const int j1 = std::min(H - 1, static_cast<int>(std::ceil(c.y + reach)));
    for (int j = j0; j <= j1; ++j) {
      auto* p = frame.ptr<std::uint8_t>(j);
      for (int i = i0; i <= i1; ++i) {
        const double dx = i + 0.5 - c.x, dy = j + 0.5 - c.y;
        const double cov =
            alpha * rectCoverage(cos_a * dx + sin_a * dy, -sin_a * dx + cos_a * dy, hw, hh, soft);
        if (cov <= 0.002) continue;
        p[i] = static_cast<std::uint8_t>(std::lround(p[i] + (luma - p[i]) * cov));
      }
    }
  }

  // The teeth as rows of separate blobs (hazards): the upper row fixed to the skull under the
  // upper lip, the lower row riding on the jaw lower_gap_px above the lower-lip tape.
  void drawTeeth(cv::Mat& frame, const Expression& e, const Similarity& w, double open_px) {
    const double up_x = w.sin_a, up_y = -w.cos_a;  // the face's up in the image
    const double light = std::sqrt(lightAt(cx, cy + 0.7 * s));
    const double upper_alpha =
        e.lower_lip_hidden ? 1.0 : smoothstep((open_px - 2.0 * res) / (8.0 * res));
    const double lower_alpha =
        e.lower_lip_hidden ? 1.0 : smoothstep((open_px - 6.0 * res) / (10.0 * res));
    const double pitch_px = 0.038 * s * w.scale;
    for (const Tooth& tooth : upper_teeth) {
      double bx, by, x, y;
      faceToBase(tooth.u, 0.725, bx, by);
      w.apply(bx, by, x, y);
      const double hw = 0.39 * pitch_px;
      const double hh = tooth.area / (4.0 * hw);
      paintRect(frame, {x + up_x * tooth.jitter, y + up_y * tooth.jitter}, hw, hh, w.cos_a, w.sin_a,
                tooth.luma * light, upper_alpha);
    }
    const double lip_u = mu.empty() ? 0.0 : mu[lower_lip];
    const double lip_v = mv.empty() ? 0.78 : mv[lower_lip];
    for (const Tooth& tooth : lower_teeth) {
      double x, y;
      facePoint(lip_u + tooth.u, lip_v, e, w, x, y);
      const double lift = lower_gap_px * w.scale + tooth.jitter;
      const double hw = 0.39 * pitch_px * 0.95;
      const double hh = tooth.area / (4.0 * hw);
      paintRect(frame, {x + up_x * lift, y + up_y * lift}, hw, hh, w.cos_a, w.sin_a,
                tooth.luma * light, lower_alpha);
    }
  }

  // The face at rest, without wobble: shading, texture, nose, eye sockets, eyes.
  void renderBase(std::uint64_t texture_seed) {
    base.create(H, W, CV_8UC1);
    chroma_u.assign(static_cast<std::size_t>(W / 2) * (H / 2), 128);
    chroma_v.assign(chroma_u.size(), 128);
    std::vector<float> skin(static_cast<std::size_t>(W) * H, 0.0f);
    for (int j = 0; j < H; ++j) {
      auto* row = base.ptr<std::uint8_t>(j);
      const double y = j + 0.5;
      const double v = (y - cy) / s;
      for (int i = 0; i < W; ++i) {
        const double x = i + 0.5;
        const double u = (x - cx) / s;
        // Head outline: an egg, narrower toward the chin.
        const double vc = v - 0.25;
        const double a = vc < 0.0 ? 0.78 : 0.78 * (1.0 - 0.28 * sq(vc / 0.85));
        const double b = vc < 0.0 ? 0.95 : 0.85;
        const double r2 = sq(u / a) + sq(vc / b);
        double luma = 9.0 + 4.0 * valueNoise(x / (40.0 * res), y / (40.0 * res), texture_seed ^ 7);
        if (r2 < 1.05) {
          const double inside = smoothstep((1.0 - r2) / 0.04);
          const double z = std::sqrt(std::max(0.0, 1.0 - std::min(r2, 1.0)));
          double shade = 0.22 + 0.78 * std::pow(z, 0.6);
          // Nose: a ridge and a tip nearer the light, nostrils in shadow, darker sides.
          const double ridge = std::exp(-sq(u / 0.045)) * smoothstep((v - 0.08) / 0.1) *
                               smoothstep((0.42 - v) / 0.06);
          shade *= 1.0 + 0.12 * ridge;
          shade *= 1.0 + 0.18 * std::exp(-(sq(u / 0.07) + sq((v - 0.39) / 0.06)));
          shade *= 1.0 - 0.10 * std::exp(-sq((std::abs(u) - 0.11) / 0.04)) *
                             smoothstep((v - 0.12) / 0.1) * smoothstep((0.45 - v) / 0.05);
          shade *=
              1.0 - 0.55 * std::exp(-(sq((std::abs(u) - 0.065) / 0.03) + sq((v - 0.46) / 0.017)));
          shade *= 1.0 + 0.06 * std::exp(-(sq((std::abs(u) - 0.45) / 0.12) + sq((v - 0.22) / 0.1)));
          // Eye sockets.
          shade *=
              1.0 - 0.2 * std::exp(-(sq((std::abs(u) - kEyeU) / 0.16) + sq((v - kEyeV) / 0.09)));
          // Skin: blotches and pores.
          const double blotch = valueNoise(u / 0.12, v / 0.12, texture_seed) - 0.5;
          const double pores = valueNoise(u / 0.012, v / 0.012, texture_seed ^ 0x55) - 0.5;
          shade *= 1.0 + 0.14 * blotch + 0.08 * pores;
          double face = o.face_luma * shade;
          // Eyes: sclera, iris, pupil.
          const double eu = (std::abs(u) - kEyeU) / kEyeHalfWidth;
          const double ev = (v - kEyeV) / kEyeHalfHeight;
          const double almond = sq(eu) + sq(ev / (1.0 - 0.35 * sq(eu)));
          if (almond < 1.0) {
            const double ir = std::hypot(std::abs(u) - kEyeU, v - kEyeV) / kIrisRadius;
            double eye = 0.9 * o.face_luma;
            if (ir < 1.0) eye = ir < 0.4 ? 8.0 : 20.0;
            const double edge = smoothstep((1.0 - almond) / 0.15);
            face = face + (eye - face) * edge;
          }
          luma = luma + (face - luma) * inside;
          skin[static_cast<std::size_t>(j) * W + i] = static_cast<float>(inside);
        }
        luma *= lightAt(x, y);
        row[i] = static_cast<std::uint8_t>(std::clamp(std::lround(luma), 0L, 255L));
      }
    }
    for (int j = 0; j < H / 2; ++j) {
      for (int i = 0; i < W / 2; ++i) {
        // The tint is static: cover where the chin can drop to when the jaw opens.
        double alpha = skin[static_cast<std::size_t>(2 * j) * W + 2 * i];
        if ((2 * j + 0.5 - cy) / s > 0.62) {
          const int up = std::max(0, 2 * j - static_cast<int>(kJawTravel * s));
          alpha =
              std::max(alpha, static_cast<double>(skin[static_cast<std::size_t>(up) * W + 2 * i]));
        }
        chroma_u[static_cast<std::size_t>(j) * (W / 2) + i] =
            static_cast<std::uint8_t>(std::lround(128.0 - 7.0 * alpha));
        chroma_v[static_cast<std::size_t>(j) * (W / 2) + i] =
            static_cast<std::uint8_t>(std::lround(128.0 + 11.0 * alpha));
      }
    }
    skin_lid_luma = 0.75 * o.face_luma * lightAt(cx, cy);
  }

  // The base with everything below the mouth dropped by the jaw (rows move down; the same
  // jawWeight the markers use).
  void stretchJaw(double jaw_open) {
    base.copyTo(stretched);
    if (jaw_open <= 0.0) return;
    const int first_row = std::max(0, static_cast<int>(std::floor(cy + s * 0.62)));
    for (int j = first_row; j < H; ++j) {
      const double v_out = (j + 0.5 - cy) / s;
      // Solve v + travel * jawWeight(v) = v_out (monotonic) by bisection.
      double lo = v_out - kJawTravel * jaw_open - 1e-3;
      double hi = v_out + 1e-3;
      for (int k = 0; k < 30; ++k) {
        const double mid = 0.5 * (lo + hi);
        if (mid + kJawTravel * jaw_open * jawWeight(mid) < v_out)
          lo = mid;
        else
          hi = mid;
      }
      const double src = cy + s * 0.5 * (lo + hi) - 0.5;  // source row, index coordinates
      const int r0 = std::clamp(static_cast<int>(std::floor(src)), 0, H - 1);
      const int r1 = std::min(r0 + 1, H - 1);
      const int f =
          std::clamp(static_cast<int>(std::lround((src - std::floor(src)) * 256.0)), 0, 256);
      const auto* a = base.ptr<std::uint8_t>(r0);
      const auto* b = base.ptr<std::uint8_t>(r1);
      auto* out = stretched.ptr<std::uint8_t>(j);
      for (int i = 0; i < W; ++i)
        out[i] = static_cast<std::uint8_t>((a[i] * (256 - f) + b[i] * f + 128) >> 8);
    }
  }

  // Alpha-blends `value` (or darkens by `factor` when value < 0) through the mask drawn by
  // `draw` inside `box` (image coordinates).
  template <typename Draw>
  void blend(cv::Mat& frame, cv::Rect box, double value, double factor, Draw draw) {
    box &= cv::Rect(0, 0, W, H);
    if (box.width <= 0 || box.height <= 0) return;
    mask.create(box.height, box.width, CV_8UC1);
    mask.setTo(0);
    draw(mask, box.tl());
    for (int j = 0; j < box.height; ++j) {
      const auto* m = mask.ptr<std::uint8_t>(j);
      auto* p = frame.ptr<std::uint8_t>(box.y + j) + box.x;
      for (int i = 0; i < box.width; ++i) {
        if (m[i] == 0) continue;
        const double alpha = m[i] / 255.0;
        const double target = value >= 0.0 ? value : p[i] * factor;
        p[i] = static_cast<std::uint8_t>(std::lround(p[i] + (target - p[i]) * alpha));
      }
    }
  }

  static constexpr int kShift = 4;  // sub-pixel bits for OpenCV drawing
  static cv::Point fixedPoint(double x, double y, cv::Point origin) {
    // OpenCV draws in index coordinates (pixel centres at integers).
    return cv::Point(static_cast<int>(std::lround((x - 0.5 - origin.x) * (1 << kShift))),
                     static_cast<int>(std::lround((y - 0.5 - origin.y) * (1 << kShift))));
  }

  void drawFeatures(cv::Mat& frame, const Expression& e, const Similarity& w) {
    constexpr int kPoints = 17;
    std::vector<cv::Point2d> upper_outer, upper_inner, lower_inner, lower_outer;
    for (int k = 0; k < kPoints; ++k) {
      const double tau = -1.0 + 2.0 * k / (kPoints - 1);
      const double u = 0.26 * tau;
      const double bow = 1.0 - tau * tau;
      // Each lip edge follows its lip marker in the middle and the corner at the ends.
      const double up_anchor = 0.68 - 0.10 * bow;
      const double low_anchor = 0.68 + 0.10 * bow;
      const FacePointMotion mu = faceDisplacement(u, up_anchor, e);
      const FacePointMotion ml = faceDisplacement(u, low_anchor, e);
      auto point = [&](double du, double dv, double v) {
        double bx, by, x, y;
        faceToBase(u * 1.0 + du, v + dv, bx, by);
        w.apply(bx, by, x, y);
        return cv::Point2d(x, y);
      };
      upper_outer.push_back(point(mu.du, mu.dv, 0.68 - 0.135 * bow));
      upper_inner.push_back(point(mu.du, mu.dv, 0.68 + 0.025 * bow));
      lower_inner.push_back(point(ml.du, ml.dv, 0.68 + 0.025 * bow));
      lower_outer.push_back(point(ml.du, ml.dv, 0.68 + 0.15 * bow));
    }
    cv::Rect mouth_box = boxOf(upper_outer) | boxOf(lower_outer);
    mouth_box.x -= 4;
    mouth_box.y -= 4;
    mouth_box.width += 8;
    mouth_box.height += 8;

    auto polygon = [](const std::vector<cv::Point2d>& a, const std::vector<cv::Point2d>& b,
                      cv::Point origin) {
      std::vector<cv::Point> points;
      for (const auto& p : a) points.push_back(fixedPoint(p.x, p.y, origin));
      for (auto it = b.rbegin(); it != b.rend(); ++it)
        points.push_back(fixedPoint(it->x, it->y, origin));
      return points;
    };
    // Lips, a little darker than skin. Tucked: the upper lip covers the lower one.
    if (e.lower_lip_hidden) {
      std::vector<cv::Point2d> covered = lower_outer;
      blend(frame, mouth_box, -1.0, 0.86, [&](cv::Mat& m, cv::Point origin) {
        std::vector<std::vector<cv::Point>> p{polygon(upper_outer, covered, origin)};
        cv::fillPoly(m, p, 255, cv::LINE_AA, kShift);
      });
      blend(frame, mouth_box, -1.0, 0.5, [&](cv::Mat& m, cv::Point origin) {
        std::vector<cv::Point> line;
        for (std::size_t k = 0; k < lower_inner.size(); ++k) {
          const auto p = lower_inner[k] * 0.35 + lower_outer[k] * 0.65;
          line.push_back(fixedPoint(p.x, p.y, origin));
        }
        cv::polylines(m, line, false, 255, std::max(1, static_cast<int>(std::lround(2 * res))),
                      cv::LINE_AA, kShift);
      });
      if (hz) drawTeeth(frame, e, w, 0.0);
    } else {
      blend(frame, mouth_box, -1.0, 0.86, [&](cv::Mat& m, cv::Point origin) {
        std::vector<std::vector<cv::Point>> p{polygon(upper_outer, upper_inner, origin),
                                              polygon(lower_inner, lower_outer, origin)};
        cv::fillPoly(m, p, 255, cv::LINE_AA, kShift);
      });
      // The opening, dark, with the teeth lit by the phone's light.
      const double open_px = lower_inner[kPoints / 2].y - upper_inner[kPoints / 2].y;
      if (hz) {
        if (open_px > 0.8) {
          blend(frame, mouth_box, 10.0, 0.0, [&](cv::Mat& m, cv::Point origin) {
            std::vector<std::vector<cv::Point>> p{polygon(upper_inner, lower_inner, origin)};
            cv::fillPoly(m, p, 255, cv::LINE_AA, kShift);
          });
        }
        drawTeeth(frame, e, w, open_px);
      } else if (open_px > 0.8) {
        blend(frame, mouth_box, 10.0, 0.0, [&](cv::Mat& m, cv::Point origin) {
          std::vector<std::vector<cv::Point>> p{polygon(upper_inner, lower_inner, origin)};
          cv::fillPoly(m, p, 255, cv::LINE_AA, kShift);
        });
        const double lower_teeth = std::min(0.035 * s, 0.45 * open_px);
        const double upper_teeth = std::min(0.045 * s, 0.4 * open_px);
        const double teeth_luma = std::min(200.0, 2.4 * o.face_luma) * lightAt(cx, cy + 0.7 * s);
        if (lower_teeth > 1.0) {
          blend(frame, mouth_box, teeth_luma, 0.0, [&](cv::Mat& m, cv::Point origin) {
            std::vector<cv::Point2d> bottom, top;
            for (int k = 3; k < kPoints - 3; ++k) {
              bottom.push_back(lower_inner[k] + cv::Point2d(0, -0.15 * lower_teeth));
              top.push_back(lower_inner[k] + cv::Point2d(0, -lower_teeth));
            }
            std::vector<std::vector<cv::Point>> p{polygon(top, bottom, origin)};
            cv::fillPoly(m, p, 255, cv::LINE_AA, kShift);
            top.clear();
            bottom.clear();
            for (int k = 2; k < kPoints - 2; ++k) {
              top.push_back(upper_inner[k] + cv::Point2d(0, 0.1 * upper_teeth));
              bottom.push_back(upper_inner[k] + cv::Point2d(0, upper_teeth));
            }
            p = {polygon(top, bottom, origin)};
            cv::fillPoly(m, p, 255, cv::LINE_AA, kShift);
          });
          // Gaps between the teeth.
          blend(frame, mouth_box, -1.0, 0.55, [&](cv::Mat& m, cv::Point origin) {
            for (int k = 4; k < kPoints - 4; k += 2) {
              const auto a = upper_inner[k];
              const auto b = lower_inner[k];
              cv::line(m, fixedPoint(a.x, a.y, origin), fixedPoint(b.x, b.y, origin), 255, 1,
                       cv::LINE_AA, kShift);
            }
          });
        }
      }
    }

    // Brows: a darker band of hair just above the brow markers' line.
    for (double side : {-1.0, 1.0}) {
      std::vector<cv::Point2d> line;
      for (int k = 0; k <= 8; ++k) {
        const double au = 0.12 + 0.54 * k / 8.0;
        const double av = -0.30 + (au - 0.22) * (0.04 / 0.28);
        const FacePointMotion m = faceDisplacement(side * au, av, e);
        double bx, by, x, y;
        faceToBase(side * au + m.du, av - 0.075 + m.dv, bx, by);
        w.apply(bx, by, x, y);
        line.emplace_back(x, y);
      }
      cv::Rect box = boxOf(line);
      const int thick = std::max(2, static_cast<int>(std::lround(0.03 * s)));
      box.x -= thick;
      box.y -= thick;
      box.width += 2 * thick;
      box.height += 2 * thick;
      blend(frame, box, -1.0, 0.6, [&](cv::Mat& m, cv::Point origin) {
        std::vector<cv::Point> points;
        for (const auto& p : line) points.push_back(fixedPoint(p.x, p.y, origin));
        cv::polylines(m, points, false, 255, thick, cv::LINE_AA, kShift);
      });
    }

    // Blinks: the lid comes down over the eye.
    if (e.blink > 0.02) {
      for (double side : {-1.0, 1.0}) {
        std::vector<cv::Point2d> top, bottom;
        for (int k = 0; k <= 12; ++k) {
          const double eu = -1.05 + 2.1 * k / 12.0;
          const double arc = std::sqrt(std::max(0.0, 1.0 - eu * eu)) * kEyeHalfHeight * 1.15;
          double bx, by, x, y;
          faceToBase(side * kEyeU + eu * kEyeHalfWidth, kEyeV - arc, bx, by);
          w.apply(bx, by, x, y);
          top.emplace_back(x, y);
          faceToBase(side * kEyeU + eu * kEyeHalfWidth, kEyeV - arc + 2.0 * arc * e.blink, bx, by);
          w.apply(bx, by, x, y);
          bottom.emplace_back(x, y);
        }
        cv::Rect box = boxOf(top) | boxOf(bottom);
        box.x -= 2;
        box.y -= 2;
        box.width += 4;
        box.height += 4;
        blend(frame, box, skin_lid_luma, 0.0, [&](cv::Mat& m, cv::Point origin) {
          std::vector<std::vector<cv::Point>> p{polygon(top, bottom, origin)};
          cv::fillPoly(m, p, 255, cv::LINE_AA, kShift);
        });
      }
    }
  }

  // Adds a Gaussian blob smeared over `centres` (equal weights); returns the pixels it lifts by
  // at least 64 levels.
  int addBlob(cv::Mat& frame, const std::vector<cv::Point2d>& centres, double sigma_px,
              double peak) {
    double min_x = 1e18, min_y = 1e18, max_x = -1e18, max_y = -1e18;
    for (const auto& c : centres) {
      min_x = std::min(min_x, c.x);
      max_x = std::max(max_x, c.x);
      min_y = std::min(min_y, c.y);
      max_y = std::max(max_y, c.y);
    }
    const double reach = 4.5 * sigma_px + 1.0;
    const int i0 = std::max(0, static_cast<int>(std::floor(min_x - reach)));
    const int i1 = std::min(W - 1, static_cast<int>(std::ceil(max_x + reach)));
    const int j0 = std::max(0, static_cast<int>(std::floor(min_y - reach)));
    const int j1 = std::min(H - 1, static_cast<int>(std::ceil(max_y + reach)));
    if (i0 > i1 || j0 > j1) return 0;
    const int bw = i1 - i0 + 1;
    const int bh = j1 - j0 + 1;
    const std::size_t n = centres.size();
    std::vector<double> gx(n * bw), gy(n * bh);
    const double k = -0.5 / (sigma_px * sigma_px);
    const double amplitude = peak / static_cast<double>(n);
    for (std::size_t c = 0; c < n; ++c) {
      for (int i = 0; i < bw; ++i) gx[c * bw + i] = std::exp(k * sq(i0 + i + 0.5 - centres[c].x));
      for (int j = 0; j < bh; ++j)
        gy[c * bh + j] = amplitude * std::exp(k * sq(j0 + j + 0.5 - centres[c].y));
    }
    int area = 0;
    for (int j = 0; j < bh; ++j) {
      auto* p = frame.ptr<std::uint8_t>(j0 + j) + i0;
      for (int i = 0; i < bw; ++i) {
        double add = 0.0;
        for (std::size_t c = 0; c < n; ++c) add += gx[c * bw + i] * gy[c * bh + j];
        if (additive_gain) {
          add *= additive_gain[static_cast<std::size_t>(j0 + j) * W + i0 + i] / 256.0;
        }
        if (add >= 64.0) ++area;
        if (add < 0.5) continue;
        p[i] = static_cast<std::uint8_t>(std::min(255L, p[i] + std::lround(add)));
      }
    }
    return area;
  }

  void render(double t, std::int64_t frame_index, std::uint8_t* luma,
              std::vector<MarkerTruth>& truth) {
    const Expression e = expressionAt(t);
    const Similarity w = wobbleAt(t);
    stretchJaw(e.jaw_open);
    cv::Mat frame(H, W, CV_8UC1, luma);
    // Wobble: warpAffine works in index coordinates (centres at integers); ours have +0.5.
    const double a = w.scale * w.cos_a, b = -w.scale * w.sin_a;
    const double c = w.scale * w.sin_a, d = w.scale * w.cos_a;
    double tx, ty;
    w.apply(0.5, 0.5, tx, ty);
    cv::Mat m = (cv::Mat_<double>(2, 3) << a, b, tx - 0.5, c, d, ty - 0.5);
    cv::warpAffine(stretched, frame, m, frame.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);

    drawFeatures(frame, e, w);
    if (hz) {
      // Vignetting (hazards) acts on the light before the sensor clips it: the scene so far
      // (skin, teeth; all under 255) is dimmed here, and every bright spot added below (glints,
      // tape) is dimmed by the same factor before its sum clips at 255, so a bright tape piece
      // near the image's edge still shows a flat saturated plateau, as real overexposed tape does.
      const std::size_t total = static_cast<std::size_t>(W) * H;
      for (std::size_t p = 0; p < total; ++p) {
        luma[p] = static_cast<std::uint8_t>((luma[p] * vignette[p] + 128) >> 8);
      }
      additive_gain = vignette.data();
    }

    // Glints on the eyes (not markers: no truth). Small ones always, a bigger one at times.
    if (e.blink < 0.5) {
      bool big = false;
      for (const TimeSpan& g : script.bigGlints()) big = big || g.contains(t);
      for (double side : {-1.0, 1.0}) {
        const double gaze = 0.006 * std::sin(2.0 * kPi * 0.23 * t + side);
        double bx, by, x, y;
        faceToBase(side * kEyeU + 0.012 + gaze, kEyeV - 0.01, bx, by);
        w.apply(bx, by, x, y);
        addBlob(frame, {cv::Point2d(x, y)}, 0.0024 * s, 160.0);
        if (big && side > 0.0) {
          faceToBase(side * kEyeU - 0.03, kEyeV + 0.005, bx, by);
          w.apply(bx, by, x, y);
          addBlob(frame, {cv::Point2d(x, y)}, 0.006 * s, 200.0);
        }
      }
    }

    // Markers, smeared over the exposure.
    const double exposure_s = o.exposure_ms / 1000.0;
    const std::size_t count = layout.markers.size();
    truth.assign(count, MarkerTruth{});
    int samples = 1;
    if (exposure_s > 0.0) {
      const Expression e0 = expressionAt(t - 0.5 * exposure_s);
      const Expression e1 = expressionAt(t + 0.5 * exposure_s);
      const Similarity w0 = wobbleAt(t - 0.5 * exposure_s);
      const Similarity w1 = wobbleAt(t + 0.5 * exposure_s);
      double longest = 0.0;
      for (std::size_t mi = 0; mi < count; ++mi) {
        double x0, y0, x1, y1;
        facePoint(mu[mi], mv[mi], e0, w0, x0, y0);
        facePoint(mu[mi], mv[mi], e1, w1, x1, y1);
        longest = std::max(longest, std::hypot(x1 - x0, y1 - y0) / (marker_sigma_units[mi] * s));
      }
      samples = std::clamp(static_cast<int>(std::ceil(longest / 0.4)), 1, 24);
    }
    std::vector<std::vector<cv::Point2d>> centres(count);
    for (int k = 0; k < samples; ++k) {
      const double tk = samples == 1 ? t : t - 0.5 * exposure_s + exposure_s * (k + 0.5) / samples;
      const Expression ek = samples == 1 ? e : expressionAt(tk);
      const Similarity wk = samples == 1 ? w : wobbleAt(tk);
      for (std::size_t mi = 0; mi < count; ++mi) {
        double x, y;
        facePoint(mu[mi], mv[mi], ek, wk, x, y);
        centres[mi].emplace_back(x, y);
      }
    }
    for (std::size_t mi = 0; mi < count; ++mi) {
      const auto& spec = layout.markers[mi];
      MarkerTruth& mt = truth[mi];
      for (const auto& p : centres[mi]) {
        mt.x += p.x;
        mt.y += p.y;
      }
      mt.x /= static_cast<double>(centres[mi].size());
      mt.y /= static_cast<double>(centres[mi].size());
      const bool is_lower_lip = spec.id == "lip_lower" || (std::abs(spec.neutral_x) < 0.08 &&
                                                           std::abs(spec.neutral_y - 0.78) < 0.05);
      if (e.lower_lip_hidden && is_lower_lip) {
        mt.hidden = true;
        continue;
      }
      const FacePointMotion motion = faceDisplacement(mu[mi], mv[mi], e);
      const double sigma_px = marker_sigma_units[mi] * s * w.scale * std::max(0.4, motion.size);
      const double peak = o.marker_gain * 255.0 * std::sqrt(lightAt(mt.x, mt.y));
      if (hz) {
        const Tape& shape = tape[mi];
        const double area = 10.8 * sigma_px * sigma_px * shape.area_scale;
        const double hw = 0.5 * std::sqrt(area * shape.aspect);
        const double hh = 0.5 * std::sqrt(area / shape.aspect);
        // The piece turns with the helmet's roll.
        const double ca = shape.cos_a * w.cos_a - shape.sin_a * w.sin_a;
        const double sa = shape.sin_a * w.cos_a + shape.cos_a * w.sin_a;
        mt.area_px2 = addRect(frame, centres[mi], hw, hh, ca, sa, peak);
      } else {
        mt.area_px2 = addBlob(frame, centres[mi], sigma_px, peak);
      }
    }

    if (hz) {
      // A shiny nose tip about 20 px (at 720p) beside the control marker, flickering as the
      // helmet moves; brighter eye glints.
      const double flicker = 0.75 + 0.25 * std::sin(2.0 * kPi * 0.37 * t + glint_phase);
      double bx, by, x, y;
      faceToBase(mu[control] + 0.035, mv[control] + 0.045, bx, by);
      w.apply(bx, by, x, y);
      addBlob(frame, {cv::Point2d(x, y)}, 0.008 * s, nose_glint_peak * flicker);
      if (e.blink < 0.5) {
        for (double side : {-1.0, 1.0}) {
          faceToBase(side * (kEyeU - 0.02), kEyeV - 0.012, bx, by);
          w.apply(bx, by, x, y);
          addBlob(frame, {cv::Point2d(x, y)}, 0.0045 * s, eye_glint_peak * flicker);
        }
      }
      additive_gain = nullptr;
    }

    // Sensor noise.
    if (o.noise_luma > 0.0) {
      // The pattern depends on the frame index only, so any frame renders the same alone.
      const auto offset =
          static_cast<std::size_t>(latticeHash(frame_index, 17, o.seed ^ 0xA5A5A5A5ull) * 8192.0);
      const std::int8_t* n = noise.data() + offset;
      const std::size_t total = static_cast<std::size_t>(W) * H;
      for (std::size_t p = 0; p < total; ++p) {
        const int value = luma[p] + n[p];
        luma[p] = static_cast<std::uint8_t>(value < 0 ? 0 : (value > 255 ? 255 : value));
      }
    }
  }
};

FaceRenderer::FaceRenderer(const FaceRenderOptions& options, const markers::MarkerLayout& layout,
                           const CaptureScript& script)
    : impl_(std::make_unique<Impl>(options, layout, script)) {
  throwIfInvalid(options.validate(), "synthetic face");
  throwIfInvalid(layout.validate(), "marker layout '" + layout.name + "'");
  impl_->setup();
}

FaceRenderer::~FaceRenderer() = default;

void FaceRenderer::render(double t_s, std::int64_t frame_index, std::uint8_t* luma,
                          std::vector<MarkerTruth>& truth) {
  impl_->render(t_s, frame_index, luma, truth);
}

const std::vector<std::uint8_t>& FaceRenderer::chromaU() const { return impl_->chroma_u; }
const std::vector<std::uint8_t>& FaceRenderer::chromaV() const { return impl_->chroma_v; }
const FaceRenderOptions& FaceRenderer::options() const { return impl_->o; }
double FaceRenderer::pixelsPerFaceUnit() const { return impl_->s; }

}  // namespace ilme::synth
