#include "ilme/sensors/sync.hpp"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "ilme/model/csv.hpp"

namespace ilme::sensors {

Status SyncOptions::validate() const {
  if (!(tolerance_ms > 0 && max_offset_ms > 0)) {
    return Status::invalid("tolerance_ms and max_offset_ms must be positive");
  }
  if (min_matches < 1) return Status::invalid("min_matches must be 1 or more");
  if (!(accel_spike_m_per_s2 > 0 && audio_onset_ratio > 1 && audio_floor >= 0)) {
    return Status::invalid("tap thresholds must be positive (audio ratio above 1)");
  }
  return Status::ok();
}

std::string SyncResult::brief() const {
  if (!estimated) {
    return "no sync gesture found (" + std::to_string(accel_taps) + " accelerometer taps, " +
           std::to_string(audio_taps) + " sounds, " + std::to_string(matched) +
           " lined up): using the given offset " + formatFixed(offset_ms, 1) + " ms";
  }
  return "sync from " + std::to_string(matched) + " taps: offset " + formatFixed(offset_ms, 1) +
         " ms, confidence " + formatFixed(confidence, 2) + ", residual " +
         formatFixed(residual_ms, 1) + " ms (" + std::to_string(accel_taps) +
         " accelerometer taps, " + std::to_string(audio_taps) + " sounds)";
}

std::vector<double> detectAccelTaps(const std::vector<ImuSample>& samples,
                                    const SyncOptions& options) {
  std::vector<double> t_ms, mag;
  for (const ImuSample& s : samples) {
    if (!s.has_accel) continue;
    t_ms.push_back(s.time_us / 1000.0);
    mag.push_back(glm::length(s.accel_m_per_s2));
  }
  std::vector<double> events;
  const std::size_t n = mag.size();
  // Level: mean |a| over the 200 ms before each sample (a running sum).
  std::size_t lo = 0;
  double sum = 0.0;
  double last_event = -1e18;
  for (std::size_t i = 0; i < n; ++i) {
    while (lo < i && t_ms[i] - t_ms[lo] > 200.0) sum -= mag[lo++];
    const double level = i > lo ? sum / double(i - lo) : mag[i];
    const double d = mag[i] - level;
    if (std::abs(d) > options.accel_spike_m_per_s2 && t_ms[i] - last_event > 150.0 && i > lo) {
      // Onset: where the spike crosses half its peak, interpolated between samples.
      std::size_t peak = i;
      while (peak + 1 < n && t_ms[peak + 1] - t_ms[i] < 40.0 &&
             std::abs(mag[peak + 1] - level) > std::abs(mag[peak] - level)) {
        ++peak;
      }
      const double half = 0.5 * std::abs(mag[peak] - level);
      std::size_t k = i;
      while (k > lo && std::abs(mag[k - 1] - level) > half) --k;
      double onset = t_ms[k];
      if (k > 0) {
        const double a = std::abs(mag[k - 1] - level), b = std::abs(mag[k] - level);
        if (b > a) onset = t_ms[k - 1] + (t_ms[k] - t_ms[k - 1]) * (half - a) / (b - a);
      }
      events.push_back(onset);
      last_event = t_ms[i];
    }
    sum += mag[i];
  }
  return events;
}

std::vector<double> detectAudioTaps(const std::vector<float>& mono, int rate,
                                    const SyncOptions& options) {
  std::vector<double> events;
  if (rate <= 0 || mono.empty()) return events;
  const std::size_t hop = std::max<std::size_t>(1, static_cast<std::size_t>(rate / 500));  // 2 ms
  std::vector<double> energy;
  for (std::size_t at = 0; at + hop <= mono.size(); at += hop) {
    double e = 0.0;
    for (std::size_t k = 0; k < hop; ++k) e += double(mono[at + k]) * mono[at + k];
    energy.push_back(e / double(hop));
  }
  const std::size_t history = 100;  // 200 ms of 2 ms hops
  const double floor2 = options.audio_floor * options.audio_floor;
  double last_event = -1e18;
  std::vector<double> window;
  for (std::size_t i = 1; i < energy.size(); ++i) {
    const std::size_t from = i > history ? i - history : 0;
    window.assign(energy.begin() + static_cast<std::ptrdiff_t>(from),
                  energy.begin() + static_cast<std::ptrdiff_t>(i));
    std::nth_element(window.begin(),
                     window.begin() + static_cast<std::ptrdiff_t>(window.size() / 2), window.end());
    const double background = std::max(window[window.size() / 2], 1e-10);
    const double t = double(i * hop) * 1000.0 / rate;
    if (energy[i] > floor2 && energy[i] > options.audio_onset_ratio * background &&
        t - last_event > 150.0) {
      // Onset: the first sample in this hop or the next reaching half the peak of the next 10 ms.
      const std::size_t start = (i - 1) * hop;
      const std::size_t end = std::min(mono.size(), i * hop + static_cast<std::size_t>(rate / 100));
      float peak = 0.0f;
      for (std::size_t k = start; k < end; ++k) peak = std::max(peak, std::abs(mono[k]));
      std::size_t k = start;
      while (k < end && std::abs(mono[k]) < 0.5f * peak) ++k;
      events.push_back(double(k) * 1000.0 / rate);
      last_event = t;
    }
  }
  return events;
}

SyncResult matchTaps(const std::vector<double>& accel_ms, const std::vector<double>& audio_ms,
                     const SyncOptions& options) {
  throwIfInvalid(options.validate(), "sync options");
  SyncResult best;
  best.offset_ms = options.fallback_offset_ms;
  best.accel_taps = static_cast<int>(accel_ms.size());
  best.audio_taps = static_cast<int>(audio_ms.size());
  // Count one-to-one matches for an offset; returns matched count and the mean/RMS residual.
  auto score = [&](double offset, double& mean, double& rms) {
    int count = 0;
    double sum = 0.0, sum2 = 0.0;
    std::vector<bool> used(audio_ms.size(), false);
    for (double a : accel_ms) {
      int pick = -1;
      double pick_d = options.tolerance_ms;
      for (std::size_t j = 0; j < audio_ms.size(); ++j) {
        const double d = a - offset - audio_ms[j];
        if (!used[j] && std::abs(d) <= pick_d) pick = static_cast<int>(j), pick_d = std::abs(d);
      }
      if (pick >= 0) {
        used[static_cast<std::size_t>(pick)] = true;
        const double d = a - offset - audio_ms[static_cast<std::size_t>(pick)];
        ++count, sum += d, sum2 += d * d;
      }
    }
    mean = count ? sum / count : 0.0;
    rms = count ? std::sqrt(std::max(0.0, sum2 / count - mean * mean)) : 0.0;
    return count;
  };
  int best_count = 0, runner_up = 0;
  double best_offset = 0.0, best_rms = 1e18;
  for (double a : accel_ms) {
    for (double v : audio_ms) {
      double c = a - v;
      if (std::abs(c) > options.max_offset_ms) continue;
      double mean = 0, rms = 0;
      int count = score(c, mean, rms);
      c += mean;  // refine on the matched taps
      count = score(c, mean, rms);
      if (count > best_count || (count == best_count && rms < best_rms)) {
        if (std::abs(c - best_offset) > 2 * options.tolerance_ms) runner_up = best_count;
        best_count = count, best_offset = c + mean, best_rms = rms;
      } else if (std::abs(c - best_offset) > 2 * options.tolerance_ms) {
        runner_up = std::max(runner_up, count);
      }
    }
  }
  best.matched = best_count;
  // Confidence counts the accelerometer's taps: speech adds sound onsets that no tap made, but
  // only a tap makes an accelerometer spike, so every spike should find its sound.
  const int seen = best.accel_taps;
  double confidence = seen > 0 ? double(best_count) / seen : 0.0;
  if (runner_up >= best_count) confidence *= 0.5;
  best.confidence = confidence;
  best.residual_ms = best_rms < 1e17 ? best_rms : 0.0;
  if (best_count >= options.min_matches && confidence >= options.min_confidence) {
    best.estimated = true;
    best.offset_ms = best_offset;
  }
  return best;
}

SyncResult estimateSyncOffset(const std::vector<ImuSample>& samples, const std::vector<float>& mono,
                              int sample_rate_hz, const SyncOptions& options) {
  return matchTaps(detectAccelTaps(samples, options),
                   detectAudioTaps(mono, sample_rate_hz, options), options);
}

}  // namespace ilme::sensors
