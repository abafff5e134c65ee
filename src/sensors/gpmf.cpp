// GoPro GPMF telemetry from an MP4's `gpmd` data track. libavformat hands us the track's packets
// (one GPMF payload each, usually one second); the KLV inside is parsed here:
//   key: 4 chars; type: 1 char (0 = nested); struct size: 1 byte; repeat: 2 bytes big-endian;
//   payload: struct size * repeat bytes, big-endian, padded to a multiple of 4.
// Within DEVC/STRM: SCAL (divisor, one or per axis), ORIN (axis order of stored samples, lower
// case = negated), then ACCL / GYRO / MAGN samples.
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

extern "C" {
#include <libavformat/avformat.h>
#include <libavutil/avutil.h>
}

#include "ilme/model/status.hpp"
#include "ilme/sensors/readers.hpp"

namespace ilme::sensors {

namespace {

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

struct Stream {
  std::vector<std::int64_t> time_us;
  std::vector<glm::dvec3> values;
};

struct Parsed {
  Stream accel, gyro, mag;
  bool any = false;
};

// Reads the 3-axis samples of one STRM's data record and spreads them over [t0, t0 + dur).
void readSamples(const Klv& data, const std::vector<double>& scal, const std::string& orin,
                 double t0_s, double dur_s, Stream& out) {
  const std::size_t es = typeSize(data.type);
  if (es == 0 || data.struct_size < 3 * es) return;
  const std::size_t n = data.repeat;
  for (std::size_t i = 0; i < n; ++i) {
    double raw[3];
    for (int a = 0; a < 3; ++a) {
      const double v = readNumber(data.data + i * data.struct_size + a * es, data.type);
      const double s = scal.empty() ? 1.0 : scal.size() >= 3 ? scal[a] : scal[0];
      raw[a] = s != 0.0 ? v / s : v;
    }
    glm::dvec3 xyz(0.0);
    if (orin.size() == 3) {
      // Stored column a holds the camera axis orin[a] (lower case: negated).
      for (int a = 0; a < 3; ++a) {
        const char c = orin[a];
        const int axis = (c == 'X' || c == 'x') ? 0 : (c == 'Y' || c == 'y') ? 1 : 2;
        xyz[axis] = (c >= 'a' && c <= 'z') ? -raw[a] : raw[a];
      }
    } else {
      xyz = glm::dvec3(raw[0], raw[1], raw[2]);
    }
    const double t = t0_s + dur_s * double(i) / double(n);
    const auto t_us = std::llround(t * 1e6);
    if (!out.time_us.empty() && t_us <= out.time_us.back()) continue;
    out.time_us.push_back(t_us);
    out.values.push_back(xyz);
  }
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
      for (const Klv& f : fields) {
        const std::string key(f.key, 4);
        if (key == "SCAL") {
          const std::size_t es = typeSize(f.type);
          scal.clear();
          for (std::size_t i = 0; es && i * es < f.size(); ++i) {
            scal.push_back(readNumber(f.data + i * es, f.type));
          }
        } else if (key == "ORIN" && f.type == 'c') {
          orin.assign(reinterpret_cast<const char*>(f.data), std::min<std::size_t>(f.size(), 3));
        } else if (key == "ACCL") {
          readSamples(f, scal, orin, t0_s, dur_s, out.accel), out.any = true;
        } else if (key == "GYRO") {
          readSamples(f, scal, orin, t0_s, dur_s, out.gyro), out.any = true;
        } else if (key == "MAGN") {
          readSamples(f, scal, orin, t0_s, dur_s, out.mag), out.any = true;
        }
      }
    }
  }
}

}  // namespace

ImuRecording readGpmf(const std::filesystem::path& path) {
  const std::string name = path.string();
  AVFormatContext* fmt = nullptr;
  if (avformat_open_input(&fmt, name.c_str(), nullptr, nullptr) < 0) {
    throw InputError(name + ": cannot open as a video file");
  }
  struct Closer {
    AVFormatContext** f;
    ~Closer() { avformat_close_input(f); }
  } closer{&fmt};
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
  Parsed parsed;
  AVPacket* pkt = av_packet_alloc();
  std::int64_t next_pts = 0;
  while (av_read_frame(fmt, pkt) >= 0) {
    if (pkt->stream_index == index && pkt->size > 0) {
      const std::int64_t pts = pkt->pts != AV_NOPTS_VALUE ? pkt->pts : next_pts;
      const std::int64_t dur = pkt->duration > 0 ? pkt->duration : 0;
      next_pts = pts + dur;
      parsePayload(pkt->data, static_cast<std::size_t>(pkt->size), pts * tb, dur * tb, parsed);
    }
    av_packet_unref(pkt);
  }
  av_packet_free(&pkt);
  if (!parsed.any || (parsed.accel.time_us.empty() && parsed.gyro.time_us.empty())) {
    throw InputError(name + ": the GPMF track has no ACCL or GYRO stream");
  }
  auto toStream = [&name](Stream& s) {
    SensorStream out;
    out.time_us = std::move(s.time_us);
    out.values = std::move(s.values);
    out.source = name;
    return out;
  };
  const SensorStream accel = toStream(parsed.accel), gyro = toStream(parsed.gyro),
                     mag = toStream(parsed.mag);
  ImuRecording rec;
  rec.format = "gpmf";
  rec.source = name;
  rec.clock_is_video = true;
  rec.accel_rate_hz = accel.rateHz();
  rec.gyro_rate_hz = gyro.rateHz();
  rec.mag_rate_hz = mag.rateHz();
  rec.samples = mergeStreams(accel, gyro, mag);
  return rec;
}

}  // namespace ilme::sensors
