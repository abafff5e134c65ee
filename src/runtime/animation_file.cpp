// The animation file (docs/formats.md, "Animation file"): little-endian, a fixed header, bones,
// takes, and a CRC-32 of everything before it as the last four bytes.
#include <array>
#include <cstdio>
#include <cstring>
#include <memory>

#include "ilme/runtime/animation.hpp"

namespace ilme::runtime {
namespace {

constexpr std::size_t kHeaderSize = 32;
constexpr std::size_t kChecksumSize = 4;
constexpr std::uint8_t kTakeHasHead = 1;

bool hostIsLittleEndian() {
  const std::uint16_t probe = 1;
  std::uint8_t first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 1;
}

// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, as zlib's crc32), eight bytes per step.
class Crc32 {
 public:
  Crc32() {
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
      table_[0][i] = c;
    }
    for (std::uint32_t i = 0; i < 256; ++i) {
      for (int t = 1; t < 8; ++t) {
        table_[t][i] = (table_[t - 1][i] >> 8) ^ table_[0][table_[t - 1][i] & 0xffu];
      }
    }
  }
  std::uint32_t compute(const std::uint8_t* data, std::size_t size) const {
    std::uint32_t crc = 0xffffffffu;
    while (size >= 8) {
      const std::uint32_t lo = crc ^ (std::uint32_t(data[0]) | std::uint32_t(data[1]) << 8 |
                                      std::uint32_t(data[2]) << 16 | std::uint32_t(data[3]) << 24);
      crc = table_[7][lo & 0xff] ^ table_[6][(lo >> 8) & 0xff] ^ table_[5][(lo >> 16) & 0xff] ^
            table_[4][lo >> 24] ^ table_[3][data[4]] ^ table_[2][data[5]] ^ table_[1][data[6]] ^
            table_[0][data[7]];
      data += 8;
      size -= 8;
    }
    while (size-- > 0) crc = (crc >> 8) ^ table_[0][(crc ^ *data++) & 0xffu];
    return crc ^ 0xffffffffu;
  }

 private:
  std::array<std::array<std::uint32_t, 256>, 8> table_{};
};

const Crc32& crc32() {
  static const Crc32 instance;
  return instance;
}

class Writer {
 public:
  explicit Writer(std::vector<std::uint8_t>& bytes) : bytes_(bytes) {}
  void u8(std::uint8_t v) { bytes_.push_back(v); }
  void u16(std::uint16_t v) { unsigned_le(v, 2); }
  void u32(std::uint32_t v) { unsigned_le(v, 4); }
  void u64(std::uint64_t v) { unsigned_le(v, 8); }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f32(float v) {
    std::uint32_t bits;
    std::memcpy(&bits, &v, 4);
    u32(bits);
  }
  void name(const std::string& s) {
    u16(static_cast<std::uint16_t>(s.size()));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  void patchU64(std::size_t offset, std::uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes_[offset + i] = static_cast<std::uint8_t>(v >> (8 * i));
  }

 private:
  void unsigned_le(std::uint64_t v, int count) {
    for (int i = 0; i < count; ++i) bytes_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  std::vector<std::uint8_t>& bytes_;
};

// Bounds-checked little-endian reading; `ok()` turns false at the first read past the end.
class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool ok() const { return ok_; }
  std::size_t position() const { return pos_; }
  std::uint64_t unsignedLe(int count) {
    if (!take(count)) return 0;
    std::uint64_t v = 0;
    for (int i = 0; i < count; ++i) v |= std::uint64_t(data_[pos_ - count + i]) << (8 * i);
    return v;
  }
  void skip(std::size_t count) { take(count); }
  std::uint8_t u8() { return static_cast<std::uint8_t>(unsignedLe(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(unsignedLe(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(unsignedLe(4)); }
  std::uint64_t u64() { return unsignedLe(8); }
  std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
  std::string name() {
    const std::size_t length = u16();
    if (!take(length)) return {};
    return std::string(reinterpret_cast<const char*>(data_ + pos_ - length), length);
  }
  // `count` little-endian 32-bit words into `out` (floats or int32), in one copy on LE hosts.
  void words(void* out, std::size_t count) {
    if (count > (size_ - pos_) / 4 || !take(count * 4)) {
      ok_ = false;
      return;
    }
    const std::uint8_t* src = data_ + pos_ - count * 4;
    if (hostIsLittleEndian()) {
      std::memcpy(out, src, count * 4);
      return;
    }
    auto* dst = static_cast<std::uint8_t*>(out);
    for (std::size_t i = 0; i < count; ++i) {
      const std::uint32_t v = std::uint32_t(src[4 * i]) | std::uint32_t(src[4 * i + 1]) << 8 |
                              std::uint32_t(src[4 * i + 2]) << 16 |
                              std::uint32_t(src[4 * i + 3]) << 24;
      std::memcpy(dst + 4 * i, &v, 4);
    }
  }

 private:
  bool take(std::size_t count) {
    if (!ok_ || count > size_ - pos_) {
      ok_ = false;
      return false;
    }
    pos_ += count;
    return true;
  }
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

// glm::quat's member order differs between GLM versions and settings: convert explicitly.
void readQuats(Reader& in, std::vector<glm::quat>& out, std::size_t n) {
  std::vector<float> raw(n * 4);
  in.words(raw.data(), raw.size());
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = glm::quat(raw[4 * i], raw[4 * i + 1], raw[4 * i + 2], raw[4 * i + 3]);
  }
}
void writeQuats(Writer& w, const std::vector<glm::quat>& quats) {
  for (const auto& q : quats) {
    w.f32(q.w);
    w.f32(q.x);
    w.f32(q.y);
    w.f32(q.z);
  }
}

Result corrupt(const std::string& source, const std::string& what) {
  return Result::failure(ErrorCode::corrupt, source + ": the animation file is damaged (" + what +
                                                 "); export the animation from Ilme again");
}

}  // namespace

Result encodeAnimation(const Animation& animation, std::vector<std::uint8_t>& bytes) {
  if (Result checked = animation.check(); !checked) return checked;
  bytes.clear();
  Writer w(bytes);
  for (char c : kAnimationMagic) w.u8(static_cast<std::uint8_t>(c));
  const bool morphs = !animation.morphs.empty();
  w.u32(morphs ? kAnimationFormatVersion : kAnimationFormatVersionBonesOnly);
  w.u32(static_cast<std::uint32_t>(kHeaderSize));
  w.u64(0);  // file size, patched below
  w.u32(static_cast<std::uint32_t>(animation.bones.size()));
  w.u32(static_cast<std::uint32_t>(animation.takes.size()));
  for (const auto& bone : animation.bones) {
    w.name(bone.name);
    w.u8(bone.channels);
    w.u8(0);
  }
  if (morphs) {
    // Version 2: the morph target names after the bones.
    w.u32(static_cast<std::uint32_t>(animation.morphs.size()));
    for (const auto& name : animation.morphs) w.name(name);
  }
  for (const auto& take : animation.takes) {
    const std::size_t n = take.times_ms.size();
    w.name(take.name);
    w.i64(take.start_ms);
    w.u32(static_cast<std::uint32_t>(n));
    w.u8(take.hasHeadRotation() ? kTakeHasHead : 0);
    w.u8(0);
    w.u8(0);
    w.u8(0);
    for (std::int32_t t : take.times_ms) w.i32(t);
    for (std::size_t b = 0; b < animation.bones.size(); ++b) {
      writeQuats(w, take.rotations[b]);
      for (const auto& p : take.translations[b]) {
        w.f32(p.x);
        w.f32(p.y);
        w.f32(p.z);
      }
    }
    writeQuats(w, take.head_rotations);
    for (const auto& weights : take.morph_weights) {
      for (float v : weights) w.f32(v);
    }
  }
  w.patchU64(16, bytes.size() + kChecksumSize);
  w.u32(crc32().compute(bytes.data(), bytes.size()));
  return Result::success();
}

Result decodeAnimation(const std::uint8_t* data, std::size_t size, Animation& animation,
                       const std::string& source) {
  if (size < 8 || std::memcmp(data, kAnimationMagic, 8) != 0) {
    return Result::failure(ErrorCode::not_an_animation,
                           source +
                               ": not an Ilme animation file (it does not start with "
                               "ILMEANIM); pick a file exported by Ilme");
  }
  Reader header(data, size);
  header.unsignedLe(8);
  const std::uint32_t version = header.u32();
  if (!header.ok()) return corrupt(source, "the header is cut short");
  if (version != kAnimationFormatVersion && version != kAnimationFormatVersionBonesOnly) {
    return Result::failure(
        ErrorCode::unsupported_version,
        source + ": animation format version " + std::to_string(version) +
            ", this runtime reads versions " + std::to_string(kAnimationFormatVersionBonesOnly) +
            " to " + std::to_string(kAnimationFormatVersion) +
            "; export the animation again with a matching Ilme, or update the runtime");
  }
  const std::uint32_t header_size = header.u32();
  const std::uint64_t file_size = header.u64();
  const std::uint32_t bone_count = header.u32();
  const std::uint32_t take_count = header.u32();
  if (!header.ok() || header_size != kHeaderSize) return corrupt(source, "bad header");
  if (file_size != size) {
    return corrupt(source, "it has " + std::to_string(size) + " bytes, its header says " +
                               std::to_string(file_size) +
                               (size < file_size ? ": it was cut short" : ""));
  }
  const std::size_t body = size - kChecksumSize;
  const std::uint32_t stored_crc = static_cast<std::uint32_t>(data[body]) |
                                   static_cast<std::uint32_t>(data[body + 1]) << 8 |
                                   static_cast<std::uint32_t>(data[body + 2]) << 16 |
                                   static_cast<std::uint32_t>(data[body + 3]) << 24;
  if (crc32().compute(data, body) != stored_crc) return corrupt(source, "checksum mismatch");

  Reader in(data, body);
  in.skip(kHeaderSize);
  Animation loaded;
  if (bone_count > body / 4 || take_count > body / 4) return corrupt(source, "bad counts");
  loaded.bones.resize(bone_count);
  for (auto& bone : loaded.bones) {
    bone.name = in.name();
    bone.channels = in.u8();
    in.u8();
  }
  if (version >= 2) {
    const std::uint32_t morph_count = in.u32();
    if (!in.ok() || morph_count > body / 4) return corrupt(source, "bad morph target count");
    loaded.morphs.resize(morph_count);
    for (auto& name : loaded.morphs) name = in.name();
  }
  loaded.takes.resize(take_count);
  for (auto& take : loaded.takes) {
    take.name = in.name();
    take.start_ms = in.i64();
    const std::size_t n = in.u32();
    const std::uint8_t flags = in.u8();
    in.u8();
    in.u8();
    in.u8();
    if (!in.ok() || n > (body - in.position()) / 4) return corrupt(source, "a take is cut short");
    take.times_ms.resize(n);
    in.words(take.times_ms.data(), n);
    take.rotations.resize(bone_count);
    take.translations.resize(bone_count);
    for (std::size_t b = 0; b < bone_count && in.ok(); ++b) {
      if (loaded.bones[b].channels & kRotation) readQuats(in, take.rotations[b], n);
      if (loaded.bones[b].channels & kTranslation) {
        std::vector<float> raw(n * 3);
        in.words(raw.data(), raw.size());
        auto& out = take.translations[b];
        out.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
          out[i] = glm::vec3(raw[3 * i], raw[3 * i + 1], raw[3 * i + 2]);
        }
      }
    }
    if (flags & kTakeHasHead) readQuats(in, take.head_rotations, n);
    take.morph_weights.resize(loaded.morphs.size());
    for (auto& weights : take.morph_weights) {
      if (!in.ok()) break;
      weights.resize(n);
      in.words(weights.data(), n);
    }
    if (!in.ok()) return corrupt(source, "take '" + take.name + "' is cut short");
  }
  if (!in.ok()) return corrupt(source, "cut short");
  if (in.position() != body) return corrupt(source, "unexpected bytes after the last take");
  if (Result checked = loaded.check(); !checked) return corrupt(source, checked.message);
  animation = std::move(loaded);
  return Result::success();
}

Result loadAnimation(const std::string& path, Animation& animation) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                       &std::fclose);
  if (!file) {
    return Result::failure(ErrorCode::cannot_open,
                           path + ": cannot open the animation file; check the path");
  }
  std::vector<std::uint8_t> bytes;
  if (std::fseek(file.get(), 0, SEEK_END) == 0) {
    const long size = std::ftell(file.get());
    if (size > 0) bytes.resize(static_cast<std::size_t>(size));
    std::fseek(file.get(), 0, SEEK_SET);
  }
  if (!bytes.empty() && std::fread(bytes.data(), 1, bytes.size(), file.get()) != bytes.size()) {
    return Result::failure(ErrorCode::cannot_open, path + ": cannot read the animation file");
  }
  return decodeAnimation(bytes.data(), bytes.size(), animation, path);
}

Result saveAnimation(const Animation& animation, const std::string& path) {
  std::vector<std::uint8_t> bytes;
  if (Result encoded = encodeAnimation(animation, bytes); !encoded) {
    encoded.message = path + ": " + encoded.message;
    return encoded;
  }
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "wb"),
                                                       &std::fclose);
  if (!file || std::fwrite(bytes.data(), 1, bytes.size(), file.get()) != bytes.size() ||
      std::fflush(file.get()) != 0) {
    return Result::failure(ErrorCode::cannot_write,
                           path + ": cannot write the animation file; check the folder and space");
  }
  return Result::success();
}

Animation loadAnimationOrThrow(const std::string& path) {
  Animation animation;
  if (Result r = loadAnimation(path, animation); !r) throw AnimationError(r.code, r.message);
  return animation;
}

void saveAnimationOrThrow(const Animation& animation, const std::string& path) {
  if (Result r = saveAnimation(animation, path); !r) throw AnimationError(r.code, r.message);
}

}  // namespace ilme::runtime
