#include "ilme/sensors/reference.hpp"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "ilme/model/csv.hpp"
#include "ilme/model/rotation.hpp"
#include "ilme/sensors/imu_sample.hpp"

namespace ilme::sensors {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;

double angleBetween(const glm::dvec3& a, const glm::dvec3& b) {
  // atan2 of |a x b| and a . b: accurate at small angles, where acos is not.
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

double rotationAngle(const glm::dquat& q) {
  return 2.0 * std::atan2(glm::length(glm::dvec3(q.x, q.y, q.z)), std::abs(q.w));
}

double wrapPi(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

glm::dvec3 upInSensor(const glm::dquat& world_from_sensor) {
  return glm::conjugate(world_from_sensor) * glm::dvec3(0.0, 0.0, 1.0);
}

// The body rate turning a into b over dt (world_from_sensor quaternions), rad/s.
glm::dvec3 bodyRate(const glm::dquat& a, const glm::dquat& b, double dt_s) {
  glm::dquat d = glm::conjugate(a) * b;
  if (d.w < 0) d = -d;
  const double s = glm::length(glm::dvec3(d.x, d.y, d.z));
  if (s < 1e-12) return glm::dvec3(0.0);
  const double angle = 2.0 * std::atan2(s, d.w);
  return glm::dvec3(d.x, d.y, d.z) / s * (angle / dt_s);
}

// The gyroscope's readings as a function of time (linear between samples), integrated, so that
// its mean over any interval is exact whatever the interval's length.
class GyroIntegral {
 public:
  explicit GyroIntegral(const std::vector<ImuSample>& samples) {
    for (const ImuSample& s : samples) {
      if (!s.has_gyro) continue;
      const double t = s.time_us * 1e-6;
      if (!t_.empty()) {
        if (t <= t_.back()) continue;
        integral_.push_back(integral_.back() +
                            (w_.back() + s.gyro_rad_per_s) * 0.5 * (t - t_.back()));
      } else {
        integral_.push_back(glm::dvec3(0.0));
      }
      t_.push_back(t);
      w_.push_back(s.gyro_rad_per_s);
    }
  }
  bool covers(double a, double b) const {
    return t_.size() >= 2 && a >= t_.front() && b <= t_.back();
  }
  // Mean rate over [a, b], b > a, inside the span.
  glm::dvec3 mean(double a, double b) const { return (at(b) - at(a)) / (b - a); }

 private:
  glm::dvec3 at(double t) const {
    const auto it = std::upper_bound(t_.begin(), t_.end(), t);
    const std::size_t j = std::min<std::size_t>(
        t_.size() - 2, static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, it - t_.begin() - 1)));
    const double h = t - t_[j];
    const double span = t_[j + 1] - t_[j];
    const glm::dvec3 w_t = glm::mix(w_[j], w_[j + 1], h / span);
    return integral_[j] + (w_[j] + w_t) * 0.5 * h;
  }
  std::vector<double> t_;
  std::vector<glm::dvec3> w_, integral_;
};

// Consecutive reference intervals short enough to give a body rate.
struct RateInterval {
  double t0_s, t1_s;
  glm::dvec3 rate;
};

std::vector<RateInterval> referenceRates(const std::vector<std::int64_t>& time_us,
                                         const std::vector<glm::dquat>& q) {
  std::vector<RateInterval> out;
  for (std::size_t k = 0; k + 1 < time_us.size() && k + 1 < q.size(); ++k) {
    const double t0 = time_us[k] * 1e-6, t1 = time_us[k + 1] * 1e-6;
    if (!(t1 > t0) || t1 - t0 > 0.2) continue;
    out.push_back({t0, t1, bodyRate(q[k], q[k + 1], t1 - t0)});
  }
  return out;
}

constexpr double kTurningRadPerS = 10.0 / kDeg;

}  // namespace

bool ReferenceAgreement::disagrees() const {
  if (inclination_rms_deg) return *inclination_rms_deg > kReferenceDisagreementDeg;
  if (rotation_rms_deg) return *rotation_rms_deg > kReferenceDisagreementDeg;
  return false;
}

std::string ReferenceAgreement::brief() const {
  std::string out = name + ": ";
  if (compared == 0) return out + "no samples inside the estimate's time span";
  std::string parts;
  auto add = [&parts](const std::string& p) { parts += (parts.empty() ? "" : ", ") + p; };
  if (inclination_rms_deg) {
    add("inclination " + formatFixed(*inclination_rms_deg, 2) + " deg RMS (max " +
        formatFixed(*inclination_max_deg, 2) + ")");
  }
  if (heading_rms_deg) {
    add("heading " + formatFixed(*heading_rms_deg, 2) + " deg RMS about a constant " +
        formatFixed(*heading_offset_deg, 1) + " deg");
  }
  if (rotation_rms_deg) {
    add("rotation " + formatFixed(*rotation_rms_deg, 2) + " deg RMS (max " +
        formatFixed(*rotation_max_deg, 2) + ")" +
        (rotation_step_rms_deg
             ? ", its change over 0.1 s " + formatFixed(*rotation_step_rms_deg, 3) + " deg RMS"
             : std::string()));
  }
  out += parts + " over " + std::to_string(compared) + " samples";
  if (disagrees()) {
    out +=
        "; Ilme's estimate and the device's own are not the same motion: the recording was "
        "probably read wrongly (platform, axes or units)";
  }
  return out;
}

std::string ReferenceAgreement::headline() const {
  const std::optional<double> rms = inclination_rms_deg ? inclination_rms_deg : rotation_rms_deg;
  if (compared == 0 || !rms) return "not compared with " + name;
  if (disagrees()) {
    return "disagrees with " + name + " by " + formatFixed(*rms, 1) +
           " deg RMS: the recording was probably read wrongly";
  }
  return "agrees with " + name + " to " + formatFixed(*rms, 2) + " deg RMS";
}

ReferenceAgreement compareWithReference(const std::vector<std::int64_t>& time_us,
                                        const std::vector<glm::dquat>& world_from_sensor,
                                        bool estimate_has_north, const DeviceReference& reference) {
  ReferenceAgreement agreement;
  agreement.name = reference.name;
  if (time_us.size() < 2 || world_from_sensor.size() != time_us.size()) return agreement;

  // The estimate at the reference's times inside its span.
  std::vector<std::size_t> index;  // reference samples compared
  std::vector<glm::dquat> estimate;
  std::size_t j = 0;
  for (std::size_t k = 0; k < reference.time_us.size(); ++k) {
    const std::int64_t t = reference.time_us[k];
    if (t < time_us.front() || t > time_us.back()) continue;
    while (j + 1 < time_us.size() && time_us[j + 1] <= t) ++j;
    glm::dquat q = world_from_sensor[j];
    if (j + 1 < time_us.size() && t > time_us[j]) {
      const double a = double(t - time_us[j]) / double(time_us[j + 1] - time_us[j]);
      q = slerpShortest(world_from_sensor[j], world_from_sensor[j + 1], a);
    }
    index.push_back(k);
    estimate.push_back(q);
  }
  agreement.compared = static_cast<std::int64_t>(index.size());
  if (index.empty()) return agreement;
  const double n = double(index.size());

  if (reference.kind == DeviceReference::Kind::attitude ||
      reference.kind == DeviceReference::Kind::gravity) {
    double sum = 0, worst = 0;
    for (std::size_t i = 0; i < index.size(); ++i) {
      const glm::dvec3 up_ref = reference.kind == DeviceReference::Kind::gravity
                                    ? reference.up_sensor[index[i]]
                                    : upInSensor(reference.world_from_sensor[index[i]]);
      const double a = angleBetween(upInSensor(estimate[i]), up_ref) * kDeg;
      sum += a * a, worst = std::max(worst, a);
    }
    agreement.inclination_rms_deg = std::sqrt(sum / n);
    agreement.inclination_max_deg = worst;
  }
  if (reference.kind == DeviceReference::Kind::attitude && reference.has_north &&
      estimate_has_north) {
    // The twist about the world's vertical of estimate * conj(reference), about its mean.
    std::vector<double> twist;
    double c = 0, s = 0;
    for (std::size_t i = 0; i < index.size(); ++i) {
      const glm::dquat e = estimate[i] * glm::conjugate(reference.world_from_sensor[index[i]]);
      const double a = wrapPi(2.0 * std::atan2(e.z, e.w));
      twist.push_back(a), c += std::cos(a), s += std::sin(a);
    }
    const double offset = std::atan2(s, c);
    double sum = 0;
    for (double a : twist) sum += std::pow(wrapPi(a - offset), 2);
    agreement.heading_rms_deg = std::sqrt(sum / n) * kDeg;
    agreement.heading_offset_deg = offset * kDeg;
  }
  if (reference.kind == DeviceReference::Kind::relative_rotation) {
    // estimate = M * reference for a constant M (the reference's frame in the estimate's
    // world): M is the mean of estimate * conj(reference); the error is what remains.
    glm::dquat m_sum(0, 0, 0, 0), first(1, 0, 0, 0);
    for (std::size_t i = 0; i < index.size(); ++i) {
      const glm::dquat m = estimate[i] * glm::conjugate(reference.world_from_sensor[index[i]]);
      if (i == 0) first = m;
      m_sum += glm::dot(m, first) < 0 ? -m : m;
    }
    const glm::dquat m = glm::normalize(m_sum);
    double sum = 0, worst = 0;
    for (std::size_t i = 0; i < index.size(); ++i) {
      const double a =
          rotationAngle(glm::conjugate(m * reference.world_from_sensor[index[i]]) * estimate[i]) *
          kDeg;
      sum += a * a, worst = std::max(worst, a);
    }
    agreement.rotation_rms_deg = std::sqrt(sum / n);
    agreement.rotation_max_deg = worst;
    // The rotation over each 0.1 s, the reference's against the estimate's.
    double step_sum = 0;
    long steps = 0;
    std::size_t later = 0;
    for (std::size_t i = 0; i < index.size(); ++i) {
      const std::int64_t t_end = reference.time_us[index[i]] + 100000;
      later = std::max(later, i);
      while (later < index.size() && reference.time_us[index[later]] < t_end) ++later;
      if (later >= index.size()) break;
      const glm::dquat r_ref = glm::conjugate(reference.world_from_sensor[index[i]]) *
                               reference.world_from_sensor[index[later]];
      const glm::dquat r_est = glm::conjugate(estimate[i]) * estimate[later];
      const double a = rotationAngle(glm::conjugate(r_ref) * r_est) * kDeg;
      step_sum += a * a, ++steps;
    }
    if (steps > 0) agreement.rotation_step_rms_deg = std::sqrt(step_sum / double(steps));
  }
  return agreement;
}

std::optional<QuaternionSense> quaternionSenseFromGyro(const std::vector<ImuSample>& samples,
                                                       const std::vector<std::int64_t>& time_us,
                                                       const std::vector<glm::dquat>& q) {
  const GyroIntegral gyro(samples);
  std::vector<glm::dquat> inverse(q.size());
  for (std::size_t k = 0; k < q.size(); ++k) inverse[k] = glm::conjugate(q[k]);
  const std::vector<RateInterval> as_is = referenceRates(time_us, q);
  const std::vector<RateInterval> inverted = referenceRates(time_us, inverse);
  double r_as_is = 0, r_inverted = 0, signal = 0, turning_s = 0;
  for (std::size_t k = 0; k < as_is.size(); ++k) {
    const RateInterval& a = as_is[k];
    if (!gyro.covers(a.t0_s, a.t1_s)) continue;
    const glm::dvec3 w = gyro.mean(a.t0_s, a.t1_s);
    if (glm::length(w) < kTurningRadPerS) continue;
    turning_s += a.t1_s - a.t0_s;
    signal += glm::dot(w, w);
    r_as_is += glm::dot(a.rate - w, a.rate - w);
    r_inverted += glm::dot(inverted[k].rate - w, inverted[k].rate - w);
  }
  if (turning_s < 2.0) return std::nullopt;
  if (r_as_is < 0.25 * signal && r_as_is < 0.5 * r_inverted) {
    return QuaternionSense::world_from_sensor;
  }
  if (r_inverted < 0.25 * signal && r_inverted < 0.5 * r_as_is) {
    return QuaternionSense::sensor_from_world;
  }
  return std::nullopt;
}

std::optional<double> gyroLagBehindReference(const std::vector<ImuSample>& samples,
                                             const DeviceReference& reference) {
  if (reference.kind == DeviceReference::Kind::gravity) return std::nullopt;
  const GyroIntegral gyro(samples);
  const std::vector<RateInterval> rates =
      referenceRates(reference.time_us, reference.world_from_sensor);
  constexpr int kMaxShiftMs = 50;
  std::vector<const RateInterval*> used;
  double turning_s = 0;
  for (const RateInterval& r : rates) {
    if (glm::length(r.rate) < kTurningRadPerS) continue;
    if (!gyro.covers(r.t0_s - kMaxShiftMs * 1e-3, r.t1_s + kMaxShiftMs * 1e-3)) continue;
    used.push_back(&r);
    turning_s += r.t1_s - r.t0_s;
  }
  if (turning_s < 2.0) return std::nullopt;
  std::vector<double> cost;
  for (int s = -kMaxShiftMs; s <= kMaxShiftMs; ++s) {
    double sum = 0;
    for (const RateInterval* r : used) {
      const glm::dvec3 e = r->rate - gyro.mean(r->t0_s + s * 1e-3, r->t1_s + s * 1e-3);
      sum += glm::dot(e, e);
    }
    cost.push_back(sum / double(used.size()));
  }
  int best = 0;
  for (int k = 1; k < int(cost.size()); ++k) best = cost[k] < cost[best] ? k : best;
  if (best == 0 || best + 1 == int(cost.size())) return std::nullopt;
  const double y0 = cost[best - 1], y1 = cost[best], y2 = cost[best + 1];
  const double curvature = y0 - 2 * y1 + y2;
  const double refine = curvature > 0 ? 0.5 * (y0 - y2) / curvature : 0.0;
  return (best - kMaxShiftMs + refine) * 1e-3;
}

}  // namespace ilme::sensors
