// GoPro GPMF telemetry from an MP4's `gpmd` data track. libavformat hands us the track's packets
// (one GPMF payload each, usually one second); the KLV inside is parsed here:
//   key: 4 chars; type: 1 char (0 = nested); struct size: 1 byte; repeat: 2 bytes big-endian;
//   payload: struct size * repeat bytes, big-endian, padded to a multiple of 4.
// Within DEVC/STRM: SCAL (divisor, one or per field), ORIN (axis order of stored samples, lower
// case = negated), STMP (microsecond time of the payload's first sample), then the samples.
//
// Streams read (docs/formats.md "GoPro GPMF"; facts from the GPMF documentation and its
// maintainers' answers, checked on the MAX clip against the gyroscope):
//  - ACCL (m/s^2), GYRO (rad/s): 3 values per sample, mapped to the camera's axes by ORIN;
//  - MAGN: used only where its axes are known: by ORIN, or else told by the gyroscope (a constant
//    field turns in the sensor's axes as dm/dt = -w x (m - c)); left out with a note otherwise;
//  - CORI (camera orientation since the start, one per frame): stored w, x, z, y in the camera's
//    axes, world_from_camera; becomes a relative-rotation reference;
//  - GRAV (gravity vector, one per frame): stored x, z, y of the direction opposite gravity;
//    becomes a gravity reference.
// Times: a frame stream's STMP (CORI, GRAV, SHUT: the start of the frame) is the video's time 0;
// a stream whose payloads all carry STMP is timed by them, else by its running sample count
// against the payloads' times (one rate for the whole take, fitted). ACCL and GYRO are then
// moved onto the frames by their lag behind CORI where the camera turns enough to measure it,
// and the accelerometer's constant offset is measured against GRAV and removed.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>
#include <map>
#include <new>
#include <optional>
#include <string>
#include <vector>

extern "C" {
#include <libavformat/avformat.h>
#include <libavutil/avutil.h>
#include <libavutil/log.h>
}

#include "ilme/model/csv.hpp"
#include "ilme/model/status.hpp"
#include "ilme/sensors/readers.hpp"
#include "ilme/sensors/reference.hpp"

namespace ilme::sensors {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = 180.0 / kPi;
// A MEMS accelerometer's constant offset stays within about 50 mg (0.5 m/s^2) after assembly.
constexpr double kMaxAccelOffset = 0.5;

struct Klv {
  char key[5] = {};
  char type = 0;
  std::size_t struct_size = 0;
  std::size_t repeat = 0;
  const std::uint8_t* data = nullptr;
  std::size_t size() const { return struct_size * repeat; }
};

std::size_t typeSize(char type) {
  switch (type) {
    case 'b':
    case 'B':
    case 'c':
      return 1;
    case 's':
    case 'S':
      return 2;
    case 'l':
    case 'L':
    case 'f':
    case 'F':
    case 'q':
      return 4;
    case 'd':
    case 'j':
    case 'J':
    case 'Q':
      return 8;
    default:
      return 0;
  }
}

bool isNumber(char type) { return type != 'c' && type != 'F' && typeSize(type) > 0; }

double readNumber(const std::uint8_t* p, char type) {
  auto u16 = [p] { return std::uint16_t(p[0] << 8 | p[1]); };
  auto u32 = [p] {
    return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | p[3];
  };
  auto u64 = [p] {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v = v << 8 | p[i];
    return v;
  };
  switch (type) {
    case 'b':
      return static_cast<std::int8_t>(p[0]);
    case 'B':
      return p[0];
    case 's':
      return static_cast<std::int16_t>(u16());
    case 'S':
      return u16();
    case 'l':
      return static_cast<std::int32_t>(u32());
    case 'L':
      return u32();
    case 'f': {
      const std::uint32_t bits = u32();
      float f;
      std::memcpy(&f, &bits, 4);
      return f;
    }
    case 'd': {
      const std::uint64_t bits = u64();
      double d;
      std::memcpy(&d, &bits, 8);
      return d;
    }
    case 'j':
      return static_cast<double>(static_cast<std::int64_t>(u64()));
    case 'J':
      return static_cast<double>(u64());
    case 'q':
      return static_cast<std::int32_t>(u32()) / 65536.0;
    case 'Q':
      return static_cast<double>(static_cast<std::int64_t>(u64())) / 4294967296.0;
    default:
      return 0.0;
  }
}

// Splits a KLV buffer into its records; returns false on a malformed one.
bool parseKlv(const std::uint8_t* p, std::size_t n, std::vector<Klv>& out) {
  std::size_t at = 0;
  while (at + 8 <= n) {
    Klv k;
    std::memcpy(k.key, p + at, 4);
    k.type = static_cast<char>(p[at + 4]);
    k.struct_size = p[at + 5];
    k.repeat = std::size_t(p[at + 6]) << 8 | p[at + 7];
    k.data = p + at + 8;
    const std::size_t padded = (k.size() + 3) & ~std::size_t(3);
    if (at + 8 + padded > n) return false;
    if (k.key[0] == 0 && k.key[1] == 0) break;  // padding
    out.push_back(k);
    at += 8 + padded;
  }
  return true;
}

// One payload's samples of one stream, scaled (SCAL), up to 4 values each.
struct Payload {
  double pts_s = 0, dur_s = 0;
  std::optional<std::int64_t> stmp_us;
  std::vector<std::array<double, 4>> rows;
};

struct StreamData {
  int fields = 0;    // values per sample (0: none read yet)
  std::string orin;  // as stored, "" when absent
  std::vector<Payload> payloads;
  std::string problem;  // why (part of) it was left out
  std::size_t count() const {
    std::size_t n = 0;
    for (const auto& p : payloads) n += p.rows.size();
    return n;
  }
};

// The streams read, by FourCC, and the first STMP of frame-synchronous streams.
struct Parsed {
  std::map<std::string, StreamData> streams;
  std::map<std::string, std::int64_t> first_frame_stmp;  // CORI, GRAV, IORI, SHUT, ISOE
};

const char* kSampleKeys[] = {"ACCL", "GYRO", "MAGN", "CORI", "GRAV"};
const char* kFrameKeys[] = {"CORI", "GRAV", "IORI", "SHUT", "ISOE"};

int expectedFields(const std::string& key) {
  if (key == "CORI") return 4;
  if (key == "MAGN") return 0;  // 3 or more (the MAX writes a 4th value)
  return 3;
}

void readStream(const Klv& data, const std::string& key, const std::vector<double>& scal,
                const std::string& orin, std::optional<std::int64_t> stmp, double t0_s,
                double dur_s, StreamData& out) {
  if (!out.problem.empty()) return;
  const std::size_t es = typeSize(data.type);
  const std::string what = key + " ('" + std::string(1, data.type) + "', " +
                           std::to_string(data.struct_size) + " bytes per sample)";
  if (!isNumber(data.type) || data.struct_size % es != 0) {
    out.problem = what + " is not a list of numbers";
    return;
  }
  const int fields = static_cast<int>(data.struct_size / es);
  const int want = expectedFields(key);
  if ((want != 0 && fields != want) || (want == 0 && (fields < 3 || fields > 4))) {
    out.problem = what + " has " + std::to_string(fields) + " values per sample, expected " +
                  (want == 0 ? std::string("3 or 4") : std::to_string(want));
    return;
  }
  if (out.fields != 0 && out.fields != fields) {
    out.problem = what + " changes from " + std::to_string(out.fields) + " to " +
                  std::to_string(fields) + " values per sample within the take";
    return;
  }
  out.fields = fields;
  if (!orin.empty()) out.orin = orin;
  Payload p;
  p.pts_s = t0_s, p.dur_s = dur_s, p.stmp_us = stmp;
  for (std::size_t i = 0; i < data.repeat; ++i) {
    std::array<double, 4> row{0, 0, 0, 0};
    for (int a = 0; a < fields; ++a) {
      const double v = readNumber(data.data + i * data.struct_size + a * es, data.type);
      const double s = scal.empty() ? 1.0 : scal.size() >= std::size_t(fields) ? scal[a] : scal[0];
      row[a] = s != 0.0 ? v / s : v;
    }
    p.rows.push_back(row);
  }
  out.payloads.push_back(std::move(p));
}

void parsePayload(const std::uint8_t* p, std::size_t n, double t0_s, double dur_s, Parsed& out) {
  std::vector<Klv> top;
  if (!parseKlv(p, n, top)) return;
  for (const Klv& devc : top) {
    if (std::strncmp(devc.key, "DEVC", 4) != 0 || devc.type != 0) continue;
    std::vector<Klv> inside;
    if (!parseKlv(devc.data, devc.size(), inside)) continue;
    for (const Klv& strm : inside) {
      if (std::strncmp(strm.key, "STRM", 4) != 0 || strm.type != 0) continue;
      std::vector<Klv> fields;
      if (!parseKlv(strm.data, strm.size(), fields)) continue;
      std::vector<double> scal;
      std::string orin;
      std::optional<std::int64_t> stmp;
      for (const Klv& f : fields) {
        const std::string key(f.key, 4);
        if (key == "SCAL" && isNumber(f.type)) {
          const std::size_t es = typeSize(f.type);
          scal.clear();
          for (std::size_t i = 0; i * es < f.size(); ++i) {
            scal.push_back(readNumber(f.data + i * es, f.type));
          }
        } else if (key == "ORIN" && f.type == 'c') {
          orin.assign(reinterpret_cast<const char*>(f.data), f.size());
          orin.erase(std::find(orin.begin(), orin.end(), '\0'), orin.end());
        } else if (key == "STMP" && isNumber(f.type) && f.size() >= typeSize(f.type)) {
          // Microseconds since the camera started: a value no int64 holds is damage, ignored (the
          // payload's own time stands).
          const double us = readNumber(f.data, f.type);
          if (std::isfinite(us) && std::abs(us) < 9.0e18) stmp = static_cast<std::int64_t>(us);
        } else if (std::find(std::begin(kSampleKeys), std::end(kSampleKeys), key) !=
                   std::end(kSampleKeys)) {
          readStream(f, key, scal, orin, stmp, t0_s, dur_s, out.streams[key]);
        }
        if (stmp && t0_s == 0.0 &&
            std::find(std::begin(kFrameKeys), std::end(kFrameKeys), key) != std::end(kFrameKeys) &&
            !out.first_frame_stmp.count(key)) {
          out.first_frame_stmp[key] = *stmp;
        }
      }
    }
  }
}

// Sample times of a stream, s on the video's clock, and how they were told.
std::vector<double> sampleTimes(const StreamData& s, std::optional<std::int64_t> origin_us) {
  std::vector<double> t;
  const auto& ps = s.payloads;
  const bool all_stmp =
      origin_us && std::all_of(ps.begin(), ps.end(), [](const Payload& p) { return p.stmp_us; });
  bool stmp_ok = all_stmp;
  for (std::size_t i = 1; stmp_ok && i < ps.size(); ++i) {
    stmp_ok = *ps[i].stmp_us > *ps[i - 1].stmp_us && !ps[i - 1].rows.empty();
  }
  if (stmp_ok) {
    // Each payload's samples evenly between its STMP and the next payload's.
    const double whole_us = ps.size() > 1 ? double(*ps.back().stmp_us - *ps.front().stmp_us) : 0;
    const double earlier = double(s.count() - ps.back().rows.size());
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const double n = double(ps[i].rows.size());
      double period_us = 0;
      if (i + 1 < ps.size()) {
        period_us = double(*ps[i + 1].stmp_us - *ps[i].stmp_us) / n;
      } else if (earlier > 0) {
        period_us = whole_us / earlier;
      } else {
        period_us = ps[i].dur_s * 1e6 / std::max(1.0, n);
      }
      for (std::size_t j = 0; j < ps[i].rows.size(); ++j) {
        t.push_back((double(*ps[i].stmp_us - *origin_us) + double(j) * period_us) * 1e-6);
      }
    }
    return t;
  }
  // The running sample count against the payloads' times: time = a + b * index, least squares,
  // payloads more than 20 ms off the line left out of the fit (a payload that also holds samples
  // delivered late from the one before).
  std::vector<double> x, y;
  double count = 0;
  for (const Payload& p : ps) {
    if (!p.rows.empty()) x.push_back(count), y.push_back(p.pts_s);
    count += double(p.rows.size());
  }
  std::vector<bool> keep(x.size(), true);
  double a = 0, b = 0;
  bool fitted = false;
  for (int pass = 0; pass < 4 && x.size() >= 2; ++pass) {
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!keep[i]) continue;
      n += 1, sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i];
    }
    const double d = n * sxx - sx * sx;
    if (n < 2 || !(d > 0)) break;
    b = (n * sxy - sx * sy) / d, a = (sy - b * sx) / n, fitted = b > 0;
    std::vector<bool> next(x.size());
    std::size_t kept = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      next[i] = std::abs(y[i] - (a + b * x[i])) < 0.02;
      kept += next[i] ? 1 : 0;
    }
    if (kept < 2 || 2 * kept < x.size() || next == keep) break;
    keep = next;
  }
  if (fitted) {
    for (double i = 0; i < count; i += 1) t.push_back(a + b * i);
    return t;
  }
  for (const Payload& p : ps) {  // one payload: spread over its duration
    for (std::size_t j = 0; j < p.rows.size(); ++j) {
      t.push_back(p.pts_s + p.dur_s * double(j) / double(p.rows.size()));
    }
  }
  return t;
}

// Camera axes from the stored order: stored column a holds the camera axis orin[a] (lower case:
// negated). Returns false for anything but a permutation of X, Y, Z.
bool orinMatrix(const std::string& orin, glm::dmat3& camera_from_stored) {
  if (orin.size() != 3) return false;
  camera_from_stored = glm::dmat3(0.0);
  bool seen[3] = {false, false, false};
  for (int a = 0; a < 3; ++a) {
    const char c = orin[a];
    const int axis = (c == 'X' || c == 'x')   ? 0
                     : (c == 'Y' || c == 'y') ? 1
                     : (c == 'Z' || c == 'z') ? 2
                                              : -1;
    if (axis < 0 || seen[axis]) return false;
    seen[axis] = true;
    camera_from_stored[a][axis] = (c >= 'a' && c <= 'z') ? -1.0 : 1.0;  // column a, row axis
  }
  return true;
}

SensorStream toStream(const StreamData& s, const std::vector<double>& t_s,
                      const glm::dmat3& camera_from_stored, const std::string& source) {
  SensorStream out;
  out.source = source;
  std::size_t k = 0;
  for (const Payload& p : s.payloads) {
    for (const auto& row : p.rows) {
      const auto t_us = std::llround(t_s[k++] * 1e6);
      if (!out.time_us.empty() && t_us <= out.time_us.back()) continue;
      out.time_us.push_back(t_us);
      out.values.push_back(camera_from_stored * glm::dvec3(row[0], row[1], row[2]));
    }
  }
  return out;
}

// The 24 rotations that permute and negate axes.
std::vector<glm::dmat3> axisRotations() {
  std::vector<glm::dmat3> out;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& p : perms) {
    for (int signs = 0; signs < 8; ++signs) {
      glm::dmat3 m(0.0);
      for (int a = 0; a < 3; ++a) m[p[a]][a] = (signs >> a & 1) ? -1.0 : 1.0;
      if (glm::determinant(m) > 0) out.push_back(m);
    }
  }
  return out;
}

// How well a magnetometer turns with the gyroscope in the given axes: the share of its change
// that dm/dt = -w x (m - c) leaves unexplained (c, the hard iron, fitted), over the intervals
// where the gyroscope turns faster than 10 deg/s. nullopt when those last under 2 s or cannot
// fix c.
struct MagFit {
  double unexplained = 1.0;
  double turning_s = 0.0;
};

std::optional<MagFit> magnetometerFit(const SensorStream& mag, const SensorStream& gyro,
                                      const glm::dmat3& axes) {
  struct Row {
    glm::dvec3 dm, m, w;
  };
  std::vector<Row> rows;
  MagFit fit;
  std::size_t j = 0;
  for (std::size_t k = 0; k + 1 < mag.time_us.size(); ++k) {
    const std::int64_t t0 = mag.time_us[k], t1 = mag.time_us[k + 1];
    if (t1 - t0 > 200000) continue;
    while (j < gyro.time_us.size() && gyro.time_us[j] < t0) ++j;
    glm::dvec3 w(0.0);
    int n = 0;
    for (std::size_t i = j; i < gyro.time_us.size() && gyro.time_us[i] <= t1; ++i) {
      w += gyro.values[i], ++n;
    }
    if (n == 0) continue;
    w /= double(n);
    if (glm::length(w) < 10.0 / kDeg) continue;
    const double dt = (t1 - t0) * 1e-6;
    const glm::dvec3 m0 = axes * mag.values[k], m1 = axes * mag.values[k + 1];
    rows.push_back({(m1 - m0) / dt, (m0 + m1) * 0.5, w});
    fit.turning_s += dt;
  }
  if (fit.turning_s < 2.0) return std::nullopt;
  // dm + w x m = w x c: least squares in c (as fusion.cpp's magnetometer lag).
  glm::dmat3 ktk(0.0);
  glm::dvec3 ktb(0.0);
  double btb = 0, signal = 0;
  for (const Row& r : rows) {
    const glm::dvec3 b = r.dm + glm::cross(r.w, r.m);
    ktk += glm::dmat3(glm::dot(r.w, r.w)) - glm::outerProduct(r.w, r.w);
    ktb += glm::cross(b, r.w);
    btb += glm::dot(b, b);
    signal += glm::dot(r.dm, r.dm);
  }
  if (!(std::abs(glm::determinant(ktk)) > 1e-12 * std::pow(glm::length(ktk[0]) + 1e-9, 3))) {
    return std::nullopt;
  }
  if (!(signal > 0)) return fit;  // a field that does not change: nothing explained
  const glm::dvec3 c = glm::inverse(ktk) * ktb;
  fit.unexplained = std::min(1.0, std::max(0.0, btb - glm::dot(ktb, c)) / signal);
  return fit;
}

// The MAGN stream in the camera's axes, or nothing with a note saying why.
SensorStream magnetometer(const StreamData& s, const std::vector<double>& t_s,
                          const SensorStream& gyro, const std::string& name,
                          std::vector<std::string>& notes) {
  const SensorStream none;
  glm::dmat3 stored(1.0);
  const bool has_orin = orinMatrix(s.orin, stored);
  SensorStream raw = toStream(s, t_s, glm::dmat3(1.0), name);
  if (raw.empty()) return none;
  std::string extra;
  if (s.fields == 4) {
    extra = "; its 4th value per sample (" + formatFixed(s.payloads.front().rows.front()[3], 0) +
            " at the start) is not documented and not used";
  }
  glm::dvec3 mean(0.0);
  for (const auto& v : raw.values) mean += v;
  mean /= double(raw.values.size());
  if (has_orin) {
    const auto fit = magnetometerFit(raw, gyro, stored);
    if (fit && fit->unexplained > 0.5) {
      notes.push_back(name + ": MAGN left out: in its ORIN axes '" + s.orin +
                      "' it does not turn with the gyroscope (" +
                      formatFixed(100.0 * (1.0 - fit->unexplained), 0) +
                      " % of its change explained); the heading comes from the gyroscope alone" +
                      extra);
      return none;
    }
    return toStream(s, t_s, stored, name);
  }
  // No ORIN: the axes are the rotation whose readings turn with the gyroscope, when one does
  // clearly.
  std::optional<MagFit> best, second;
  glm::dmat3 best_axes(1.0);
  for (const glm::dmat3& axes : axisRotations()) {
    const auto fit = magnetometerFit(raw, gyro, axes);
    if (!fit) continue;
    if (!best || fit->unexplained < best->unexplained) {
      second = best, best = fit, best_axes = axes;
    } else if (!second || fit->unexplained < second->unexplained) {
      second = fit;
    }
  }
  const std::string size = "its readings average " + formatFixed(glm::length(mean), 0) +
                           " (SIUN says uT; the Earth's field is 25 to 65 uT)";
  if (!best) {
    notes.push_back(name +
                    ": MAGN left out: it has no ORIN (axis order) and the camera turns too "
                    "little to tell its axes from the gyroscope; " +
                    size + "; the heading comes from the gyroscope alone" + extra);
    return none;
  }
  if (best->unexplained > 0.3 || (second && second->unexplained < 2.0 * best->unexplained)) {
    notes.push_back(
        name + ": MAGN left out: it has no ORIN (axis order) and in no axis order " +
        "does it turn with the gyroscope (at best " +
        formatFixed(100.0 * (1.0 - best->unexplained), 0) + " % of its change explained over " +
        formatFixed(best->turning_s, 1) + " s of turning); " + size +
        ", mostly a constant offset; the heading comes from the gyroscope alone" + extra);
    return none;
  }
  notes.push_back(name + ": MAGN has no ORIN; its axes were told by the gyroscope (" +
                  formatFixed(100.0 * (1.0 - best->unexplained), 0) +
                  " % of its change explained)" + extra);
  return toStream(s, t_s, best_axes, name);
}

}  // namespace

namespace {

// The telemetry track's payloads of an opened container.
ImuRecording readGpmfFrom(AVFormatContext* fmt, const std::string& name) {
  if (avformat_find_stream_info(fmt, nullptr) < 0) {
    throw InputError(name + ": cannot read the video's streams");
  }
  int index = -1;
  for (unsigned i = 0; i < fmt->nb_streams; ++i) {
    const AVStream* st = fmt->streams[i];
    if (st->codecpar->codec_type != AVMEDIA_TYPE_DATA) continue;
    if (st->codecpar->codec_tag == MKTAG('g', 'p', 'm', 'd')) {
      index = static_cast<int>(i);
      break;
    }
    const AVDictionaryEntry* h = av_dict_get(st->metadata, "handler_name", nullptr, 0);
    if (h && std::strstr(h->value, "GoPro MET")) index = static_cast<int>(i);
  }
  if (index < 0) {
    throw InputError(name +
                     ": no GPMF telemetry track (handler 'gpmd'); only GoPro cameras "
                     "write one; pass the phone's sensor log instead");
  }
  const AVStream* st = fmt->streams[index];
  const double tb = av_q2d(st->time_base);
  std::vector<GpmfPayload> payloads;
  AVPacket* pkt = av_packet_alloc();
  std::int64_t next_pts = 0;
  while (av_read_frame(fmt, pkt) >= 0) {
    if (pkt->stream_index == index && pkt->size > 0) {
      const std::int64_t pts = pkt->pts != AV_NOPTS_VALUE ? pkt->pts : next_pts;
      const std::int64_t dur = pkt->duration > 0 ? pkt->duration : 0;
      next_pts = pts + dur;
      payloads.push_back({pts * tb, dur * tb,
                          std::string(reinterpret_cast<const char*>(pkt->data),
                                      static_cast<std::size_t>(pkt->size))});
    }
    av_packet_unref(pkt);
  }
  av_packet_free(&pkt);
  return readGpmfPayloads(payloads, name);
}

// An MP4 held in memory, read through FFmpeg's custom I/O.
struct MemoryInput {
  const std::uint8_t* data = nullptr;
  std::int64_t size = 0;
  std::int64_t position = 0;

  static int read(void* opaque, std::uint8_t* buffer, int capacity) {
    auto* in = static_cast<MemoryInput*>(opaque);
    const std::int64_t n = std::min<std::int64_t>(capacity, in->size - in->position);
    if (n <= 0) return AVERROR_EOF;
    std::memcpy(buffer, in->data + in->position, static_cast<std::size_t>(n));
    in->position += n;
    return static_cast<int>(n);
  }
  static std::int64_t seek(void* opaque, std::int64_t offset, int whence) {
    auto* in = static_cast<MemoryInput*>(opaque);
    if (whence & AVSEEK_SIZE) return in->size;
    std::int64_t to = offset;
    switch (whence & ~AVSEEK_FORCE) {
      case SEEK_SET:
        break;
      case SEEK_CUR:
        to = in->position + offset;
        break;
      case SEEK_END:
        to = in->size + offset;
        break;
      default:
        return AVERROR(EINVAL);
    }
    if (to < 0 || to > in->size) return AVERROR(EINVAL);
    in->position = to;
    return to;
  }
};

}  // namespace

ImuRecording readGpmf(const std::filesystem::path& path) {
  av_log_set_level(AV_LOG_QUIET);
  const std::string name = path.string();
  AVFormatContext* fmt = nullptr;
  // Local files only, as media::VideoSource opens them (src/media/ffmpeg_util.cpp).
  std::error_code ec;
  const std::string url = "file:" + std::filesystem::absolute(path, ec).string();
  AVDictionary* options = nullptr;
  av_dict_set(&options, "protocol_whitelist", "file", 0);
  const int opened = avformat_open_input(&fmt, url.c_str(), nullptr, &options);
  av_dict_free(&options);
  if (opened < 0) throw InputError(name + ": cannot open as a video file");
  struct Closer {
    AVFormatContext** f;
    ~Closer() { avformat_close_input(f); }
  } closer{&fmt};
  return readGpmfFrom(fmt, name);
}

ImuRecording parseGpmf(const std::string& bytes, const std::string& name) {
  av_log_set_level(AV_LOG_QUIET);  // stages never print (as media::VideoSource keeps FFmpeg quiet)
  MemoryInput input{reinterpret_cast<const std::uint8_t*>(bytes.data()),
                    static_cast<std::int64_t>(bytes.size()), 0};
  constexpr int kBufferSize = 4096;
  auto* buffer = static_cast<std::uint8_t*>(av_malloc(kBufferSize));
  if (buffer == nullptr) throw std::bad_alloc();
  AVIOContext* io = avio_alloc_context(buffer, kBufferSize, 0, &input, &MemoryInput::read, nullptr,
                                       &MemoryInput::seek);
  if (io == nullptr) {
    av_free(buffer);
    throw std::bad_alloc();
  }
  AVFormatContext* fmt = avformat_alloc_context();
  struct Closer {
    AVFormatContext** f;
    AVIOContext** io;
    ~Closer() {
      avformat_close_input(f);  // frees the context but not custom I/O
      if (*io) av_freep(&(*io)->buffer);
      avio_context_free(io);
    }
  } closer{&fmt, &io};
  if (fmt == nullptr) throw std::bad_alloc();
  fmt->pb = io;
  fmt->flags |= AVFMT_FLAG_CUSTOM_IO;
  // No protocol at all: the bytes are all there is (a container cannot name other files).
  AVDictionary* options = nullptr;
  av_dict_set(&options, "protocol_whitelist", "none", 0);
  const int opened = avformat_open_input(&fmt, name.c_str(), nullptr, &options);
  av_dict_free(&options);
  if (opened < 0) throw InputError(name + ": cannot open as a video file");
  return readGpmfFrom(fmt, name);
}

ImuRecording readGpmfPayloads(const std::vector<GpmfPayload>& payloads, const std::string& name) {
  Parsed parsed;
  for (const GpmfPayload& p : payloads) {
    parsePayload(reinterpret_cast<const std::uint8_t*>(p.bytes.data()), p.bytes.size(), p.time_s,
                 p.duration_s, parsed);
  }

  ImuRecording rec;
  rec.format = "gpmf";
  rec.source = name;
  rec.clock_is_video = true;
  std::vector<std::string>& notes = rec.notes;
  for (const auto& [key, s] : parsed.streams) {
    if (!s.problem.empty()) notes.push_back(name + ": " + s.problem + "; left out");
  }
  auto usable = [&parsed](const char* key) -> const StreamData* {
    const auto it = parsed.streams.find(key);
    if (it == parsed.streams.end() || !it->second.problem.empty() || it->second.count() == 0) {
      return nullptr;
    }
    return &it->second;
  };
  const StreamData* accl = usable("ACCL");
  const StreamData* gyro_data = usable("GYRO");
  if (!accl && !gyro_data) {
    throw InputError(name + ": the GPMF track has no usable ACCL or GYRO stream" +
                     (notes.empty() ? std::string() : " (" + notes.front() + ")"));
  }
  // Video time 0: the start of the first frame, as the frame streams' STMP says.
  std::optional<std::int64_t> origin;
  for (const char* key : kFrameKeys) {
    const auto it = parsed.first_frame_stmp.find(key);
    if (it != parsed.first_frame_stmp.end()) {
      origin = it->second;
      break;
    }
  }
  auto imuStream = [&](const StreamData* s, const char* key) {
    if (!s) return SensorStream{};
    glm::dmat3 axes(1.0);
    if (!s->orin.empty() && !orinMatrix(s->orin, axes)) {
      notes.push_back(name + ": " + key + "'s ORIN '" + s->orin +
                      "' is not an order of the axes X, Y, Z; its values are taken as x, y, z");
      axes = glm::dmat3(1.0);
    }
    return toStream(*s, sampleTimes(*s, origin), axes, name);
  };
  SensorStream accel = imuStream(accl, "ACCL");
  SensorStream gyro = imuStream(gyro_data, "GYRO");

  // The camera's own orientation and gravity, checked against the gyroscope and accelerometer.
  if (const StreamData* cori = usable("CORI")) {
    DeviceReference ref;
    ref.kind = DeviceReference::Kind::relative_rotation;
    ref.name = "GoPro CORI (camera orientation)";
    ref.source = name;
    const std::vector<double> t = sampleTimes(*cori, origin);
    std::size_t k = 0;
    for (const Payload& p : cori->payloads) {
      for (const auto& row : p.rows) {
        const glm::dquat q(row[0], row[1], row[3], row[2]);  // stored w, x, z, y
        const auto t_us = std::llround(t[k++] * 1e6);
        if (glm::length(q) < 0.5 || (!ref.time_us.empty() && t_us <= ref.time_us.back())) continue;
        ref.time_us.push_back(t_us);
        ref.world_from_sensor.push_back(glm::normalize(q));
      }
    }
    std::vector<ImuSample> g = mergeStreams(SensorStream{}, gyro, SensorStream{});
    const auto sense = quaternionSenseFromGyro(g, ref.time_us, ref.world_from_sensor);
    if (sense == QuaternionSense::sensor_from_world) {
      notes.push_back(name +
                      ": CORI turns the other way from the gyroscope in its documented layout "
                      "(w, x, z, y); left out");
    } else if (!ref.empty()) {
      // The IMU's timestamps lag the frames: measured against CORI, the IMU moved onto them.
      if (const auto lag = gyroLagBehindReference(g, ref); lag && std::abs(*lag) >= 0.001) {
        const auto shift = std::llround(*lag * 1e6);
        for (auto& t_us : accel.time_us) t_us -= shift;
        for (auto& t_us : gyro.time_us) t_us -= shift;
        notes.push_back(name + ": the accelerometer's and gyroscope's timestamps run " +
                        formatFixed(*lag * 1e3, 1) +
                        " ms behind the frames (measured against CORI); moved onto them");
      }
      rec.references.push_back(std::move(ref));
    }
  }
  if (const StreamData* grav = usable("GRAV")) {
    DeviceReference ref;
    ref.kind = DeviceReference::Kind::gravity;
    ref.name = "GoPro GRAV (gravity vector)";
    ref.source = name;
    const std::vector<double> t = sampleTimes(*grav, origin);
    std::size_t k = 0;
    for (const Payload& p : grav->payloads) {
      for (const auto& row : p.rows) {
        const glm::dvec3 up(row[0], row[2], row[1]);  // stored x, z, y of "up"
        const auto t_us = std::llround(t[k++] * 1e6);
        if (glm::length(up) < 0.5 || (!ref.time_us.empty() && t_us <= ref.time_us.back())) {
          continue;
        }
        ref.time_us.push_back(t_us);
        ref.up_sensor.push_back(glm::normalize(up));
      }
    }
    // Up must be where the accelerometer says on average (linear accelerations average out).
    glm::dvec3 a_mean(0.0), g_mean(0.0);
    for (const auto& v : accel.values) a_mean += v;
    for (const auto& v : ref.up_sensor) g_mean += v;
    const double apart =
        std::atan2(glm::length(glm::cross(a_mean, g_mean)), glm::dot(a_mean, g_mean)) * kDeg;
    if (!accel.empty() && !ref.empty() && apart > 30.0) {
      notes.push_back(name + ": GRAV points " + formatFixed(apart, 0) +
                      " deg away from the accelerometer's mean in its documented layout (x, z, "
                      "y of up); left out");
    } else if (!ref.empty()) {
      // The ACCL stream is not calibrated; the camera's gravity is. Over the take the linear
      // accelerations average out (to the change of velocity over the take's length), so the
      // accelerometer's mean minus gravity along GRAV is its constant offset: removed when it is
      // as small as a MEMS accelerometer's offset can be (a larger one means a misreading,
      // which the comparison with GRAV will then show).
      glm::dvec3 a_sum(0.0), up_sum(0.0);
      std::size_t n_a = 0;
      for (std::size_t i = 0; i < accel.time_us.size(); ++i) {
        if (accel.time_us[i] < ref.time_us.front() || accel.time_us[i] > ref.time_us.back()) {
          continue;
        }
        a_sum += accel.values[i], ++n_a;
      }
      for (const auto& up : ref.up_sensor) up_sum += up;
      if (n_a > 0) {
        const glm::dvec3 offset =
            a_sum / double(n_a) - up_sum / double(ref.up_sensor.size()) * kStandardGravity;
        if (glm::length(offset) <= kMaxAccelOffset) {
          for (auto& v : accel.values) v -= offset;
          notes.push_back(name + ": the accelerometer's constant offset (" +
                          formatFixed(offset.x, 3) + ", " + formatFixed(offset.y, 3) + ", " +
                          formatFixed(offset.z, 3) +
                          ") m/s^2, measured against the camera's own gravity (GRAV), removed");
        } else {
          notes.push_back(name + ": the accelerometer's mean is " +
                          formatFixed(glm::length(offset), 2) +
                          " m/s^2 off the camera's own gravity (GRAV), more than an "
                          "accelerometer's offset can be; not removed");
        }
      }
      rec.references.push_back(std::move(ref));
    }
  }
  SensorStream mag;
  if (const StreamData* magn = usable("MAGN")) {
    mag = magnetometer(*magn, sampleTimes(*magn, origin), gyro, name, notes);
  }
  rec.accel_rate_hz = accel.rateHz();
  rec.gyro_rate_hz = gyro.rateHz();
  rec.mag_rate_hz = mag.rateHz();
  rec.samples = mergeStreams(accel, gyro, mag);
  return rec;
}

}  // namespace ilme::sensors
