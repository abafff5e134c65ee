// Orientation from the gyroscope, kept from drifting by gravity (imu6) and magnetic north (imu9).
//
// Ilme's own complementary filter (docs/head.md "Modes"):
//  - strapdown: the orientation turns by the bias-corrected gyroscope each sample;
//  - tilt: the accelerometer's specific force, rotated into the world frame, pulls the estimate's
//    "up" toward it, linearly (the correction is the cross product with the force itself, not
//    with its direction), so that linear accelerations average out in the world frame: their mean
//    over a time T is the change of velocity over T, and a head's velocity is bounded. The
//    strength is scheduled by how much the head is accelerating (a Kalman filter's gain falls as
//    its measurement's noise grows): time constant `tau_accel_s` during gentle motion, up to
//    `tau_accel_max_s` while the head runs, jumps or is shaken. No sample is selected by its
//    magnitude: a sample in a hard downward acceleration can read exactly 1 g with its direction
//    far off, and selecting such samples biased the tilt by tens of degrees (BROAD trial 16);
//  - heading (imu9): the magnetometer's horizontal part, in the world frame, pulls north with
//    `tau_mag_s`, turning the estimate about the vertical only, so a bad magnetometer can never
//    tilt it; a field whose magnitude or dip angle departs from the learnt local field (metal, a
//    magnet in the room) is ignored, the gyroscope holding the heading, until it returns;
//  - gyroscope bias: the mean rate while the sensor is at rest (gyro and accelerometer steady
//    for `rest_min_s`), and slowly from the tilt and heading corrections while moving.
// Offline (`estimateOrientation`) removes a constant magnetometer offset when one is clearly there
// (a sphere fit, or the field's turning against the gyroscope's), runs forward, backward and
// forward again and averages the last two passes, which removes the filter's lag and lets the
// start benefit from the whole recording.
//
// Frames: the world is east-north-up (x east, y north, z up); the result rotates sensor-frame
// vectors into the world (`world_from_sensor`). Without a magnetometer (imu6) the heading is that
// of the first sample's horizontal sensor x axis turned to east (arbitrary but fixed).
#pragma once

#include <cstdint>
#include <deque>
#include <glm/gtc/quaternion.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ilme/model/progress.hpp"
#include "ilme/model/status.hpp"
#include "ilme/sensors/imu_sample.hpp"

namespace ilme::sensors {

struct FusionOptions {
  bool use_magnetometer = true;  // imu9 when true and the samples have one, else imu6
  // Tilt correction time constant while the head moves gently (nods, turns, walking), s; lower
  // trusts gravity more. Against the gyroscope's scale error in fast turns (BROAD's sensor drifts
  // about 4 deg in 3 minutes of slow turning on the gyroscope alone).
  double tau_accel_s = 1.5;
  // Linear acceleration at which the tilt correction starts to weaken, m/s^2: the time constant
  // is tau_accel_s * sqrt(1 + (a_lin / this)^2), a_lin the recent peak of |world-frame specific
  // force - gravity|. Nods and walking stay below about 2 (time constant 1.5..2 s); running,
  // jumping, a fight or a shaken helmet reach 10..50 (8..40 s), where the world-frame mean of
  // the linear acceleration, (change of velocity) / (time constant), is a fraction of a degree.
  double accel_motion_ref_m_per_s2 = 2.0;
  // How long that peak is held (it decays with this time constant), s: back-and-forth motion
  // passes through zero linear acceleration twice a cycle; holding the peak for about a cycle of
  // the slowest such motion (1 Hz) keeps the gain from jumping up at each zero crossing, and a
  // tap or a bump discounts the accelerometer for about a second after it.
  double accel_motion_hold_s = 1.0;
  double tau_accel_max_s = 60.0;  // the longest tilt time constant, s: beyond it the gyroscope's
                                  // bias error (0.02 deg/s after a rest) would tilt more than the
                                  // linear acceleration does
  double accel_lowpass_s = 0.0;   // world-frame low-pass of the accelerometer before the
                                  // correction, s; 0 = off (the scheduled gain already averages)
  // Rest detection lets a short accelerometer spike (a tap, |a - its low-pass| beyond this,
  // m/s^2) neither break nor extend a still period, while spikes fill at most
  // `rest_spike_max_s` of the last second or so (s): taps take a few tens of ms each; more is
  // the head being carried or shaken without turning, which is no rest.
  double rest_spike_m_per_s2 = 4.0;
  double rest_spike_max_s = 0.25;
  double report_span_s = 2.0;       // diagnostics list the spans where the accelerometer or the
                                    // magnetometer was ignored for at least this long, s
  double tau_mag_s = 20.0;          // heading correction time constant, s; lower trusts north more
  double mag_norm_tolerance = 0.1;  // disturbed when |m| departs by more than this fraction
  double mag_dip_tolerance_deg = 8.0;  // ... or the dip angle by more than this, deg
  double mag_reaccept_s = 60.0;        // a changed field steady this long becomes the new reference
  double rest_gyro_deg_per_s = 1.5;    // at rest: low-passed |gyro| below this, deg/s
  double rest_accel_m_per_s2 = 0.4;    // ... and |a - low-passed a| below this, m/s^2
  double rest_min_s = 1.5;             // ... for at least this long, s
  double bias_gain_motion = 0.0;       // bias learning from corrections while moving, 1/s^2;
                                       // 0 learns bias only at rest
  double max_bias_deg_per_s = 5.0;     // the bias estimate is clamped to this, deg/s
  glm::dvec3 lever_arm_m{0.0};         // rotation centre to the sensor, sensor axes, m: removes the
                                       // sensor's swing (centripetal and tangential) acceleration;
                                       // 0 = off. A helmet phone: about 0.37 forward, 0.12 up
  bool offline_smoothing = true;       // forward-backward (offline); false = one causal pass
  bool mag_hard_iron = true;           // offline: remove a constant magnetometer offset (sphere fit
                                       // over the recording, else from the field's turning against
                                       // the gyroscope's) when the recording turns enough for it
                                       // and the offset explains the spread of |m|
  // ...the latter only when it is at least this large, uT: a calibrated magnetometer keeps a
  // residual of 1..2 uT that its own north (and a reference system aligned with it) includes;
  // an attached phone or magnet adds more (BROAD: 1.8 uT with nothing attached, 2.9 with a
  // vibrating phone, 16 with a magnet 2 cm away).
  double mag_offset_min_ut = 2.5;
  double gyro_delay_s = 0.0;  // the gyroscope's readings lag the accelerometer's, the
                              // magnetometer's and their timestamps by this much (the group delay
                              // of its internal low-pass filter; data sheets give 1..10 ms), s;
                              // each gyroscope reading is then taken this much later. 0 = none
  bool mag_lag_auto = true;   // offline: measure how long the magnetometer lags the gyroscope
                              // (estimateMagnetometerLag) and read it that much later

  Status validate() const;
};

// A stretch of the recording, on the sensor's clock, s.
struct TimeSpan {
  double start_s = 0.0;
  double end_s = 0.0;
  double length() const { return end_s - start_s; }
};

struct FusionDiagnostics {
  std::int64_t samples = 0;
  // Samples whose accelerometer was practically ignored: linear acceleration past about 1 g, the
  // tilt correction under a fifth of its strength in gentle motion (taps, bumps, running; the
  // gyroscope holds the tilt).
  std::int64_t accel_rejected = 0;
  std::int64_t mag_rejected = 0;  // samples whose magnetometer was ignored (disturbed)
  std::int64_t rest_samples = 0;  // samples detected at rest
  // Where the accelerometer or the magnetometer was ignored for at least
  // FusionOptions::report_span_s: there the head's tilt (or heading) followed the gyroscope alone.
  std::vector<TimeSpan> accel_ignored_spans;
  std::vector<TimeSpan> mag_ignored_spans;
  double report_span_s = 0.0;  // the shortest span listed (FusionOptions::report_span_s), s
  bool used_magnetometer = false;
  glm::dvec3 gyro_bias_rad_per_s{0.0};  // final bias estimate
  bool mag_offset_applied = false;      // a hard-iron offset was fitted and removed
  glm::dvec3 mag_offset_ut{0.0};
  double mag_lag_s = 0.0;  // the magnetometer lag measured and cancelled (mag_lag_auto)
  std::string brief() const;
};

// The causal filter (one pass). Feed samples in time order.
class OrientationFusion {
 public:
  explicit OrientationFusion(const FusionOptions& options);
  // Starts at this orientation and bias (the offline passes hand their state on).
  void reset(const glm::dquat& world_from_sensor, const glm::dvec3& gyro_bias_rad_per_s);
  // Initializes from an averaged accelerometer (and magnetometer) reading at rest.
  void initialize(const glm::dvec3& accel, const glm::dvec3* mag);
  // dt_s: time since the previous sample (0 for the first).
  void update(const ImuSample& sample, double dt_s);

  glm::dquat world_from_sensor() const { return q_; }
  glm::dvec3 gyroBias() const { return bias_; }
  bool atRest() const { return rest_time_s_ >= options_.rest_min_s; }
  const FusionDiagnostics& diagnostics() const { return diag_; }

 private:
  FusionOptions options_;
  glm::dquat q_{1, 0, 0, 0};
  glm::dvec3 bias_{0.0};
  glm::dvec3 accel_lp_world_{0.0, 0.0, kStandardGravity};
  glm::dvec3 gyro_lp_{0.0};
  glm::dvec3 accel_lp_sensor_{0.0};
  bool lp_ready_ = false;
  double rest_time_s_ = 0.0;
  glm::dvec3 rest_gyro_sum_{0.0};
  std::int64_t rest_count_ = 0;
  std::deque<std::pair<double, glm::dvec3>> rest_recent_;  // the last 0.5 s of a still period
  double clock_s_ = 0.0, rest_start_s_ = 0.0;
  glm::dvec3 angular_accel_{0.0}, last_rate_{0.0};
  double spike_s_ = 0.0;             // accelerometer spike time over about the last second, s
  double accel_motion_m2_s4_ = 0.0;  // held peak of |linear acceleration|^2
  double mag_ref_norm_ut_ = 0.0;
  double mag_ref_dip_rad_ = 0.0;
  bool mag_ref_ready_ = false;
  double mag_disturbed_s_ = 0.0;
  double mag_candidate_norm_ = 0.0, mag_candidate_dip_ = 0.0;
  double accel_ignored_from_s_ = -1.0, mag_ignored_from_s_ = -1.0;  // current runs, < 0: none
  FusionDiagnostics diag_;
  void track(bool ignored, double time_s, double& from_s, std::vector<TimeSpan>& spans) const;
};

// Orientation of every sample (world_from_sensor, east-north-up), offline. Samples without a
// gyroscope throw InputError (use the tilt mode). `gyro_delay_s` is applied here, before
// filtering (the causal OrientationFusion reads the samples as they are).
std::vector<glm::dquat> estimateOrientation(const std::vector<ImuSample>& samples,
                                            const FusionOptions& options,
                                            FusionDiagnostics* diagnostics = nullptr,
                                            const Progress& progress = {});

// A constant magnetometer offset (hard iron) from a sphere fit |m - c| = r over the samples;
// nullopt when the samples do not turn enough to know it to within 1 uT, or when removing it leaves
// more than half of the variance of |m| (a calibrated magnetometer: what remains is noise and the
// room's own field, and a fitted "offset" would only turn north by up to a few degrees).
std::optional<glm::dvec3> fitMagnetometerOffset(const std::vector<ImuSample>& samples);

// A constant magnetometer offset from how the field turns against the gyroscope: a constant field
// plus an offset c reads m with dm/dt = -w x (m - c), so c is the least-squares solution over the
// samples turning faster than 10 deg/s (no full sphere of orientations needed, and no linear
// acceleration disturbs it). nullopt with under 5 s of such turning, when c is not known to within
// 0.5 uT, when it is smaller than `min_ut`, or when |m - c| still spreads by more than 5 % of the
// field (the field is not a constant plus an offset: a magnet or metal that changes with the
// head's position, soft iron). Read the magnetometer on the gyroscope's time first (readLater).
std::optional<glm::dvec3> fitMagnetometerOffsetFromTurns(const std::vector<ImuSample>& samples,
                                                         double min_ut);

enum class Reading { gyroscope, magnetometer };

// One sensor's readings as they would be `delay_s` later (linear interpolation between that
// sensor's samples, held at the ends; times unchanged): cancels a sensor that lags the others.
std::vector<ImuSample> readLater(const std::vector<ImuSample>& samples, Reading reading,
                                 double delay_s);

// How long the magnetometer lags the gyroscope, s, from the recording itself: a constant field
// turns in the sensor's axes as dm/dt = -w x (m - c) (no linear acceleration disturbs this), so
// the lag is the shift of the gyroscope that best explains the magnetometer's change while the
// sensor turns. nullopt when the recording turns too little or shows no clear best shift
// (searched within +-50 ms).
std::optional<double> estimateMagnetometerLag(const std::vector<ImuSample>& samples);

// The initial orientation from the first second at rest (accelerometer average, magnetometer
// for north when given), as TRIAD: z up from gravity, y north from the field's horizontal part.
glm::dquat orientationFromGravity(const glm::dvec3& accel, const glm::dvec3* mag);

}  // namespace ilme::sensors
