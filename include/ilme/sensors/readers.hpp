// Readers: one small adapter per sensor file format, all producing an ImuRecording (imu_sample.hpp)
// in SI units on the recording's own clock. `readSensors` picks the reader from the files
// themselves (`SensorFormat::automatic`) or uses the one asked for.
//
// Formats (docs/formats.md "Generic sensor CSV", ../shared/docs/interchange.md):
//  - generic-csv    one CSV, a time column (`time_s`, `time_ms` or `time_us`) and any of the
//                   groups accel_{x,y,z}_m_s2, gyro_{x,y,z}_rad_s, mag_{x,y,z}_uT; an empty cell
//                   means "not measured in this row". Other names and units through
//                   GenericCsvOptions (`--map`, `--accel-unit`, ...).
//  - sensor-logger  the Sensor Logger app (Android, iOS): a folder or .zip holding
//                   Accelerometer.csv (gravity removed), Gravity.csv, Gyroscope.csv,
//                   Magnetometer.csv with `time,seconds_elapsed,z,y,x`, and on iOS
//                   AccelerometerUncalibrated.csv (gravity included, in g),
//                   GyroscopeUncalibrated.csv, Metadata.csv; Orientation.csv (the phone's own
//                   attitude, qw, qx, qy, qz) becomes a DeviceReference (reference.hpp). The
//                   accelerometer is the raw one where the export has it, else user
//                   acceleration + gravity; g units are converted, and iOS's sign (Core Motion:
//                   gravity toward the Earth) is turned into the convention used here (+9.81
//                   up). The platform: ReadOptions::platform, else Metadata.csv's `platform`,
//                   else g units (only iOS writes them), else the phone's attitude (its z axis
//                   is up on both platforms: the accelerometer's sign against it), else Android
//                   assumed; the choice and how it was made is a note on the recording.
//  - phyphox        one CSV per sensor with `"Time (s)","X (m/s^2)",...` (accelerometer with
//                   gravity, rad/s, µT), given as files, a folder or a .zip; the sensor is told by
//                   the header's units.
//  - gpmf           a GoPro MP4/MOV: the `gpmd` data track's ACCL, GYRO (and MAGN) streams,
//                   scaled by SCAL, axes reordered by ORIN; CORI and GRAV become
//                   DeviceReferences. Sample times from each payload's STMP where the camera
//                   writes it (HERO8 and later, MAX), else from the running sample count (TSMP)
//                   against the payloads' times; its clock is the video's clock
//                   (ImuRecording::clock_is_video). Details in gpmf.cpp and docs/formats.md.
// Streams of different rates are merged onto one time base (mergeStreams).
//
// Errors: InputError naming the file (and line) and the problem: missing columns, NaN or text in
// a number cell, time going backwards, an empty file, a file whose values do not fit the sensor
// it is read as (a gyroscope file where an accelerometer was expected).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ilme/model/status.hpp"
#include "ilme/sensors/imu_sample.hpp"

namespace ilme::sensors {

enum class SensorFormat { automatic, generic_csv, sensor_logger, phyphox, gpmf };

// The phone a Sensor Logger export was made on: its accelerometer's sign convention.
enum class PhonePlatform { automatic, android, ios };
// "auto", "android", "ios".
std::string_view toString(PhonePlatform platform);
// The inverse of toString; throws InputError listing the names.
PhonePlatform phonePlatformFromString(std::string_view text);

// "auto", "generic-csv", "sensor-logger", "phyphox", "gpmf".
std::string_view toString(SensorFormat format);
// The inverse of toString; throws InputError listing the names.
SensorFormat sensorFormatFromString(std::string_view text);

// Column names and units of a generic CSV. Empty names mean "the default names".
struct GenericCsvOptions {
  std::string time_column;   // default: the first of time_s, time_ms, time_us, time
  double time_unit_s = 0.0;  // seconds per time unit; 0 = from the name (time = seconds)
  std::vector<std::string> accel_columns;  // x, y, z; default accel_{x,y,z}_m_s2 or accel_{x,y,z}
  std::vector<std::string> gyro_columns;   // default gyro_{x,y,z}_rad_s or gyro_{x,y,z}
  std::vector<std::string> mag_columns;    // default mag_{x,y,z}_uT or mag_{x,y,z}
  double accel_unit_m_per_s2 = 1.0;        // m/s^2 per file unit: 1 (m/s^2) or 9.80665 (g)
  double gyro_unit_rad_per_s = 1.0;        // rad/s per file unit: 1 (rad/s) or pi/180 (deg/s)
  double mag_unit_ut = 1.0;                // uT per file unit: 1 (uT), 100 (gauss), 0.001 (nT)

  Status validate() const;
  // Applies one "--map" entry: "time=COL", "accel=X,Y,Z", "gyro=X,Y,Z", "mag=X,Y,Z".
  // Throws InputError for anything else.
  void applyMapping(std::string_view entry);
};

struct ReadOptions {
  SensorFormat format = SensorFormat::automatic;  // automatic = told by the files' contents
  // Sensor Logger: the phone's platform; automatic = Metadata.csv, else told by the files.
  PhonePlatform platform = PhonePlatform::automatic;
  GenericCsvOptions generic;
  // Sanity checks on what an accelerometer must read: a median magnitude outside
  // [0.5, 2] x gravity means the file is not an accelerometer in m/s^2 (or the unit is wrong).
  bool check_accel_magnitude = true;

  Status validate() const;
};

// One sensor's samples as read, before merging: time in us, value in SI units.
struct SensorStream {
  std::vector<std::int64_t> time_us;
  std::vector<glm::dvec3> values;
  std::string source;  // file it came from, for messages
  bool empty() const { return time_us.empty(); }
  double rateHz() const;
};

// Merges streams of different rates onto one time base: the gyroscope's times (else the
// accelerometer's, else the magnetometer's); the other streams are interpolated linearly at
// those times and flagged absent outside their own time span or across gaps longer than 0.2 s.
std::vector<ImuSample> mergeStreams(const SensorStream& accel, const SensorStream& gyro,
                                    const SensorStream& mag);

// Reads one or more paths: CSV files, a folder, a .zip, or an MP4/MOV with GPMF. All paths must
// be of one format. Throws InputError as described above.
ImuRecording readSensors(const std::vector<std::filesystem::path>& paths,
                         const ReadOptions& options = {});

// The individual readers (readSensors dispatches to these).
ImuRecording readGenericCsv(const std::filesystem::path& path, const GenericCsvOptions& options);
// readGenericCsv of the file's text in memory; `name` stands for the file in messages.
ImuRecording parseGenericCsv(const std::string& text, const std::string& name,
                             const GenericCsvOptions& options);
ImuRecording readGpmf(const std::filesystem::path& path);
// readGpmf of an MP4 held in memory (FFmpeg reads it through custom I/O, no file or protocol);
// `name` stands for the file in messages.
ImuRecording parseGpmf(const std::string& bytes, const std::string& name);

// One GPMF payload (a sample of the MP4's gpmd track) and its time span on the video's clock.
struct GpmfPayload {
  double time_s = 0.0;
  double duration_s = 0.0;
  std::string bytes;  // the KLV records, big-endian, as stored
};
// The payloads of one take, as readGpmf reads them after demuxing; `source` names the file in
// messages and notes. A stream of an unexpected layout is left out with a note; no usable ACCL or
// GYRO throws InputError.
ImuRecording readGpmfPayloads(const std::vector<GpmfPayload>& payloads, const std::string& source);

// Writes a generic sensor CSV (time_s plus the groups present in any sample; empty cells where a
// sample lacks one), atomically. readGenericCsv reads it back.
void writeGenericCsv(const ImuRecording& recording, const std::filesystem::path& path);

}  // namespace ilme::sensors
