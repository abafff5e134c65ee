#include "ilme/sensors/head.hpp"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "ilme/filters/moving_average.hpp"
#include "ilme/model/csv.hpp"
#include "ilme/model/rotation.hpp"

namespace ilme::sensors {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;

// Level world with Y up and Z north (X west) from east-north-up.
glm::dquat yupFromEnu() {
  // Columns: where ENU's x (east), y (north), z (up) land in the Y-up frame.
  const glm::dmat3 m(glm::dvec3(-1, 0, 0), glm::dvec3(0, 0, 1), glm::dvec3(0, 1, 0));
  return glm::normalize(glm::quat_cast(m));
}

glm::dquat meanQuat(const std::vector<glm::dquat>& q) {
  glm::dquat acc(0, 0, 0, 0);
  for (const auto& r : q) acc += glm::dot(r, q.front()) < 0 ? -r : r;
  return glm::normalize(acc);
}

}  // namespace

std::string_view toString(HeadMode mode) {
  switch (mode) {
    case HeadMode::tilt:
      return "tilt";
    case HeadMode::imu6:
      return "imu6";
    case HeadMode::imu9:
      return "imu9";
    case HeadMode::phone:
      return "phone";
  }
  return "tilt";
}

HeadMode headModeFromString(std::string_view text) {
  if (text == "tilt") return HeadMode::tilt;
  if (text == "imu6") return HeadMode::imu6;
  if (text == "imu9") return HeadMode::imu9;
  if (text == "phone") return HeadMode::phone;
  throw InputError("mode '" + std::string(text) + "' is not one of tilt, imu6, imu9, phone");
}

ChannelLayout headLayout() {
  return ChannelLayout({"yaw_deg", "pitch_deg", "roll_deg", "qw", "qx", "qy", "qz"});
}

TiltRad thesisTilt(const glm::dvec3& g, double mu) {
  TiltRad t;
  // (2.4)
  t.roll_rad = std::atan(-g.x / std::sqrt(g.y * g.y + g.z * g.z));
  if (!std::isfinite(t.roll_rad)) t.roll_rad = g.x > 0 ? -kPi / 2 : kPi / 2;
  // (2.7), then from (-pi/2, pi/2) to (-pi, pi] by the signs of G_y and G_z.
  double pitch = std::atan(g.y / std::sqrt(g.z * g.z + mu * g.x * g.x));
  if (!std::isfinite(pitch)) pitch = 0.0;
  if (g.z < 0) pitch = g.y >= 0 ? kPi - pitch : -kPi - pitch;
  t.pitch_rad = pitch;
  return t;
}

Status HeadOptions::validate() const {
  if (!(output_rate_hz >= 0.0 && output_rate_hz <= 1000.0)) {
    return Status::invalid("output_rate_hz is " + std::to_string(output_rate_hz) +
                           "; it must be 0 (every sample) or up to 1000 Hz");
  }
  if (tilt_window < 0) return Status::invalid("tilt_window must be 0 or more samples");
  if (!(tilt_mu >= 0.0 && tilt_mu < 1.0)) return Status::invalid("tilt_mu must be in [0, 1)");
  if (!std::isfinite(offset_ms)) return Status::invalid("offset_ms must be a finite number");
  if (limits.enabled && !(limits.yaw_deg > 0 && limits.pitch_down_deg > 0 &&
                          limits.pitch_up_deg > 0 && limits.roll_deg > 0)) {
    return Status::invalid("neck limits must be positive degrees");
  }
  return fusion.validate();
}

std::string HeadSummary::brief() const {
  std::string out = std::string(toString(mode)) + (frame == HeadFrame::world ? " (world)" : "") +
                    ": " + std::to_string(samples) + " sensor samples -> " +
                    std::to_string(frames) + " head frames, offset " + formatFixed(offset_ms, 1) +
                    " ms";
  if (frame == HeadFrame::head) out += ", " + std::to_string(clamped) + " clamped to neck limits";
  if (mode == HeadMode::imu6 || mode == HeadMode::imu9) out += "; " + fusion.brief();
  const std::string refs = referencesBrief();
  if (!refs.empty()) out += "; " + refs;
  return out;
}

std::vector<std::string> HeadSummary::cautions() const {
  std::vector<std::string> out;
  if (mode != HeadMode::imu6 && mode != HeadMode::imu9) return out;
  auto sentence = [&](const std::vector<TimeSpan>& spans, const std::string& sensor,
                      const std::string& why, const std::string& what) {
    if (spans.empty()) return;
    double total = 0.0;
    const TimeSpan* longest = &spans.front();
    for (const TimeSpan& span : spans) {
      total += span.length();
      if (span.length() > longest->length()) longest = &span;
    }
    const double offset_s = offset_ms / 1000.0;  // sensor clock to video time
    out.push_back("the " + sensor + " was ignored (" + why + ") for " + formatFixed(total, 1) +
                  " s in " + std::to_string(spans.size()) +
                  (spans.size() == 1 ? " span" : " spans") + " of " +
                  formatFixed(fusion.report_span_s, 0) + " s or more (the longest " +
                  formatFixed(longest->start_s - offset_s, 1) + " .. " +
                  formatFixed(longest->end_s - offset_s, 1) + " s): the " + what +
                  " there follows the gyroscope alone and may be less sure");
  };
  sentence(fusion.accel_ignored_spans, "accelerometer", "strong linear acceleration", "tilt");
  sentence(fusion.mag_ignored_spans, "magnetometer", "magnetic disturbance", "heading");
  return out;
}

std::string HeadSummary::referencesBrief() const {
  std::string out;
  for (const ReferenceAgreement& r : references) {
    out += (out.empty() ? "vs " : "; vs ") + r.brief();
  }
  return out;
}

HeadResult estimateHead(const ImuRecording& recording, const HeadOptions& options,
                        const Progress& progress) {
  throwIfInvalid(options.validate(), "head options");
  const std::vector<ImuSample>& all = recording.samples;
  const std::string& src = recording.source;
  const DeviceReference* attitude = recording.reference(DeviceReference::Kind::attitude);
  HeadMode mode = options.mode                                ? *options.mode
                  : !recording.hasAccel() && attitude         ? HeadMode::phone
                  : recording.hasMag() && recording.hasGyro() ? HeadMode::imu9
                  : recording.hasGyro()                       ? HeadMode::imu6
                                                              : HeadMode::tilt;
  if (mode == HeadMode::phone && !attitude) {
    throw InputError(src +
                     ": --mode phone needs the phone's own attitude (Sensor Logger's "
                     "Orientation.csv); this recording has none: use --mode imu6 or imu9");
  }
  if (mode != HeadMode::phone && !recording.hasAccel()) {
    throw InputError(src + ": no accelerometer samples; every head mode needs an accelerometer" +
                     (attitude ? std::string("; the recording has the phone's own attitude: "
                                             "use --mode phone")
                               : std::string()));
  }
  if ((mode == HeadMode::imu6 || mode == HeadMode::imu9) && !recording.hasGyro()) {
    throw InputError(src + ": no gyroscope samples; --mode " + std::string(toString(mode)) +
                     " needs one: pass the gyroscope file too, or use --mode tilt");
  }
  if (mode == HeadMode::imu9 && !recording.hasMag()) {
    throw InputError(src +
                     ": no magnetometer samples; --mode imu9 needs one: pass the "
                     "magnetometer file too, or use --mode imu6");
  }
  if (options.frame == HeadFrame::world && mode == HeadMode::tilt) {
    throw InputError("--frame world needs --mode imu6, imu9 or phone (tilt has no heading)");
  }

  HeadResult result;
  result.summary.mode = mode;
  result.summary.frame = options.frame;
  result.summary.offset_ms = options.offset_ms;
  result.summary.notes = recording.notes;
  // The estimate as world_from_sensor per sample, for the comparison with the references.
  std::vector<std::int64_t> estimate_time_us;
  std::vector<glm::dquat> estimate;

  // Per-sample orientation: head in a level Y-up world (or the sensor in ENU for frame=world).
  std::vector<double> time_ms;  // video time of each used sample
  std::vector<glm::dquat> rot;
  const glm::dquat phone_from_head = glm::conjugate(options.mounting.head_from_phone);
  if (mode == HeadMode::tilt) {
    // MovingAverage(60) over the accelerometer, sample by sample (index as time).
    Clip accel(ChannelLayout({"accel.x", "accel.y", "accel.z"}));
    std::vector<std::int64_t> times;
    for (const ImuSample& s : all) {
      if (!s.has_accel) continue;
      Frame f(static_cast<std::int64_t>(times.size()), 3);
      for (int k = 0; k < 3; ++k) f.set(k, s.accel_m_per_s2[k]);
      accel.append(std::move(f));
      times.push_back(s.time_us);
    }
    filters::MovingAverageOptions ma;
    ma.window_size = options.tilt_window;
    accel.addFilter(std::make_shared<filters::MovingAverageFilter>(ma));
    const Clip smooth = accel.filter();
    for (std::size_t i = 0; i < smooth.size(); ++i) {
      const glm::dvec3 a_phone(smooth[i].values[0], smooth[i].values[1], smooth[i].values[2]);
      const glm::dvec3 h = options.mounting.head_from_phone * a_phone;
      const TiltRad t = thesisTilt(glm::dvec3(-h.x, -h.z, h.y), options.tilt_mu);
      rot.push_back(quatFromEuler(EulerDeg{0.0, t.pitch_rad * kDeg, t.roll_rad * kDeg}));
      time_ms.push_back(times[i] / 1000.0 - options.offset_ms);
      estimate_time_us.push_back(times[i]);
      estimate.push_back(orientationFromGravity(a_phone, nullptr));
    }
  } else {
    FusionOptions fo = options.fusion;
    fo.use_magnetometer = mode == HeadMode::imu9;
    if (options.frame == HeadFrame::head && glm::length(fo.lever_arm_m) == 0.0) {
      fo.lever_arm_m = phone_from_head * options.rig_lever_arm_head_m;
    }
    if (mode == HeadMode::phone) {
      // The phone's own attitude, at its own times; its heading is arbitrary without north.
      estimate_time_us = attitude->time_us;
      estimate = attitude->world_from_sensor;
    } else {
      estimate = estimateOrientation(all, fo, &result.summary.fusion, progress);
      for (const ImuSample& s : all) estimate_time_us.push_back(s.time_us);
    }
    const glm::dquat yup_from_enu = yupFromEnu();
    for (std::size_t i = 0; i < estimate.size(); ++i) {
      time_ms.push_back(estimate_time_us[i] / 1000.0 - options.offset_ms);
      rot.push_back(options.frame == HeadFrame::world
                        ? estimate[i]
                        : yup_from_enu * estimate[i] * phone_from_head);
    }
    if (options.frame == HeadFrame::head && !rot.empty()) {
      // Yaw 0 is the heading at the first sample.
      const double yaw0 = eulerFromQuat(rot.front()).yaw_deg;
      const glm::dquat unyaw = quatFromEuler(EulerDeg{-yaw0, 0.0, 0.0});
      for (auto& r : rot) r = glm::normalize(unyaw * r);
    }
  }
  result.summary.samples = static_cast<std::int64_t>(rot.size());
  if (rot.empty()) throw InputError(src + ": no usable sensor samples");
  for (const DeviceReference& reference : recording.references) {
    if (mode == HeadMode::phone && &reference == attitude) continue;  // itself
    result.summary.references.push_back(compareWithReference(
        estimate_time_us, estimate,
        mode == HeadMode::imu9 || (mode == HeadMode::phone && attitude->has_north), reference));
  }

  // Neutral pose: the mean rotation over +-0.25 s around the neutral time becomes the identity.
  if (options.frame == HeadFrame::head && options.neutral_s) {
    const double t_n = *options.neutral_s * 1000.0;
    std::vector<glm::dquat> around;
    for (std::size_t i = 0; i < rot.size(); ++i) {
      if (std::abs(time_ms[i] - t_n) <= 250.0) around.push_back(rot[i]);
    }
    if (around.empty()) {
      throw InputError(src + ": the neutral time " + formatFixed(*options.neutral_s, 3) +
                       " s is outside the sensor log (video time " +
                       formatFixed(time_ms.front() / 1000.0, 3) + " .. " +
                       formatFixed(time_ms.back() / 1000.0, 3) +
                       " s with this offset); pick a time inside it or check --offset-ms");
    }
    const glm::dquat neutral_inv = glm::conjugate(meanQuat(around));
    for (auto& r : rot) r = glm::normalize(neutral_inv * r);
  }

  // Output frames on the video time base, from time 0 on.
  Clip head(headLayout());
  auto emit = [&](std::int64_t t_ms, glm::dquat q) {
    EulerDeg e = eulerFromQuat(q);
    if (options.frame == HeadFrame::head && options.limits.enabled) {
      const NeckLimits& l = options.limits;
      const EulerDeg c{std::clamp(e.yaw_deg, -l.yaw_deg, l.yaw_deg),
                       std::clamp(e.pitch_deg, -l.pitch_up_deg, l.pitch_down_deg),
                       std::clamp(e.roll_deg, -l.roll_deg, l.roll_deg)};
      if (c.yaw_deg != e.yaw_deg || c.pitch_deg != e.pitch_deg || c.roll_deg != e.roll_deg) {
        ++result.summary.clamped;
        e = c;
        q = quatFromEuler(e);
      }
    }
    if (q.w < 0) q = -q;
    Frame f(t_ms, 7);
    const double v[7] = {e.yaw_deg, e.pitch_deg, e.roll_deg, q.w, q.x, q.y, q.z};
    for (std::size_t c = 0; c < 7; ++c) f.set(c, v[c]);
    head.append(std::move(f));
  };
  if (options.output_rate_hz == 0.0) {
    for (std::size_t i = 0; i < rot.size(); ++i) {
      const auto t = std::llround(time_ms[i]);
      if (t < 0 || (!head.empty() && t <= head.endMs())) continue;
      emit(t, rot[i]);
    }
  } else {
    const double step_ms = 1000.0 / options.output_rate_hz;
    auto k = static_cast<std::int64_t>(std::ceil(std::max(0.0, time_ms.front()) / step_ms));
    std::size_t j = 0;
    for (;; ++k) {
      const double t = static_cast<double>(k) * step_ms;
      if (t > time_ms.back()) break;
      const auto t_int = std::llround(t);
      if (!head.empty() && t_int <= head.endMs()) continue;
      while (j + 1 < time_ms.size() && time_ms[j + 1] <= t) ++j;
      glm::dquat q = rot[j];
      if (j + 1 < time_ms.size() && time_ms[j + 1] > time_ms[j]) {
        const double a = std::clamp((t - time_ms[j]) / (time_ms[j + 1] - time_ms[j]), 0.0, 1.0);
        q = slerpShortest(rot[j], rot[j + 1], a);
      }
      emit(t_int, q);
    }
  }
  if (head.empty()) {
    throw InputError(src + ": the sensor log ends before the video starts (offset " +
                     formatFixed(options.offset_ms, 1) + " ms); check --offset-ms");
  }
  result.summary.frames = static_cast<std::int64_t>(head.size());
  result.head = std::move(head);
  return result;
}

}  // namespace ilme::sensors
