#include "ilme/sensors/readers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <limits>
#include <map>
#include <optional>

#include "ilme/model/atomic_file.hpp"
#include "ilme/model/csv.hpp"
#include "ilme/sensors/reference.hpp"
#include "zip_archive.hpp"

namespace ilme::sensors {

namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool contains(std::string_view hay, std::string_view needle) {
  return hay.find(needle) != std::string_view::npos;
}

// Adds a sample to a stream, enforcing time order; exact repeats of the last time are dropped.
void push(SensorStream& s, std::int64_t t_us, const glm::dvec3& v, const CsvReader& csv) {
  if (!s.time_us.empty()) {
    if (t_us < s.time_us.back()) {
      csv.fail("time goes backwards (" + formatFixed(t_us * 1e-6, 6) + " s after " +
               formatFixed(s.time_us.back() * 1e-6, 6) +
               " s); rows must be in time order: sort the file by time");
    }
    if (t_us == s.time_us.back()) return;
  }
  s.time_us.push_back(t_us);
  s.values.push_back(v);
}

// Microseconds of a time in seconds; beyond +-9e12 s (285,000 years) no int64 holds it and llround
// gives no number, so such a time is refused by the caller (timeOk).
bool timeOk(double seconds) { return std::abs(seconds) < 9.0e12; }
std::int64_t toUs(double seconds) { return std::llround(seconds * 1e6); }
// The row's time in microseconds, or the row refused naming the file and line.
std::int64_t rowUs(const CsvReader& csv, double seconds) {
  if (!timeOk(seconds)) {
    csv.fail("the time " + formatNumber(seconds) +
             " s is beyond any recording; check the time column and its unit");
  }
  return toUs(seconds);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

double medianNorm(const SensorStream& s) {
  std::vector<double> n;
  n.reserve(s.values.size());
  for (const auto& v : s.values) n.push_back(glm::length(v));
  return median(std::move(n));
}

// An accelerometer (gravity included) reads about 9.81 m/s^2 on average; anything far from it is
// a wrong file or unit.
void checkAccelerometer(const SensorStream& accel, bool enabled) {
  if (!enabled || accel.empty()) return;
  const double m = medianNorm(accel);
  if (m >= 0.5 * kStandardGravity && m <= 2.0 * kStandardGravity) return;
  std::string hint;
  if (m < 0.1 * kStandardGravity) {
    hint =
        "this looks like a gyroscope, a magnetometer or gravity-free (linear) acceleration, "
        "not an accelerometer that includes gravity: pass the accelerometer file";
  } else if (m > 0.5 && m < 2.0) {
    hint = "the values look like units of g: pass --accel-unit g";
  } else {
    hint = "check the file and the accelerometer unit (--accel-unit)";
  }
  throw InputError(accel.source + ": lines 2-" + std::to_string(accel.time_us.size() + 1) +
                   ": the accelerometer's median magnitude is " + formatFixed(m, 3) +
                   " m/s^2, an accelerometer at rest reads about 9.81; " + hint);
}

void finish(ImuRecording& rec, const SensorStream& accel, const SensorStream& gyro,
            const SensorStream& mag) {
  rec.accel_rate_hz = accel.rateHz();
  rec.gyro_rate_hz = gyro.rateHz();
  rec.mag_rate_hz = mag.rateHz();
  rec.samples = mergeStreams(accel, gyro, mag);
  // An export with only the phone's attitude is still a recording (ilme head --mode phone).
  if (rec.samples.empty() && rec.references.empty()) {
    throw InputError(rec.source + ": no sensor samples; the file is empty or has only a header");
  }
}

// ---------------------------------------------------------------------------------------------
// Generic CSV

struct GroupColumns {
  std::optional<std::size_t> x, y, z;
  bool found() const { return x && y && z; }
};

GroupColumns findGroup(const CsvReader& csv, const std::vector<std::string>& names,
                       const std::vector<std::vector<std::string>>& defaults, const char* what) {
  GroupColumns g;
  if (!names.empty()) {
    g.x = csv.requireColumn(names.at(0));
    g.y = csv.requireColumn(names.at(1));
    g.z = csv.requireColumn(names.at(2));
    return g;
  }
  for (const auto& d : defaults) {
    GroupColumns c{csv.column(d[0]), csv.column(d[1]), csv.column(d[2])};
    if (c.found()) return c;
    const int some = (c.x ? 1 : 0) + (c.y ? 1 : 0) + (c.z ? 1 : 0);
    if (some > 0) {
      throw InputError(csv.path().string() + ":1: the " + what + " needs the columns " + d[0] +
                       ", " + d[1] + " and " + d[2] + "; the header has only some of them");
    }
  }
  return g;
}

std::optional<glm::dvec3> readGroup(const CsvReader& csv, const GroupColumns& g, double scale,
                                    const char* what) {
  if (!g.found()) return std::nullopt;
  const int empty =
      (csv.isEmpty(*g.x) ? 1 : 0) + (csv.isEmpty(*g.y) ? 1 : 0) + (csv.isEmpty(*g.z) ? 1 : 0);
  if (empty == 3) return std::nullopt;
  if (empty != 0) csv.fail(std::string("the ") + what + " has an empty cell among x, y, z");
  return glm::dvec3(csv.number(*g.x), csv.number(*g.y), csv.number(*g.z)) * scale;
}

bool isGenericHeader(const std::vector<std::string>& header) {
  for (const auto& h : header) {
    const std::string l = lower(h);
    if (l == "time_s" || l == "time_ms" || l == "time_us" || l == "time") return true;
  }
  return false;
}

// ---------------------------------------------------------------------------------------------
// Sensor Logger and phyphox: one CSV per sensor.

enum class Kind {
  accel,        // accelerometer with gravity (phyphox)
  user_accel,   // gravity removed (Sensor Logger's Accelerometer.csv, phyphox "linear")
  raw_accel,    // Sensor Logger's AccelerometerUncalibrated.csv: with gravity, as measured
  gravity,      // the phone's own gravity estimate (Gravity.csv)
  gyro,         // Gyroscope.csv (bias-corrected by the phone)
  raw_gyro,     // GyroscopeUncalibrated.csv
  mag,          // Magnetometer.csv
  raw_mag,      // MagnetometerUncalibrated.csv
  orientation,  // the phone's own attitude (Orientation.csv)
  ignored
};

struct Classified {
  SensorFormat format = SensorFormat::automatic;
  Kind kind = Kind::ignored;
};

std::string stemOf(const std::string& display_name) {
  return fs::path(display_name).stem().string();
}

Classified classify(const std::vector<std::string>& header, const std::string& display_name) {
  Classified c;
  const std::string stem = lower(stemOf(display_name));
  if (!header.empty() && lower(header[0]).rfind("time (s)", 0) == 0 && header.size() >= 4) {
    c.format = SensorFormat::phyphox;
    const std::string x = lower(header[1]);
    if (contains(x, "m/s^2") || contains(x, "m/s²")) {
      c.kind = contains(stem, "linear") ? Kind::user_accel : Kind::accel;
    } else if (contains(x, "rad/s")) {
      c.kind = Kind::gyro;
    } else if (contains(x, "t)")) {  // µT
      c.kind = Kind::mag;
    }
    return c;
  }
  if (std::find(header.begin(), header.end(), "seconds_elapsed") != header.end()) {
    c.format = SensorFormat::sensor_logger;
    if (stem == "accelerometer") c.kind = Kind::user_accel;
    if (stem == "accelerometeruncalibrated") c.kind = Kind::raw_accel;
    if (stem == "gravity") c.kind = Kind::gravity;
    if (stem == "gyroscope") c.kind = Kind::gyro;
    if (stem == "gyroscopeuncalibrated") c.kind = Kind::raw_gyro;
    if (stem == "magnetometer") c.kind = Kind::mag;
    if (stem == "magnetometeruncalibrated") c.kind = Kind::raw_mag;
    if (stem == "orientation") c.kind = Kind::orientation;
    return c;
  }
  if (isGenericHeader(header)) c.format = SensorFormat::generic_csv;
  return c;
}

const char* kindName(Kind k) {
  switch (k) {
    case Kind::accel:
      return "accelerometer";
    case Kind::user_accel:
      return "linear acceleration";
    case Kind::raw_accel:
      return "uncalibrated accelerometer";
    case Kind::gravity:
      return "gravity";
    case Kind::gyro:
      return "gyroscope";
    case Kind::raw_gyro:
      return "uncalibrated gyroscope";
    case Kind::mag:
      return "magnetometer";
    case Kind::raw_mag:
      return "uncalibrated magnetometer";
    case Kind::orientation:
      return "orientation";
    case Kind::ignored:
      break;
  }
  return "unknown";
}

// The sensor a file's name promises, if any.
std::optional<Kind> kindFromName(const std::string& display_name) {
  const std::string s = lower(stemOf(display_name));
  if (contains(s, "linear")) return Kind::user_accel;
  if (contains(s, "accel")) return Kind::accel;
  if (contains(s, "gyro")) return Kind::gyro;
  if (contains(s, "magnet")) return Kind::mag;
  if (contains(s, "gravity")) return Kind::gravity;
  return std::nullopt;
}

// Reads x, y, z (by header names) and a time column in seconds.
SensorStream readXyz(CsvReader& csv, const std::string& display, SensorFormat format) {
  SensorStream s;
  s.source = display;
  std::size_t t = 0, x = 0, y = 0, z = 0;
  if (format == SensorFormat::phyphox) {
    t = 0, x = 1, y = 2, z = 3;
  } else {
    t = csv.requireColumn("seconds_elapsed");
    x = csv.requireColumn("x");
    y = csv.requireColumn("y");
    z = csv.requireColumn("z");
  }
  while (csv.next()) {
    push(s, rowUs(csv, csv.number(t)), glm::dvec3(csv.number(x), csv.number(y), csv.number(z)),
         csv);
  }
  return s;
}

// A CSV to read: a file, or an entry of a zip archive held in memory; `display` names it in
// messages (the file's path, or archive.zip/Accelerometer.csv).
struct CsvSource {
  fs::path path;
  std::string display;
  std::optional<std::string> text;  // the entry's bytes, for a zipped file
};

CsvReader openCsv(const CsvSource& source) {
  return source.text ? CsvReader(source.display, *source.text) : CsvReader(source.path);
}

std::vector<CsvSource> csvFilesIn(const fs::path& dir) {
  std::vector<CsvSource> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file() && lower(e.path().extension().string()) == ".csv") {
      out.push_back({e.path(), e.path().string(), std::nullopt});
    }
  }
  std::sort(out.begin(), out.end(),
            [](const CsvSource& a, const CsvSource& b) { return a.display < b.display; });
  return out;
}

bool isVideoFile(const fs::path& p) {
  const std::string ext = lower(p.extension().string());
  return ext == ".mp4" || ext == ".mov" || ext == ".360" || ext == ".lrv";
}

// Sensor Logger's Metadata.csv: the platform the app ran on ("ios", "android").
struct Metadata {
  std::optional<PhonePlatform> platform;
};

Metadata readMetadata(CsvReader& csv, const std::string& display, std::vector<std::string>& notes) {
  Metadata m;
  const auto column = csv.column("platform");
  if (!column) {
    notes.push_back(display + ":1: no 'platform' column; the platform is told from the files");
    return m;
  }
  if (!csv.next()) {
    notes.push_back(display + ": no row after the header; the platform is told from the files");
    return m;
  }
  const std::string value = lower(std::string(csv.field(*column)));
  if (value == "ios") {
    m.platform = PhonePlatform::ios;
  } else if (value == "android") {
    m.platform = PhonePlatform::android;
  } else {
    notes.push_back(csv.where() + "platform '" + std::string(csv.field(*column)) +
                    "' is neither ios nor android; the platform is told from the files instead "
                    "(pass --platform ios or android to say it)");
  }
  return m;
}

// Sensor Logger's Orientation.csv: the phone's own attitude, columns qw, qx, qy, qz in any order
// (iOS: time,seconds_elapsed,yaw,qx,qz,roll,qw,qy,pitch; Android:
// time,seconds_elapsed,qz,qy,qx,qw,roll,pitch,yaw). Rows that are not a unit quaternion (NaN, an
// empty cell, zeros) are skipped and counted; a file that cannot be used is left out with a note.
std::optional<DeviceReference> readOrientation(CsvReader& csv, const std::string& display,
                                               std::vector<std::string>& notes) {
  const char* names[5] = {"seconds_elapsed", "qw", "qx", "qy", "qz"};
  std::size_t col[5];
  std::string missing;
  for (int k = 0; k < 5; ++k) {
    const auto c = csv.column(names[k]);
    if (!c) missing += (missing.empty() ? "" : ", ") + std::string(names[k]);
    col[k] = c.value_or(0);
  }
  if (!missing.empty()) {
    notes.push_back(display +
                    ":1: the phone's attitude needs the columns seconds_elapsed, qw, "
                    "qx, qy and qz; missing " +
                    missing + "; it is left out (the estimate is made without the cross-check)");
    return std::nullopt;
  }
  DeviceReference ref;
  ref.kind = DeviceReference::Kind::attitude;
  ref.name = "the phone's attitude (" + fs::path(display).filename().string() + ")";
  ref.source = display;
  std::int64_t skipped = 0, first_skipped_line = 0;
  while (csv.next()) {
    double v[5];
    bool ok = true;
    for (int k = 0; k < 5 && ok; ++k) {
      const std::string text(csv.field(col[k]));
      char* end = nullptr;
      v[k] = std::strtod(text.c_str(), &end);
      ok = !text.empty() && end && *end == '\0' && std::isfinite(v[k]);
    }
    glm::dquat q(v[1], v[2], v[3], v[4]);
    const double norm = ok ? glm::length(q) : 0.0;
    ok = ok && timeOk(v[0]);
    const std::int64_t t = ok ? toUs(v[0]) : 0;
    ok = ok && std::abs(norm - 1.0) < 0.01 && (ref.time_us.empty() || t > ref.time_us.back());
    if (!ok) {
      if (skipped++ == 0) first_skipped_line = csv.lineNumber();
      continue;
    }
    ref.time_us.push_back(t);
    ref.world_from_sensor.push_back(q / norm);
  }
  if (skipped > 0) {
    notes.push_back(display + ":" + std::to_string(first_skipped_line) + ": " +
                    std::to_string(skipped) + (skipped == 1 ? " row is" : " rows are") +
                    " not a unit quaternion with a time after the row before (NaN, an empty "
                    "cell, a time going backwards) and " +
                    (skipped == 1 ? "is" : "are") + " left out of the phone's attitude");
  }
  if (ref.time_us.size() < 2) {
    notes.push_back(display + ": fewer than two usable rows; the phone's attitude is left out");
    return std::nullopt;
  }
  return ref;
}

// The stream's value at time t (linear, held at the ends); the stream must not be empty.
glm::dvec3 valueAt(const SensorStream& s, std::int64_t t) {
  const auto it = std::lower_bound(s.time_us.begin(), s.time_us.end(), t);
  if (it == s.time_us.begin()) return s.values.front();
  if (it == s.time_us.end()) return s.values.back();
  const std::size_t j = static_cast<std::size_t>(it - s.time_us.begin());
  const double a = double(t - s.time_us[j - 1]) / double(s.time_us[j] - s.time_us[j - 1]);
  return glm::mix(s.values[j - 1], s.values[j], a);
}

// The share of the accelerometer's samples pointing along the phone's own "up" (its attitude's
// z axis in the phone's axes): near 1 for Android's convention (+9.81 up), near 0 for iOS's
// (gravity toward the Earth). Samples outside the attitude's time span are not counted.
double shareAlongUp(const SensorStream& accel, const DeviceReference& attitude) {
  long along = 0, counted = 0;
  std::size_t j = 0;
  const auto& rt = attitude.time_us;
  for (std::size_t i = 0; i < accel.time_us.size(); ++i) {
    const std::int64_t t = accel.time_us[i];
    if (t < rt.front() || t > rt.back()) continue;
    while (j + 1 < rt.size() && rt[j + 1] <= t) ++j;
    const glm::dvec3 up = glm::conjugate(attitude.world_from_sensor[j]) * glm::dvec3(0, 0, 1);
    ++counted;
    if (glm::dot(up, accel.values[i]) > 0) ++along;
  }
  return counted == 0 ? 0.5 : double(along) / double(counted);
}

ImuRecording readPerSensorFiles(const std::vector<CsvSource>& files, bool explicit_files,
                                const ReadOptions& options, const std::string& source) {
  std::map<Kind, SensorStream> streams;
  SensorFormat format = SensorFormat::automatic;
  std::vector<std::string> notes;
  std::optional<Metadata> metadata;
  std::optional<DeviceReference> orientation;
  for (const CsvSource& f : files) {
    CsvReader csv = openCsv(f);
    if (lower(stemOf(f.display)) == "metadata" &&
        std::find(csv.header().begin(), csv.header().end(), "seconds_elapsed") ==
            csv.header().end()) {
      try {
        metadata = readMetadata(csv, f.display, notes);
      } catch (const InputError& e) {
        notes.push_back(std::string(e.what()) + "; the platform is told from the files instead");
      }
      continue;
    }
    Classified c = classify(csv.header(), f.display);
    if (options.format != SensorFormat::automatic && c.format != options.format) {
      if (explicit_files) {
        throw InputError(f.display + ":1: this is not a " + std::string(toString(options.format)) +
                         " file (its header is not " +
                         "that format's); pass --format auto or the right file");
      }
      continue;
    }
    if (c.format == SensorFormat::generic_csv || c.format == SensorFormat::automatic) {
      if (explicit_files) {
        throw InputError(f.display +
                         ":1: the header is not one of a generic sensor CSV (needs a time_s, "
                         "time_ms or time_us column), Sensor Logger or phyphox file");
      }
      continue;
    }
    if (format != SensorFormat::automatic && c.format != format) {
      throw InputError(f.display + ": is a " + std::string(toString(c.format)) +
                       " file but the others are " + std::string(toString(format)) +
                       "; pass the files of one recording");
    }
    format = c.format;
    if (c.kind == Kind::ignored) {
      if (explicit_files) {
        throw InputError(f.display +
                         ":1: cannot tell which sensor this file holds; name it "
                         "Accelerometer, Gyroscope, Magnetometer, Gravity or Orientation");
      }
      continue;
    }
    if (c.kind == Kind::orientation) {
      if (orientation) {
        throw InputError(f.display + ": a second orientation file; pass one recording at a time");
      }
      try {
        orientation = readOrientation(csv, f.display, notes);
      } catch (const InputError& e) {
        // A broken reference never stops the estimate.
        notes.push_back(std::string(e.what()) +
                        "; the phone's attitude is left out (the estimate is made without "
                        "the cross-check)");
      }
      continue;
    }
    // The header says one sensor, the file's name another: a file given in the wrong place.
    const auto named = kindFromName(f.display);
    if (format == SensorFormat::phyphox && named && *named != c.kind) {
      throw InputError(f.display + ":1: the file is named as a " + kindName(*named) +
                       " but its header holds a " + kindName(c.kind) + " (" + csv.header()[1] +
                       "); pass the " + kindName(*named) + " file");
    }
    if (streams.count(c.kind)) {
      throw InputError(f.display + ": a second " + std::string(kindName(c.kind)) +
                       " file; pass one recording at a time");
    }
    SensorStream s = readXyz(csv, f.display, format);
    if (s.empty()) {
      throw InputError(f.display + ": the " + std::string(kindName(c.kind)) +
                       " file has no rows after the header; record again or remove it");
    }
    streams[c.kind] = std::move(s);
  }
  if (format == SensorFormat::automatic) {
    throw InputError(source +
                     ": no sensor files found (expected Sensor Logger or phyphox CSVs "
                     "such as Accelerometer.csv, Gyroscope.csv)");
  }

  ImuRecording rec;
  rec.format = std::string(toString(format));
  rec.source = source;
  auto stream = [&streams](Kind k) -> const SensorStream* {
    const auto it = streams.find(k);
    return it == streams.end() ? nullptr : &it->second;
  };
  const SensorStream none;
  const SensorStream* gyro = stream(Kind::gyro) ? stream(Kind::gyro) : stream(Kind::raw_gyro);
  const SensorStream* mag = stream(Kind::mag) ? stream(Kind::mag) : stream(Kind::raw_mag);

  // The phone's attitude: which way its quaternion turns is told by the gyroscope where the
  // recording turns enough (both platforms document world_from_sensor, the default).
  if (orientation && gyro) {
    const std::vector<ImuSample> g = mergeStreams(none, *gyro, none);
    if (quaternionSenseFromGyro(g, orientation->time_us, orientation->world_from_sensor) ==
        QuaternionSense::sensor_from_world) {
      for (auto& q : orientation->world_from_sensor) q = glm::conjugate(q);
      notes.push_back(orientation->source +
                      ": the quaternion turns the other way from the gyroscope "
                      "(sensor_from_world); read inverted");
    }
  }
  if (orientation) orientation->has_north = mag != nullptr;

  SensorStream accel;
  if (stream(Kind::accel)) {
    accel = *stream(Kind::accel);
  } else if (format == SensorFormat::sensor_logger &&
             (stream(Kind::raw_accel) || (stream(Kind::user_accel) && stream(Kind::gravity)))) {
    // Sensor Logger: the raw accelerometer where the export has it (what the sensor measured),
    // else user acceleration + the phone's gravity. Units: iOS writes the raw accelerometer in
    // g, gravity and user acceleration in g (older versions) or m/s^2; Android m/s^2. Sign:
    // Android's accelerometer reads +9.81 on the axis pointing up, iOS's (Core Motion) points
    // toward the Earth.
    const SensorStream* raw = stream(Kind::raw_accel);
    const SensorStream* gravity = stream(Kind::gravity);
    const SensorStream* user = stream(Kind::user_accel);
    if (raw) {
      const double m = medianNorm(*raw);
      const double unit = (m > 0.5 && m < 2.0) ? kStandardGravity : 1.0;
      accel.source = raw->source;
      accel.time_us = raw->time_us;
      for (const glm::dvec3& v : raw->values) accel.values.push_back(v * unit);
    } else {
      const double unit = medianNorm(*gravity) < 3.0 ? kStandardGravity : 1.0;
      accel.source = user->source;
      for (std::size_t i = 0; i < user->time_us.size(); ++i) {
        const std::int64_t t = user->time_us[i];
        if (t < gravity->time_us.front() - 200000 || t > gravity->time_us.back() + 200000) {
          continue;
        }
        accel.time_us.push_back(t);
        accel.values.push_back((user->values[i] + valueAt(*gravity, t)) * unit);
      }
    }
    const std::string file = fs::path(accel.source).filename().string();
    // The platform: said by the user, else Metadata.csv, else what only one platform writes
    // (the raw accelerometer or gravity in g: iOS), else the phone's own attitude (its z axis is
    // up on both platforms), else Android's convention assumed.
    PhonePlatform platform = PhonePlatform::android;
    std::string how;
    const double m_raw = raw ? medianNorm(*raw) : 0.0;
    const bool g_units = raw ? (m_raw > 0.5 && m_raw < 2.0) : medianNorm(*gravity) < 3.0;
    if (options.platform != PhonePlatform::automatic) {
      platform = options.platform;
      how = "as --platform says";
      if (metadata && metadata->platform && *metadata->platform != platform) {
        how += " (Metadata.csv says " + std::string(toString(*metadata->platform)) + ")";
      }
    } else if (metadata && metadata->platform) {
      platform = *metadata->platform;
      how = "as Metadata.csv says";
    } else if (g_units) {
      platform = PhonePlatform::ios;
      how = "told by " + file + " in units of g, which only iOS writes";
    } else if (orientation) {
      const double along = shareAlongUp(accel, *orientation);
      platform = along < 0.5 ? PhonePlatform::ios : PhonePlatform::android;
      how = "told by the phone's own attitude (" + orientation->source + "): " + file +
            (along < 0.5 ? " points toward the Earth" : " points up") + " on " +
            formatFixed(100.0 * (along < 0.5 ? 1.0 - along : along), 0) + " % of its samples";
    } else {
      how =
          "assumed: no Metadata.csv, no Orientation.csv and values in m/s^2 do not tell the "
          "platform; if the head comes out upside down, pass --platform ios";
    }
    if (platform == PhonePlatform::ios) {
      for (glm::dvec3& v : accel.values) v = -v;
    }
    notes.push_back(std::string(platform == PhonePlatform::ios ? "iOS" : "Android") +
                    " sign convention (" +
                    (platform == PhonePlatform::ios ? "gravity toward the Earth" : "+9.81 up") +
                    ") for " + file + (raw ? "" : " + Gravity.csv") + ", " + how);
  } else if (stream(Kind::user_accel)) {
    throw InputError(stream(Kind::user_accel)->source +
                     ": this acceleration has gravity removed and no Gravity.csv was given; "
                     "export the recording with gravity (or the raw accelerometer) enabled");
  } else if (stream(Kind::gravity) && format == SensorFormat::sensor_logger) {
    notes.push_back(stream(Kind::gravity)->source +
                    ": gravity without the accelerometer (Accelerometer.csv or "
                    "AccelerometerUncalibrated.csv) is not used");
  }
  accel.source = accel.source.empty() ? source : accel.source;
  checkAccelerometer(accel, options.check_accel_magnitude);
  if (orientation) rec.references.push_back(std::move(*orientation));
  rec.notes = std::move(notes);
  finish(rec, accel, gyro ? *gyro : none, mag ? *mag : none);
  return rec;
}

}  // namespace

// -----------------------------------------------------------------------------------------------

std::string_view toString(SensorFormat format) {
  switch (format) {
    case SensorFormat::automatic:
      return "auto";
    case SensorFormat::generic_csv:
      return "generic-csv";
    case SensorFormat::sensor_logger:
      return "sensor-logger";
    case SensorFormat::phyphox:
      return "phyphox";
    case SensorFormat::gpmf:
      return "gpmf";
  }
  return "auto";
}

std::string_view toString(PhonePlatform platform) {
  switch (platform) {
    case PhonePlatform::automatic:
      return "auto";
    case PhonePlatform::android:
      return "android";
    case PhonePlatform::ios:
      return "ios";
  }
  return "auto";
}

PhonePlatform phonePlatformFromString(std::string_view text) {
  for (PhonePlatform p : {PhonePlatform::automatic, PhonePlatform::android, PhonePlatform::ios}) {
    if (text == toString(p)) return p;
  }
  throw InputError("platform '" + std::string(text) + "' is not one of auto, android, ios");
}

SensorFormat sensorFormatFromString(std::string_view text) {
  for (SensorFormat f : {SensorFormat::automatic, SensorFormat::generic_csv,
                         SensorFormat::sensor_logger, SensorFormat::phyphox, SensorFormat::gpmf}) {
    if (text == toString(f)) return f;
  }
  throw InputError("format '" + std::string(text) +
                   "' is not one of auto, generic-csv, sensor-logger, phyphox, gpmf");
}

Status GenericCsvOptions::validate() const {
  for (const auto* g : {&accel_columns, &gyro_columns, &mag_columns}) {
    if (!g->empty() && g->size() != 3) {
      return Status::invalid("a column mapping needs exactly three names (x, y, z), got " +
                             std::to_string(g->size()));
    }
  }
  if (!(time_unit_s >= 0.0)) return Status::invalid("time_unit_s must be 0 (auto) or positive");
  if (!(accel_unit_m_per_s2 > 0 && gyro_unit_rad_per_s > 0 && mag_unit_ut > 0)) {
    return Status::invalid("unit scales must be positive");
  }
  return Status::ok();
}

void GenericCsvOptions::applyMapping(std::string_view entry) {
  const auto eq = entry.find('=');
  const std::string key = std::string(entry.substr(0, eq));
  const std::vector<std::string> cols = eq == std::string_view::npos
                                            ? std::vector<std::string>{}
                                            : splitCsvLine(entry.substr(eq + 1));
  if (key == "time" && cols.size() == 1) {
    time_column = cols[0];
  } else if ((key == "accel" || key == "gyro" || key == "mag") && cols.size() == 3) {
    (key == "accel" ? accel_columns : key == "gyro" ? gyro_columns : mag_columns) = cols;
  } else {
    throw InputError("column mapping '" + std::string(entry) +
                     "' is not time=COLUMN, accel=X,Y,Z, gyro=X,Y,Z or mag=X,Y,Z");
  }
}

Status ReadOptions::validate() const { return generic.validate(); }

double SensorStream::rateHz() const {
  if (time_us.size() < 2) return 0.0;
  return (time_us.size() - 1) * 1e6 / (double(time_us.back()) - double(time_us.front()));
}

std::vector<ImuSample> mergeStreams(const SensorStream& accel, const SensorStream& gyro,
                                    const SensorStream& mag) {
  const SensorStream& base = !gyro.empty() ? gyro : !accel.empty() ? accel : mag;
  std::vector<ImuSample> out(base.time_us.size());
  const std::int64_t max_gap_us = 200000;
  auto fill = [&](const SensorStream& s, auto setter) {
    if (s.empty()) return;
    std::size_t j = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      const std::int64_t t = base.time_us[i];
      if (&s == &base) {
        setter(out[i], s.values[i]);
        continue;
      }
      while (j + 1 < s.time_us.size() && s.time_us[j + 1] <= t) ++j;
      if (t < s.time_us.front() || t > s.time_us.back()) continue;
      if (s.time_us[j] == t) {
        setter(out[i], s.values[j]);
        continue;
      }
      if (j + 1 >= s.time_us.size()) continue;
      const std::int64_t t0 = s.time_us[j], t1 = s.time_us[j + 1];
      if (t1 - t0 > max_gap_us) continue;
      setter(out[i], glm::mix(s.values[j], s.values[j + 1], double(t - t0) / double(t1 - t0)));
    }
  };
  for (std::size_t i = 0; i < out.size(); ++i) out[i].time_us = base.time_us[i];
  fill(accel, [](ImuSample& o, const glm::dvec3& v) { o.accel_m_per_s2 = v, o.has_accel = true; });
  fill(gyro, [](ImuSample& o, const glm::dvec3& v) { o.gyro_rad_per_s = v, o.has_gyro = true; });
  fill(mag, [](ImuSample& o, const glm::dvec3& v) { o.mag_ut = v, o.has_mag = true; });
  return out;
}

namespace {

ImuRecording readGenericCsvFrom(CsvReader& csv, const GenericCsvOptions& options) {
  const std::string source = csv.path().string();
  throwIfInvalid(options.validate(), source);
  std::size_t time_col = 0;
  double time_unit = options.time_unit_s;
  if (!options.time_column.empty()) {
    time_col = csv.requireColumn(options.time_column);
  } else {
    bool found = false;
    for (const char* name : {"time_s", "time_ms", "time_us", "time"}) {
      if (auto c = csv.column(name)) {
        time_col = *c, found = true;
        break;
      }
    }
    if (!found) {
      throw InputError(source +
                       ":1: no time column (time_s, time_ms or time_us); name yours with "
                       "--map time=COLUMN");
    }
  }
  if (time_unit == 0.0) {
    const std::string n = lower(csv.header()[time_col]);
    time_unit = n.ends_with("_ms")   ? 1e-3
                : n.ends_with("_us") ? 1e-6
                : n.ends_with("_ns") ? 1e-9
                                     : 1.0;
  }
  const GroupColumns ga = findGroup(
      csv, options.accel_columns,
      {{"accel_x_m_s2", "accel_y_m_s2", "accel_z_m_s2"}, {"accel_x", "accel_y", "accel_z"}},
      "accelerometer");
  const GroupColumns gg =
      findGroup(csv, options.gyro_columns,
                {{"gyro_x_rad_s", "gyro_y_rad_s", "gyro_z_rad_s"}, {"gyro_x", "gyro_y", "gyro_z"}},
                "gyroscope");
  const GroupColumns gm = findGroup(
      csv, options.mag_columns, {{"mag_x_uT", "mag_y_uT", "mag_z_uT"}, {"mag_x", "mag_y", "mag_z"}},
      "magnetometer");
  if (!ga.found() && !gg.found()) {
    throw InputError(source +
                     ":1: no accelerometer (accel_x_m_s2, accel_y_m_s2, accel_z_m_s2) or gyroscope "
                     "(gyro_x_rad_s, ...) columns; the header has: " +
                     [&] {
                       std::string h;
                       for (const auto& c : csv.header()) h += (h.empty() ? "" : ",") + c;
                       return h;
                     }() +
                     "; map yours with --map accel=X,Y,Z");
  }
  SensorStream accel, gyro, mag;
  accel.source = gyro.source = mag.source = source;
  std::int64_t last_t = std::numeric_limits<std::int64_t>::min();
  while (csv.next()) {
    const std::int64_t t = rowUs(csv, csv.number(time_col) * time_unit);
    if (t < last_t) {
      csv.fail("time goes backwards (" + formatFixed(t * 1e-6, 6) + " s after " +
               formatFixed(last_t * 1e-6, 6) + " s); rows must be in time order: sort the file");
    }
    last_t = t;
    if (auto v = readGroup(csv, ga, options.accel_unit_m_per_s2, "accelerometer")) {
      push(accel, t, *v, csv);
    }
    if (auto v = readGroup(csv, gg, options.gyro_unit_rad_per_s, "gyroscope"))
      push(gyro, t, *v, csv);
    if (auto v = readGroup(csv, gm, options.mag_unit_ut, "magnetometer")) push(mag, t, *v, csv);
  }
  ImuRecording rec;
  rec.format = "generic-csv";
  rec.source = source;
  checkAccelerometer(accel, true);
  finish(rec, accel, gyro, mag);
  return rec;
}

}  // namespace

ImuRecording readGenericCsv(const fs::path& path, const GenericCsvOptions& options) {
  throwIfInvalid(options.validate(), path.string());
  CsvReader csv(path);
  return readGenericCsvFrom(csv, options);
}

ImuRecording parseGenericCsv(const std::string& text, const std::string& name,
                             const GenericCsvOptions& options) {
  throwIfInvalid(options.validate(), name);
  CsvReader csv(name, text);
  return readGenericCsvFrom(csv, options);
}

ImuRecording readSensors(const std::vector<fs::path>& paths, const ReadOptions& options) {
  throwIfInvalid(options.validate(), "sensor read options");
  if (paths.empty()) throw InputError("no sensor file given");
  for (const auto& p : paths) {
    if (!fs::exists(p)) throw InputError(p.string() + ": no such file or folder");
  }
  const fs::path& first = paths.front();
  std::string source;
  for (const auto& p : paths) source += (source.empty() ? "" : ", ") + p.string();

  // GoPro MP4.
  if (options.format == SensorFormat::gpmf || (options.format == SensorFormat::automatic &&
                                               fs::is_regular_file(first) && isVideoFile(first))) {
    if (paths.size() != 1) throw InputError(source + ": pass one GoPro video at a time");
    return readGpmf(first);
  }

  // One folder or one zip: the per-sensor exports (or a generic CSV inside).
  std::vector<CsvSource> files;
  bool explicit_files = true;
  if (paths.size() == 1 && fs::is_directory(first)) {
    files = csvFilesIn(first);
    explicit_files = false;
  } else if (paths.size() == 1 &&
             (detail::looksLikeZip(first) || lower(first.extension().string()) == ".zip")) {
    const auto isCsv = [](const std::string& name) {
      return lower(fs::path(name).extension().string()) == ".csv";
    };
    for (auto& e : detail::readZip(first, isCsv)) {
      files.push_back({first, first.string() + "/" + e.name, std::move(e.data)});
    }
    std::sort(files.begin(), files.end(),
              [](const CsvSource& a, const CsvSource& b) { return a.display < b.display; });
    explicit_files = false;
  } else {
    for (const auto& p : paths) {
      if (fs::is_directory(p)) {
        throw InputError(p.string() + ": pass a folder alone, not together with files");
      }
      files.push_back({p, p.string(), std::nullopt});
    }
  }
  if (files.empty()) throw InputError(source + ": no CSV files in it");

  // A generic CSV holds every sensor in one file.
  const bool want_generic = options.format == SensorFormat::generic_csv;
  if (want_generic || options.format == SensorFormat::automatic) {
    std::vector<CsvSource> generic;
    for (const auto& f : files) {
      const std::vector<std::string> header = openCsv(f).header();
      if (want_generic || classify(header, f.display).format == SensorFormat::generic_csv) {
        generic.push_back(f);
      }
    }
    if (!generic.empty()) {
      if (generic.size() != 1 || files.size() != 1) {
        throw InputError(source + ": a generic sensor CSV holds all sensors; pass just one file");
      }
      throwIfInvalid(options.generic.validate(), generic[0].display);
      CsvReader csv = openCsv(generic[0]);
      return readGenericCsvFrom(csv, options.generic);
    }
  }
  return readPerSensorFiles(files, explicit_files, options, source);
}

void writeGenericCsv(const ImuRecording& recording, const fs::path& path) {
  const bool a = recording.hasAccel(), g = recording.hasGyro(), m = recording.hasMag();
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "time_s";
    if (a) out << ",accel_x_m_s2,accel_y_m_s2,accel_z_m_s2";
    if (g) out << ",gyro_x_rad_s,gyro_y_rad_s,gyro_z_rad_s";
    if (m) out << ",mag_x_uT,mag_y_uT,mag_z_uT";
    out << '\n';
    auto group = [&out](bool want, bool has, const glm::dvec3& v) {
      if (!want) return;
      if (!has) {
        out << ",,,";
        return;
      }
      out << ',' << formatNumber(v.x) << ',' << formatNumber(v.y) << ',' << formatNumber(v.z);
    };
    for (const ImuSample& s : recording.samples) {
      out << formatFixed(s.time_us * 1e-6, 6);
      group(a, s.has_accel, s.accel_m_per_s2);
      group(g, s.has_gyro, s.gyro_rad_per_s);
      group(m, s.has_mag, s.mag_ut);
      out << '\n';
    }
  });
}

}  // namespace ilme::sensors
