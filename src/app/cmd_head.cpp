// `ilme head SENSORFILE... -o head.csv`: head rotation from the phone's (or camera's) sensors,
// on the video's time base (docs/head.md).
#include <cmath>
#include <filesystem>
#include <optional>

#include "cli.hpp"
#include "commands.hpp"
#include "ilme/media/audio_track.hpp"
#include "ilme/model/csv.hpp"
#include "ilme/pipeline/animate.hpp"
#include "ilme/sensors/head.hpp"
#include "ilme/sensors/head_csv.hpp"
#include "ilme/sensors/readers.hpp"

namespace ilme::app {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

int runHead(const QStringList& args) {
  QCommandLineParser parser;
  setupParser(parser,
              "Head rotation from sensor logs (generic CSV, Sensor Logger folder or zip, phyphox, "
              "GoPro MP4) written as a head CSV on the video's time base.");
  parser.addPositionalArgument("SENSORFILE", "sensor files, a folder, a .zip or a GoPro video",
                               "SENSORFILE...");
  parser.addOptions({
      {{"o", "output"}, "head CSV to write", "FILE"},
      {"format", "auto (default), generic-csv, sensor-logger, phyphox, gpmf", "FORMAT", "auto"},
      {"mode",
       "tilt (thesis), imu6, imu9, phone (the phone's own attitude, Orientation.csv) (default: "
       "imu9 with a magnetometer, else imu6; phone when the export has no accelerometer)",
       "MODE"},
      {"platform",
       "Sensor Logger export made on: auto (default: Metadata.csv, else told by the files), "
       "android or ios",
       "NAME", "auto"},
      {"video", "the video: sync from tap gestures in its audio", "VIDEO"},
      {"offset-ms",
       "the sensor log started this long before the video, ms (default 0; the thesis phone "
       "500); with --video, the fallback when no taps are found",
       "MS"},
      {"frame", "head (default) or world (sensor orientation in east-north-up, for scoring)",
       "FRAME", "head"},
      {"neutral", "video time of the neutral pose, s (it becomes yaw = pitch = roll = 0)", "T"},
      {"mounting",
       "portrait (default), landscape-left, landscape-right, selfie, or qw,qx,qy,qz "
       "head_from_phone",
       "NAME", "portrait"},
      {"gyro-delay-ms",
       "the gyroscope lags the accelerometer and magnetometer by this much (its filter's delay, "
       "from the data sheet), ms (default 0)",
       "MS", "0"},
      {"no-clamp", "do not clamp angles to the neck limits"},
      {"max-yaw", "neck limit |yaw|, deg (default 80)", "DEG", "80"},
      {"max-pitch-down", "neck limit pitch down, deg (default 60)", "DEG", "60"},
      {"max-pitch-up", "neck limit pitch up, deg (default 60)", "DEG", "60"},
      {"max-roll", "neck limit |roll|, deg (default 45)", "DEG", "45"},
      {"rate", "head frames per second, 0 = one per sensor sample (default 100)", "HZ", "100"},
      {"map", "generic CSV column mapping: time=COL, accel=X,Y,Z, gyro=X,Y,Z, mag=X,Y,Z", "ENTRY"},
      {"accel-unit", "generic CSV accelerometer unit: m/s2 (default) or g", "UNIT", "m/s2"},
      {"gyro-unit", "generic CSV gyroscope unit: rad/s (default) or deg/s", "UNIT", "rad/s"},
      {"mag-unit", "generic CSV magnetometer unit: uT (default), nT or gauss", "UNIT", "uT"},
      {"write-sensors", "also write the merged samples as a generic sensor CSV", "FILE"},
  });
  if (auto done = parseArguments(parser, args)) return *done;

  return runGuarded("head", [&]() -> int {
    const QStringList files = parser.positionalArguments();
    if (files.isEmpty()) throw UsageError{"give at least one SENSORFILE"};
    if (!parser.isSet("output")) throw UsageError{"give the head CSV to write with -o FILE"};
    const std::filesystem::path output = optionPath(parser, "output");

    sensors::ReadOptions read;
    try {
      read.format = sensors::sensorFormatFromString(optionString(parser, "format"));
      read.platform = sensors::phonePlatformFromString(optionString(parser, "platform"));
      for (const QString& m : parser.values("map")) read.generic.applyMapping(m.toStdString());
    } catch (const InputError& e) {
      throw UsageError{e.what()};
    }
    const std::string au = optionString(parser, "accel-unit");
    const std::string gu = optionString(parser, "gyro-unit");
    const std::string mu = optionString(parser, "mag-unit");
    if (au == "g")
      read.generic.accel_unit_m_per_s2 = 9.80665;
    else if (au != "m/s2")
      throw UsageError{"--accel-unit must be m/s2 or g"};
    if (gu == "deg/s")
      read.generic.gyro_unit_rad_per_s = kPi / 180.0;
    else if (gu != "rad/s")
      throw UsageError{"--gyro-unit must be rad/s or deg/s"};
    if (mu == "nT")
      read.generic.mag_unit_ut = 0.001;
    else if (mu == "gauss")
      read.generic.mag_unit_ut = 100.0;
    else if (mu != "uT")
      throw UsageError{"--mag-unit must be uT, nT or gauss"};

    sensors::HeadOptions head;
    try {
      if (parser.isSet("mode"))
        head.mode = sensors::headModeFromString(optionString(parser, "mode"));
      head.mounting = sensors::mountingFromString(optionString(parser, "mounting"));
    } catch (const InputError& e) {
      throw UsageError{e.what()};
    }
    head.fusion.gyro_delay_s = optionDouble(parser, "gyro-delay-ms") / 1000.0;
    if (!(std::abs(head.fusion.gyro_delay_s) <= 0.1)) {
      throw UsageError{"--gyro-delay-ms must be within +-100 ms"};
    }
    const std::string frame = optionString(parser, "frame");
    if (frame == "world")
      head.frame = sensors::HeadFrame::world;
    else if (frame != "head")
      throw UsageError{"--frame must be head or world"};
    if (parser.isSet("neutral")) head.neutral_s = optionDouble(parser, "neutral");
    head.limits.enabled = !parser.isSet("no-clamp");
    head.limits.yaw_deg = optionDouble(parser, "max-yaw");
    head.limits.pitch_down_deg = optionDouble(parser, "max-pitch-down");
    head.limits.pitch_up_deg = optionDouble(parser, "max-pitch-up");
    head.limits.roll_deg = optionDouble(parser, "max-roll");
    head.output_rate_hz = optionDouble(parser, "rate");
    const double given_offset = parser.isSet("offset-ms") ? optionDouble(parser, "offset-ms") : 0.0;
    head.offset_ms = given_offset;  // checked here; headFromRecording sets the synced one
    if (auto s = head.validate(); !s.isOk()) throw UsageError{s.message()};

    std::vector<std::filesystem::path> paths;
    for (const QString& f : files) paths.emplace_back(f.toStdString());
    const sensors::ImuRecording recording = sensors::readSensors(paths, read);
    say(recording.brief());
    for (const std::string& note : recording.notes) say(note);
    if (parser.isSet("write-sensors")) {
      sensors::writeGenericCsv(recording, optionPath(parser, "write-sensors"));
    }

    std::optional<media::AudioTrack> audio;
    if (parser.isSet("video") && !recording.clock_is_video) {
      media::AudioDecodeOptions audio_options;
      audio_options.sample_rate_hz = 48000;
      audio_options.mono = true;
      audio = media::AudioTrack::decode(optionPath(parser, "video"), audio_options);
    }
    pipeline::HeadSync sync;
    sync.taps = audio.has_value();
    sync.offset_ms = given_offset;

    ProgressLine line("head");
    const pipeline::ProjectHead result = pipeline::headFromRecording(
        recording, head, sync, audio ? &*audio : nullptr, line.progress());
    line.finish();
    if (result.camera_clock) say("the sensors were recorded by the camera itself: no sync needed");
    if (result.sync) say(result.sync->brief());
    sensors::writeHeadCsv(result.head, output);
    say(result.summary.brief());
    for (const std::string& caution : result.summary.cautions()) say(caution);
    for (const sensors::ReferenceAgreement& r : result.summary.references) {
      if (r.disagrees()) {
        say("warning: the estimate is " +
            formatFixed(*(r.inclination_rms_deg ? r.inclination_rms_deg : r.rotation_rms_deg), 1) +
            " deg RMS from " + r.name +
            ": check --platform and --format before using this head CSV");
      }
    }
    say("wrote " + output.string());
    return kExitOk;
  });
}

}  // namespace ilme::app
