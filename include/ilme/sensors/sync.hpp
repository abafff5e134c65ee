// Sync of a sensor log with its video (docs/head.md "Sync").
//
// A sync gesture, a few taps on the helmet or the phone at the start, gives sharp spikes in the
// accelerometer (sensor clock) and sharp sounds in the video's audio (video clock). We detect
// both, find the constant offset that lines up the most of them, and report how sure we are.
// Offset convention (as HeadOptions::offset_ms): video time = sensor time - offset_ms, i.e.
// offset_ms is how long the sensor log started before the video (about 500 ms on the thesis
// phone). Without a usable gesture the caller's fallback offset is kept and the result says so.
// All functions take plain arrays, so they are testable without decoding any video.
#pragma once

#include <string>
#include <vector>

#include "ilme/model/status.hpp"
#include "ilme/sensors/imu_sample.hpp"

namespace ilme::sensors {

struct SyncOptions {
  double fallback_offset_ms = 0.0;    // used when no gesture is found, ms
  double max_offset_ms = 20000.0;     // search offsets within +-this, ms
  double tolerance_ms = 30.0;         // a spike and a sound this close are one tap, ms
  int min_matches = 2;                // taps that must line up; 3 taps recommended
  double accel_spike_m_per_s2 = 8.0;  // a tap: |a| this far above its recent level, m/s^2
                                      // (head motion stays below about 5)
  double audio_onset_ratio = 12.0;    // a tap sound: 2 ms energy this many times the last
                                      // 200 ms median energy
  double audio_floor = 0.02;          // ...and an RMS of at least this (full scale 1)
  double min_confidence = 0.5;        // below this the fallback offset is used
  Status validate() const;
};

struct SyncResult {
  double offset_ms = 0.0;    // the offset to use
  bool estimated = false;    // true: from the gesture; false: the fallback
  double confidence = 0.0;   // 0..1: accelerometer taps matched / found, halved when ambiguous
  int accel_taps = 0;        // spikes found in the accelerometer
  int audio_taps = 0;        // sharp sounds found in the audio
  int matched = 0;           // of them lined up by offset_ms
  double residual_ms = 0.0;  // RMS misalignment of the matched taps, ms
  std::string brief() const;
};

// Times (ms, sensor clock) of tap spikes in the accelerometer.
std::vector<double> detectAccelTaps(const std::vector<ImuSample>& samples,
                                    const SyncOptions& options = {});
// Times (ms, from the first audio sample) of sharp sound onsets in mono audio.
std::vector<double> detectAudioTaps(const std::vector<float>& mono, int sample_rate_hz,
                                    const SyncOptions& options = {});
// The offset lining up the two event lists (sensor_ms - video_ms).
SyncResult matchTaps(const std::vector<double>& accel_ms, const std::vector<double>& audio_ms,
                     const SyncOptions& options = {});
// detectAccelTaps + detectAudioTaps + matchTaps.
SyncResult estimateSyncOffset(const std::vector<ImuSample>& samples, const std::vector<float>& mono,
                              int sample_rate_hz, const SyncOptions& options = {});

}  // namespace ilme::sensors
