#include "ilme/sensors/fusion.hpp"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>

#include "ilme/model/csv.hpp"

namespace ilme::sensors {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// exp of a rotation vector.
glm::dquat quatExp(const glm::dvec3& r) {
  const double angle = glm::length(r);
  if (angle < 1e-12) return glm::normalize(glm::dquat(1.0, r.x / 2, r.y / 2, r.z / 2));
  return glm::angleAxis(angle, r / angle);
}

// First-order low-pass factor for a step dt with time constant tau.
double lowpassAlpha(double dt, double tau) { return tau <= 0 ? 1.0 : dt / (tau + dt); }

// A centred moving average over about 50 ms of a sampled signal (dt: its mean step, s).
std::vector<glm::dvec3> boxSmooth(const std::vector<glm::dvec3>& v, double dt) {
  const std::size_t n = v.size();
  const int half = std::max(1, static_cast<int>(std::lround(0.025 / dt)));
  std::vector<glm::dvec3> out(n, glm::dvec3(0.0)), sum(n + 1, glm::dvec3(0.0));
  for (std::size_t i = 0; i < n; ++i) sum[i + 1] = sum[i] + v[i];
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = i >= std::size_t(half) ? i - half : 0;
    const std::size_t hi = std::min(n, i + half + 1);
    out[i] = (sum[hi] - sum[lo]) / double(hi - lo);
  }
  return out;
}

glm::dvec3 clampLength(const glm::dvec3& v, double max) {
  const double n = glm::length(v);
  return n > max ? v * (max / n) : v;
}

}  // namespace

Status FusionOptions::validate() const {
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (!positive(tau_accel_s)) return Status::invalid("tau_accel_s must be positive seconds");
  if (!positive(tau_mag_s)) return Status::invalid("tau_mag_s must be positive seconds");
  if (!(accel_lowpass_s >= 0.0)) return Status::invalid("accel_lowpass_s must be 0 or more");
  if (!positive(accel_motion_ref_m_per_s2) || !(accel_motion_hold_s >= 0.0)) {
    return Status::invalid(
        "accel_motion_ref_m_per_s2 must be positive and accel_motion_hold_s 0 or more");
  }
  if (!(tau_accel_max_s >= tau_accel_s)) {
    return Status::invalid("tau_accel_max_s must be at least tau_accel_s");
  }
  if (!positive(rest_spike_m_per_s2) || !(rest_spike_max_s >= 0.0) || !(report_span_s >= 0.0)) {
    return Status::invalid(
        "rest_spike_m_per_s2 must be positive, rest_spike_max_s and report_span_s 0 or more");
  }
  if (!(mag_offset_min_ut >= 0.0)) return Status::invalid("mag_offset_min_ut must be 0 or more");
  if (!(mag_norm_tolerance > 0.0 && mag_dip_tolerance_deg > 0.0)) {
    return Status::invalid("magnetic tolerances must be positive");
  }
  if (!(rest_gyro_deg_per_s > 0 && rest_accel_m_per_s2 > 0 && rest_min_s >= 0 &&
        bias_gain_motion >= 0 && max_bias_deg_per_s >= 0)) {
    return Status::invalid("rest detection and bias settings must be positive");
  }
  if (!(std::abs(gyro_delay_s) <= 0.1)) {
    return Status::invalid(
        "gyro_delay_s must be within +-0.1 s (a gyroscope's filter delay is "
        "a few ms)");
  }
  return Status::ok();
}

std::string FusionDiagnostics::brief() const {
  const double deg = 180.0 / kPi;
  std::string offset;
  if (mag_offset_applied) {
    offset = ", magnetometer offset (" + formatFixed(mag_offset_ut.x, 2) + ", " +
             formatFixed(mag_offset_ut.y, 2) + ", " + formatFixed(mag_offset_ut.z, 2) +
             ") uT removed";
  }
  return std::string(used_magnetometer ? "imu9" : "imu6") + ": " + std::to_string(samples) +
         " samples, accelerometer ignored on " + std::to_string(accel_rejected) +
         ", magnetometer ignored on " + std::to_string(mag_rejected) + ", at rest " +
         std::to_string(rest_samples) + ", gyro bias (" +
         formatFixed(gyro_bias_rad_per_s.x * deg, 3) + ", " +
         formatFixed(gyro_bias_rad_per_s.y * deg, 3) + ", " +
         formatFixed(gyro_bias_rad_per_s.z * deg, 3) + ") deg/s" + offset +
         (mag_lag_s != 0.0
              ? ", magnetometer lag " + formatFixed(mag_lag_s * 1e3, 1) + " ms cancelled"
              : std::string());
}

glm::dquat orientationFromGravity(const glm::dvec3& accel, const glm::dvec3* mag) {
  const glm::dvec3 up = glm::normalize(accel);
  glm::dvec3 east;
  if (mag && glm::length(glm::cross(*mag, up)) > 1e-6) {
    east = glm::normalize(glm::cross(*mag, up));
  } else {
    // No north: the sensor's x axis (or y, if x is vertical) made horizontal is east.
    glm::dvec3 x(1, 0, 0);
    if (std::abs(glm::dot(x, up)) > 0.9) x = glm::dvec3(0, 1, 0);
    east = glm::normalize(x - up * glm::dot(x, up));
  }
  const glm::dvec3 north = glm::cross(up, east);
  // Rows of world_from_sensor are the world axes in sensor coordinates; glm is column-major.
  const glm::dmat3 sensor_from_world(east, north, up);
  return glm::normalize(glm::quat_cast(glm::transpose(sensor_from_world)));
}

OrientationFusion::OrientationFusion(const FusionOptions& options) : options_(options) {
  throwIfInvalid(options_.validate(), "fusion options");
  diag_.report_span_s = options_.report_span_s;
}

void OrientationFusion::reset(const glm::dquat& world_from_sensor, const glm::dvec3& bias) {
  q_ = glm::normalize(world_from_sensor);
  bias_ = bias;
  lp_ready_ = false;
  rest_time_s_ = 0.0;
  rest_gyro_sum_ = glm::dvec3(0.0), rest_count_ = 0;
  rest_recent_.clear();
  angular_accel_ = glm::dvec3(0.0), last_rate_ = glm::dvec3(0.0);
  spike_s_ = 0.0;
  accel_motion_m2_s4_ = 0.0;
  mag_disturbed_s_ = 0.0;
  accel_ignored_from_s_ = mag_ignored_from_s_ = -1.0;
}

void OrientationFusion::track(bool ignored, double time_s, double& from_s,
                              std::vector<TimeSpan>& spans) const {
  if (!ignored) {
    from_s = -1.0;
    return;
  }
  if (from_s < 0.0) from_s = time_s;
  if (time_s - from_s < options_.report_span_s) return;
  // The run is long enough to report: open its span, or stretch the one it already has.
  if (spans.empty() || spans.back().start_s != from_s) spans.push_back({from_s, time_s});
  spans.back().end_s = time_s;
}

void OrientationFusion::initialize(const glm::dvec3& accel, const glm::dvec3* mag) {
  reset(orientationFromGravity(accel, options_.use_magnetometer ? mag : nullptr), bias_);
}

void OrientationFusion::update(const ImuSample& s, double dt) {
  ++diag_.samples;
  dt = std::clamp(dt, 0.0, 0.2);

  // Rest detection on the raw gyroscope and accelerometer.
  if (s.has_gyro) {
    if (!lp_ready_) gyro_lp_ = s.gyro_rad_per_s;
    gyro_lp_ += (s.gyro_rad_per_s - gyro_lp_) * lowpassAlpha(dt, 0.1);
  }
  // A short accelerometer spike (a tap) neither breaks nor extends a still period; a long one
  // (the head carried or shaken without turning) is no rest.
  const bool spike =
      s.has_accel && lp_ready_ &&
      glm::length(s.accel_m_per_s2 - accel_lp_sensor_) > options_.rest_spike_m_per_s2;
  // Spike time over about the last second: taps add a few tens of ms each, a carried head most of
  // the second.
  spike_s_ = spike_s_ * (1.0 - lowpassAlpha(dt, 1.0)) + (spike ? dt : 0.0);
  const bool carried = spike_s_ > options_.rest_spike_max_s;
  if (spike && carried) accel_lp_sensor_ = s.accel_m_per_s2;  // follow it
  if (s.has_accel && !spike) {
    if (!lp_ready_) accel_lp_sensor_ = s.accel_m_per_s2;
    accel_lp_sensor_ += (s.accel_m_per_s2 - accel_lp_sensor_) * lowpassAlpha(dt, 0.5);
  }
  const bool steady =
      s.has_gyro && s.has_accel && glm::length(gyro_lp_) < options_.rest_gyro_deg_per_s * kDeg &&
      !carried &&
      (spike || glm::length(s.accel_m_per_s2 - accel_lp_sensor_) < options_.rest_accel_m_per_s2);
  rest_time_s_ = steady ? rest_time_s_ + dt : 0.0;
  // The bias is the mean rate over the still period, leaving out its first and last 0.5 s
  // (the head slowing down and starting again at rates below the rest threshold).
  clock_s_ += dt;
  if (steady) {
    if (rest_time_s_ == dt) rest_start_s_ = clock_s_;
    rest_recent_.emplace_back(clock_s_, s.gyro_rad_per_s);
    while (!rest_recent_.empty() && rest_recent_.front().first < clock_s_ - 0.5) {
      if (rest_recent_.front().first >= rest_start_s_ + 0.5) {
        rest_gyro_sum_ += rest_recent_.front().second, ++rest_count_;
      }
      rest_recent_.pop_front();
    }
  } else {
    rest_gyro_sum_ = glm::dvec3(0.0), rest_count_ = 0;
    rest_recent_.clear();
  }
  const bool rest = atRest();
  if (rest) {
    ++diag_.rest_samples;
    if (rest_count_ > 0) bias_ = rest_gyro_sum_ / double(rest_count_);
  }

  // Strapdown integration.
  const glm::dvec3 rate = s.gyro_rad_per_s - bias_;
  if (s.has_gyro) q_ = glm::normalize(q_ * quatExp(rate * dt));

  // Lever arm: the sensor's own linear acceleration as it swings about the rotation centre.
  glm::dvec3 accel = s.accel_m_per_s2;
  if (s.has_gyro && glm::length(options_.lever_arm_m) > 0.0) {
    if (lp_ready_ && dt > 0.0) {
      angular_accel_ += ((rate - last_rate_) / dt - angular_accel_) * lowpassAlpha(dt, 0.02);
    }
    last_rate_ = rate;
    const glm::dvec3& r = options_.lever_arm_m;
    accel -= glm::cross(angular_accel_, r) + glm::cross(rate, glm::cross(rate, r));
  }

  // Tilt. f is the specific force in the world frame as the gyroscope has turned it: gravity
  // (straight up, g) plus the head's linear acceleration, both seen through the estimate's tilt
  // error. The correction turns "up" toward f by (f x z) / g per time constant: linear in f, so
  // the linear accelerations of any motion that ends where it can (a bounded velocity) average
  // out over the time constant instead of being selected by magnitude.
  const double time_s = s.time_us * 1e-6;
  if (s.has_accel) {
    const glm::dvec3 up(0.0, 0.0, 1.0);
    const glm::dvec3 f_world = q_ * accel;
    const glm::dvec3 linear = f_world - up * kStandardGravity;
    // The motion level: the peak of |linear|^2, held for accel_motion_hold_s.
    const double linear2 = glm::dot(linear, linear);
    if (!lp_ready_) accel_motion_m2_s4_ = 0.0;
    accel_motion_m2_s4_ = std::max(
        linear2, accel_motion_m2_s4_ * (1.0 - lowpassAlpha(dt, options_.accel_motion_hold_s)));
    // Gain scheduling: the accelerometer's error as a gravity sensor is the linear acceleration,
    // so its weight falls as that grows (a Kalman gain ~ 1 / the measurement's spread).
    const double ref2 = options_.accel_motion_ref_m_per_s2 * options_.accel_motion_ref_m_per_s2;
    double tau = std::min(options_.tau_accel_s * std::sqrt(1.0 + accel_motion_m2_s4_ / ref2),
                          options_.tau_accel_max_s);
    if (rest) tau /= 3.0;  // still: gravity is all there is (unless a spike says otherwise)
    const bool ignored = tau > 5.0 * options_.tau_accel_s;  // linear acceleration past 1 g
    if (ignored) ++diag_.accel_rejected;
    track(ignored, time_s, accel_ignored_from_s_, diag_.accel_ignored_spans);
    if (!lp_ready_) accel_lp_world_ = f_world;
    accel_lp_world_ += (f_world - accel_lp_world_) * lowpassAlpha(dt, options_.accel_lowpass_s);
    const glm::dvec3 e_world = glm::cross(accel_lp_world_, up) / kStandardGravity;
    const glm::dvec3 r_world = e_world * std::min(1.0, dt / tau);
    q_ = glm::normalize(quatExp(r_world) * q_);
    accel_lp_world_ = quatExp(r_world) * accel_lp_world_;
    if (!rest && options_.bias_gain_motion > 0.0) {
      bias_ -= (glm::conjugate(q_) * e_world) * (options_.bias_gain_motion * dt);
    }
  }

  // Heading from the magnetometer's horizontal part.
  if (options_.use_magnetometer && s.has_mag) {
    diag_.used_magnetometer = true;
    const glm::dvec3 m_world = q_ * s.mag_ut;
    const double norm = glm::length(m_world);
    const double dip = norm > 1e-9 ? std::asin(std::clamp(-m_world.z / norm, -1.0, 1.0)) : 0.0;
    if (!mag_ref_ready_ && norm > 1e-9) {
      mag_ref_norm_ut_ = norm, mag_ref_dip_rad_ = dip, mag_ref_ready_ = true;
    }
    const bool disturbed =
        std::abs(norm - mag_ref_norm_ut_) > options_.mag_norm_tolerance * mag_ref_norm_ut_ ||
        std::abs(dip - mag_ref_dip_rad_) > options_.mag_dip_tolerance_deg * kDeg;
    track(disturbed, time_s, mag_ignored_from_s_, diag_.mag_ignored_spans);
    if (disturbed) {
      ++diag_.mag_rejected;
      // A field that stays changed but steady for long is the new environment.
      if (mag_disturbed_s_ == 0.0 ||
          std::abs(norm - mag_candidate_norm_) >
              options_.mag_norm_tolerance * mag_candidate_norm_ ||
          std::abs(dip - mag_candidate_dip_) > options_.mag_dip_tolerance_deg * kDeg) {
        mag_candidate_norm_ = norm, mag_candidate_dip_ = dip, mag_disturbed_s_ = dt;
      } else {
        mag_disturbed_s_ += dt;
      }
      if (mag_disturbed_s_ > options_.mag_reaccept_s) {
        mag_ref_norm_ut_ = mag_candidate_norm_, mag_ref_dip_rad_ = mag_candidate_dip_;
        mag_disturbed_s_ = 0.0;
      }
    } else {
      mag_disturbed_s_ = 0.0;
      const double a_ref = lowpassAlpha(dt, 30.0);
      mag_ref_norm_ut_ += (norm - mag_ref_norm_ut_) * a_ref;
      mag_ref_dip_rad_ += (dip - mag_ref_dip_rad_) * a_ref;
      const double horizontal = std::hypot(m_world.x, m_world.y);
      if (horizontal > 1e-3 * norm) {
        // Angle from north to the field's horizontal part, positive toward east.
        const double heading_error = std::atan2(m_world.x, m_world.y);
        const double step = heading_error * std::min(1.0, dt / options_.tau_mag_s);
        q_ = glm::normalize(quatExp(glm::dvec3(0, 0, step)) * q_);
        if (!rest && options_.bias_gain_motion > 0.0) {
          const glm::dvec3 e_sensor = glm::conjugate(q_) * glm::dvec3(0, 0, heading_error);
          bias_ -= e_sensor * (options_.bias_gain_motion * dt);
        }
      }
    }
  }
  bias_ = clampLength(bias_, options_.max_bias_deg_per_s * kDeg);
  lp_ready_ = true;
  diag_.gyro_bias_rad_per_s = bias_;
}

std::optional<glm::dvec3> fitMagnetometerOffset(const std::vector<ImuSample>& samples) {
  // Linear least squares: 2 m.c + (r^2 - |c|^2) = |m|^2, unknowns c and d = r^2 - |c|^2, by the
  // normal equations (A^T A) x = A^T b.
  std::vector<glm::dvec3> m;
  for (const ImuSample& s : samples) {
    if (s.has_mag) m.push_back(s.mag_ut);
  }
  if (m.size() < 100) return std::nullopt;
  auto rowOf = [](const glm::dvec3& v) { return glm::dvec4(2 * v.x, 2 * v.y, 2 * v.z, 1.0); };
  glm::dmat4 ata(0.0);
  glm::dvec4 atb(0.0);
  for (const glm::dvec3& v : m) {
    const glm::dvec4 row = rowOf(v);
    ata += glm::outerProduct(row, row);
    atb += row * glm::dot(v, v);
  }
  if (std::abs(glm::determinant(ata)) < 1e-9) return std::nullopt;
  const glm::dmat4 ata_inverse = glm::inverse(ata);
  const glm::dvec4 x = ata_inverse * atb;
  const glm::dvec3 c(x);
  const double r2 = x.w + glm::dot(c, c);
  if (!(r2 > 0)) return std::nullopt;
  const double r = std::sqrt(r2);
  if (r < 15.0 || r > 80.0 || glm::length(c) > 0.5 * r) return std::nullopt;

  // Trust the offset only when it is known to within 1 uT: its standard error from the
  // residuals and (A^T A)^-1 (a recording that turns little leaves it uncertain)...
  double sse = 0;
  for (const glm::dvec3& v : m) sse += std::pow(glm::dot(v, v) - glm::dot(rowOf(v), x), 2);
  const double sigma2 = sse / double(m.size() - 4);
  for (int axis = 0; axis < 3; ++axis) {
    if (!(sigma2 * ata_inverse[axis][axis] <= 1.0)) return std::nullopt;
  }
  // ...and when it explains most of the spread of |m|.
  double before = 0, after = 0, mb = 0, ma = 0;
  for (const auto& v : m) mb += glm::length(v), ma += glm::length(v - c);
  mb /= double(m.size()), ma /= double(m.size());
  for (const auto& v : m) {
    before += std::pow(glm::length(v) - mb, 2), after += std::pow(glm::length(v - c) - ma, 2);
  }
  if (after > 0.5 * before) return std::nullopt;
  return c;
}

std::optional<glm::dvec3> fitMagnetometerOffsetFromTurns(const std::vector<ImuSample>& samples,
                                                         double min_ut) {
  std::vector<double> t_s;
  std::vector<glm::dvec3> w, m;
  for (const ImuSample& s : samples) {
    if (!s.has_gyro || !s.has_mag) continue;
    t_s.push_back(s.time_us * 1e-6), w.push_back(s.gyro_rad_per_s), m.push_back(s.mag_ut);
  }
  const std::size_t n = t_s.size();
  if (n < 200) return std::nullopt;
  const double dt = (t_s.back() - t_s.front()) / double(n - 1);
  // Both smoothed alike over about 50 ms (the magnetometer's noise in dm/dt).
  const std::vector<glm::dvec3> ws = boxSmooth(w, dt), ms = boxSmooth(m, dt);
  // K c = b per sample, K = [w]x, b = dm/dt + w x m: normal equations K^T K = |w|^2 I - w w^T,
  // K^T b = b x w.
  glm::dmat3 ktk(0.0);
  glm::dvec3 ktb(0.0);
  double btb = 0.0, turning_s = 0.0;
  std::int64_t rows = 0;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const glm::dvec3& wi = ws[i];
    if (glm::length(wi) < 10.0 * kDeg) continue;
    const glm::dvec3 dm = (ms[i + 1] - ms[i - 1]) / (t_s[i + 1] - t_s[i - 1]);
    const glm::dvec3 b = dm + glm::cross(wi, ms[i]);
    ktk += glm::dmat3(glm::dot(wi, wi)) - glm::outerProduct(wi, wi);
    ktb += glm::cross(b, wi);
    btb += glm::dot(b, b);
    turning_s += dt, ++rows;
  }
  if (turning_s < 5.0) return std::nullopt;
  if (!(std::abs(glm::determinant(ktk)) > 1e-12 * std::pow(glm::length(ktk[0]) + 1e-9, 3))) {
    return std::nullopt;  // turning about one axis only: c along it is unknown
  }
  const glm::dmat3 ktk_inverse = glm::inverse(ktk);
  const glm::dvec3 c = ktk_inverse * ktb;
  // Its standard error from the residuals (3 equations a row, 3 unknowns).
  const double sigma2 = std::max(0.0, btb - glm::dot(ktb, c)) / double(3 * rows - 3);
  for (int axis = 0; axis < 3; ++axis) {
    if (!(sigma2 * ktk_inverse[axis][axis] <= 0.25)) return std::nullopt;  // 0.5 uT
  }
  if (glm::length(c) < min_ut) return std::nullopt;
  // A constant field plus c: |m - c| must then be (nearly) constant.
  double sum = 0.0, sum2 = 0.0;
  for (const glm::dvec3& v : m) {
    const double r = glm::length(v - c);
    sum += r, sum2 += r * r;
  }
  const double mean = sum / double(n);
  const double spread = std::sqrt(std::max(0.0, sum2 / double(n) - mean * mean));
  if (!(spread <= 0.05 * mean)) return std::nullopt;
  return c;
}

std::vector<ImuSample> readLater(const std::vector<ImuSample>& samples, Reading reading,
                                 double delay_s) {
  std::vector<ImuSample> out = samples;
  if (delay_s == 0.0) return out;
  const bool gyro = reading == Reading::gyroscope;
  auto has = [gyro](const ImuSample& s) { return gyro ? s.has_gyro : s.has_mag; };
  auto value = [gyro](const ImuSample& s) { return gyro ? s.gyro_rad_per_s : s.mag_ut; };
  std::vector<std::size_t> at;  // indices of the samples that carry this sensor's reading
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (has(samples[i])) at.push_back(i);
  }
  if (at.size() < 2) return out;
  const auto delay_us = static_cast<std::int64_t>(std::llround(delay_s * 1e6));
  std::size_t k = 0;  // at[k] is the last reading at or before the wanted time
  for (std::size_t j = 0; j < at.size(); ++j) {
    const std::int64_t want = samples[at[j]].time_us + delay_us;
    while (k + 1 < at.size() && samples[at[k + 1]].time_us <= want) ++k;
    while (k > 0 && samples[at[k]].time_us > want) --k;
    const ImuSample& a = samples[at[k]];
    glm::dvec3 later = value(a);  // held at the ends
    if (want > a.time_us && k + 1 < at.size()) {
      const ImuSample& b = samples[at[k + 1]];
      const double f = double(want - a.time_us) / double(b.time_us - a.time_us);
      later += (value(b) - value(a)) * f;
    }
    (gyro ? out[at[j]].gyro_rad_per_s : out[at[j]].mag_ut) = later;
  }
  return out;
}

std::optional<double> estimateMagnetometerLag(const std::vector<ImuSample>& samples) {
  std::vector<double> t_s;
  std::vector<glm::dvec3> w, m;
  for (const ImuSample& s : samples) {
    if (!s.has_gyro || !s.has_mag) continue;
    t_s.push_back(s.time_us * 1e-6), w.push_back(s.gyro_rad_per_s), m.push_back(s.mag_ut);
  }
  const std::size_t n = t_s.size();
  if (n < 200) return std::nullopt;
  const double dt = (t_s.back() - t_s.front()) / double(n - 1);
  // Both smoothed alike over about 50 ms (noise), which leaves their relative timing alone.
  const std::vector<glm::dvec3> ws = boxSmooth(w, dt), ms = boxSmooth(m, dt);
  const int max_shift = std::max(2, static_cast<int>(std::lround(0.05 / dt)));
  std::vector<std::size_t> turning;  // samples turning faster than 30 deg/s
  for (std::size_t i = max_shift + 1; i + max_shift + 1 < n; ++i) {
    if (glm::length(ws[i]) > 30.0 * kDeg) turning.push_back(i);
  }
  if (double(turning.size()) * dt < 5.0) return std::nullopt;  // under 5 s of turning

  // For a shift s: dm_i + w_(i-s) x m_i = w_(i-s) x c, c unknown (hard iron): least squares.
  std::vector<double> cost(2 * max_shift + 1);
  for (int s = -max_shift; s <= max_shift; ++s) {
    glm::dmat3 ktk(0.0);
    glm::dvec3 ktb(0.0);
    double btb = 0;
    for (std::size_t i : turning) {
      const glm::dvec3 dm = (ms[i + 1] - ms[i - 1]) / (t_s[i + 1] - t_s[i - 1]);
      const glm::dvec3& wi = ws[i - s];
      const glm::dvec3 b = dm + glm::cross(wi, ms[i]);
      // K c = w x c with K = [w]x; K^T K = |w|^2 I - w w^T, K^T b = b x w.
      ktk += glm::dmat3(glm::dot(wi, wi)) - glm::outerProduct(wi, wi);
      ktb += glm::cross(b, wi);
      btb += glm::dot(b, b);
    }
    // Turning about one axis only leaves c along it unknown: no lag is told then.
    if (!(std::abs(glm::determinant(ktk)) > 1e-12 * std::pow(glm::length(ktk[0]) + 1e-9, 3))) {
      return std::nullopt;
    }
    const glm::dvec3 c = glm::inverse(ktk) * ktb;
    cost[s + max_shift] = (btb - glm::dot(ktb, c)) / double(turning.size());
  }
  int best = 0;
  for (int k = 1; k < int(cost.size()); ++k) best = cost[k] < cost[best] ? k : best;
  if (best == 0 || best + 1 == int(cost.size())) return std::nullopt;  // no minimum inside
  const double y0 = cost[best - 1], y1 = cost[best], y2 = cost[best + 1];
  if (!(cost[max_shift] > 1.01 * y1)) return 0.0;  // no lag worth cancelling
  return (best - max_shift + 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)) * dt;
}

std::vector<glm::dquat> estimateOrientation(const std::vector<ImuSample>& input,
                                            const FusionOptions& options,
                                            FusionDiagnostics* diagnostics,
                                            const Progress& progress) {
  throwIfInvalid(options.validate(), "fusion options");
  std::vector<glm::dquat> out(input.size());
  if (input.empty()) return out;
  if (std::none_of(input.begin(), input.end(), [](const ImuSample& s) { return s.has_gyro; })) {
    throw InputError("the sensor log has no gyroscope; imu6 and imu9 need one: use --mode tilt");
  }
  if (std::none_of(input.begin(), input.end(), [](const ImuSample& s) { return s.has_accel; })) {
    throw InputError("the sensor log has no accelerometer; every mode needs one");
  }
  std::optional<glm::dvec3> mag_offset;
  if (options.use_magnetometer && options.mag_hard_iron) mag_offset = fitMagnetometerOffset(input);
  std::vector<ImuSample> corrected = readLater(input, Reading::gyroscope, options.gyro_delay_s);
  std::optional<double> mag_lag_s;
  if (options.use_magnetometer && options.mag_lag_auto) {
    mag_lag_s = estimateMagnetometerLag(corrected);
    if (mag_lag_s && *mag_lag_s != 0.0) {
      corrected = readLater(corrected, Reading::magnetometer, *mag_lag_s);
    }
  }
  if (options.use_magnetometer && options.mag_hard_iron && !mag_offset) {
    mag_offset = fitMagnetometerOffsetFromTurns(corrected, options.mag_offset_min_ut);
  }
  if (mag_offset) {
    for (ImuSample& s : corrected) s.mag_ut -= *mag_offset;
  }
  const std::vector<ImuSample>& samples = corrected;
  // Initial state: average of the first 0.5 s of accelerometer (and magnetometer) readings.
  glm::dvec3 a0(0.0), m0(0.0);
  int na = 0, nm = 0;
  for (const ImuSample& s : samples) {
    if (s.time_us - samples.front().time_us > 500000) break;
    if (s.has_accel) a0 += s.accel_m_per_s2, ++na;
    if (s.has_mag) m0 += s.mag_ut, ++nm;
  }
  if (na == 0) {
    for (const ImuSample& s : samples) {
      if (s.has_accel) {
        a0 = s.accel_m_per_s2, na = 1;
        break;
      }
    }
  }
  const bool mag = options.use_magnetometer && nm > 0;
  const glm::dvec3 m_avg = nm > 0 ? m0 / double(nm) : glm::dvec3(0.0);

  const std::size_t n = samples.size();
  auto runForward = [&](OrientationFusion& f, std::vector<glm::dquat>& q) {
    for (std::size_t i = 0; i < n; ++i) {
      const double dt = i == 0 ? 0.0 : (samples[i].time_us - samples[i - 1].time_us) * 1e-6;
      f.update(samples[i], dt);
      q[i] = f.world_from_sensor();
      if ((i & 0xffff) == 0) progress.checkCancelled();
    }
  };
  OrientationFusion first(options);
  first.initialize(a0 / double(na), mag ? &m_avg : nullptr);
  if (!options.offline_smoothing) {
    runForward(first, out);
    if (diagnostics) *diagnostics = first.diagnostics();
    if (diagnostics && mag_offset)
      diagnostics->mag_offset_applied = true, diagnostics->mag_offset_ut = *mag_offset;
    if (diagnostics) diagnostics->mag_lag_s = mag_lag_s.value_or(0.0);
    return out;
  }
  std::vector<glm::dquat> pass1(n);
  runForward(first, pass1);
  progress.report(1, 3, "fusion");

  // Backward: time reversed, so the gyroscope turns the other way (and its bias flips sign).
  OrientationFusion backward(options);
  backward.reset(first.world_from_sensor(), -first.gyroBias());
  std::vector<glm::dquat> back(n);
  for (std::size_t k = n; k-- > 0;) {
    ImuSample s = samples[k];
    s.gyro_rad_per_s = -s.gyro_rad_per_s;
    const double dt = k + 1 == n ? 0.0 : (samples[k + 1].time_us - samples[k].time_us) * 1e-6;
    backward.update(s, dt);
    back[k] = backward.world_from_sensor();
  }
  progress.report(2, 3, "fusion");

  OrientationFusion second(options);
  second.reset(backward.world_from_sensor(), -backward.gyroBias());
  runForward(second, out);
  for (std::size_t i = 0; i < n; ++i) {
    glm::dquat b = back[i];
    if (glm::dot(out[i], b) < 0) b = -b;
    out[i] = glm::normalize(glm::slerp(out[i], b, 0.5));
  }
  progress.report(3, 3, "fusion");
  if (diagnostics) *diagnostics = second.diagnostics();
  if (diagnostics && mag_offset)
    diagnostics->mag_offset_applied = true, diagnostics->mag_offset_ut = *mag_offset;
  if (diagnostics) diagnostics->mag_lag_s = mag_lag_s.value_or(0.0);
  return out;
}

}  // namespace ilme::sensors
