#include "ilme/pipeline/take_stream.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <set>

#include "ilme/filters/face_normalize.hpp"
#include "ilme/filters/one_euro.hpp"
#include "ilme/model/clip_csv.hpp"
#include "ilme/model/csv.hpp"
#include "ilme/model/rotation.hpp"
#include "ilme/model/status.hpp"
#include "ilme/pipeline/animate.hpp"
#include "ilme/runtime/animation.hpp"

namespace ilme::pipeline {

namespace fs = std::filesystem;

namespace {

std::string seconds(std::int64_t ms) { return formatFixed(static_cast<double>(ms) / 1000.0, 3); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// Gap filling: the rule of markers::fillGaps, span by span as each closes.

GapFillStream::GapFillStream(const ChannelLayout& tracks_layout, markers::GapFillOptions options,
                             FrameSink sink)
    : options_(options), sink_(std::move(sink)) {
  summary_.markers = trackMarkers(tracks_layout);
  const std::size_t m = summary_.markers.size();
  summary_.filled.assign(m, 0);
  summary_.spans.assign(m, 0);
  summary_.left_lost.assign(m, 0);
  spans_.resize(m);
}

void GapFillStream::push(Frame frame) {
  const std::int64_t index = next_++;
  held_.push_back(std::move(frame));
  const Frame& now = held_.back();
  for (std::size_t k = 0; k < spans_.size(); ++k) {
    const std::size_t c = k * 3;
    Span& span = spans_[k];
    if (now.states[c] == ValueState::lost) {
      if (!span.open) {
        span.open = true;
        span.start = index;
        span.start_ms = now.time_ms;
        span.has_before = previous_ && previous_->isReal(c);
        if (span.has_before) {
          span.before_ms = previous_->time_ms;
          for (int d = 0; d < 3; ++d) span.before[d] = previous_->values[c + d];
        }
      }
    } else if (span.open) {
      close(k, now.isReal(c), &now);
    }
  }
  // Only what the next span may need of this frame: its time, values and states.
  previous_ = Frame();
  previous_->time_ms = now.time_ms;
  previous_->values = now.values;
  previous_->states = now.states;
  peak_held_ = std::max(peak_held_, held_.size());
  release();
}

void GapFillStream::close(std::size_t k, bool has_after, const Frame* after) {
  Span& span = spans_[k];
  const std::size_t c = k * 3;
  const std::int64_t end = has_after || after != nullptr ? next_ - 1 : next_;  // one past the span
  const std::size_t first = static_cast<std::size_t>(span.start - held_start_);
  const std::size_t last = static_cast<std::size_t>(end - held_start_);  // one past
  const std::int64_t last_lost_ms = held_[last - 1].time_ms;
  const std::int64_t span_ms = (has_after ? after->time_ms : last_lost_ms) -
                               (span.has_before ? span.before_ms : span.start_ms);
  const bool too_long = options_.max_gap_ms > 0 && span_ms > options_.max_gap_ms;
  span.open = false;
  const auto count = static_cast<std::int64_t>(last - first);
  if ((!span.has_before && !has_after) || too_long) {
    summary_.left_lost[k] += count;
    return;
  }
  for (std::size_t g = first; g < last; ++g) {
    Frame& frame = held_[g];
    for (std::size_t d = 0; d < 3; ++d) {
      double value;
      if (span.has_before && has_after) {
        const double t = static_cast<double>(frame.time_ms - span.before_ms) /
                         static_cast<double>(after->time_ms - span.before_ms);
        value = span.before[d] + t * (after->values[c + d] - span.before[d]);
      } else {
        value = span.has_before ? span.before[d] : after->values[c + d];
      }
      frame.set(c + d, value, ValueState::interpolated);
    }
  }
  summary_.filled[k] += count;
  ++summary_.spans[k];
}

void GapFillStream::release() {
  std::int64_t limit = next_;
  for (const Span& span : spans_) {
    if (span.open) limit = std::min(limit, span.start);
  }
  while (held_start_ < limit) {
    Frame frame = std::move(held_.front());
    held_.pop_front();
    ++held_start_;
    sink_(std::move(frame));
  }
}

void GapFillStream::finish() {
  for (std::size_t k = 0; k < spans_.size(); ++k) {
    if (spans_[k].open) close(k, false, nullptr);
  }
  release();
}

// ---------------------------------------------------------------------------------------------
// Smoothing, normalization and the rig in chunks.

namespace {

// Frames the one-euro filter needs to forget where it started: its slowest step keeps (1 - alpha)
// of the difference, at the lowest cutoff it can use.
std::size_t oneEuroMargin(const MarkerFilterSettings& settings, double frame_interval_ms) {
  const double cutoff_hz =
      std::min(settings.one_euro_min_cutoff_hz, filters::OneEuroOptions{}.d_cutoff_hz);
  const double dt_s = std::max(frame_interval_ms, 1.0) / 1000.0;
  const double alpha = 1.0 / (1.0 + 1.0 / (6.283185307179586 * cutoff_hz * dt_s));
  if (!(alpha > 0.0) || alpha >= 1.0) return 1;
  const double frames = std::log(1e-12) / std::log(1.0 - alpha);
  return static_cast<std::size_t>(std::ceil(std::min(frames, 1e7))) + 1;
}

Clip clipOf(const ChannelLayout& layout, std::deque<Frame>::const_iterator begin,
            std::deque<Frame>::const_iterator end) {
  Clip clip(layout);
  clip.reserve(static_cast<std::size_t>(end - begin));
  for (auto it = begin; it != end; ++it) clip.append(*it);
  return clip;
}

}  // namespace

AnimateStream::AnimateStream(const ChannelLayout& tracks_layout,
                             const markers::Calibration& calibration,
                             const MarkerFilterSettings& smoothing, const rig::RigProfile& rig,
                             const Clip* head, double frame_interval_ms, ChunkSink sink,
                             std::size_t chunk_frames)
    : layout_(tracks_layout),
      smoothing_(smoothing),
      rig_(rig),
      head_(head),
      sink_(std::move(sink)),
      chunk_(std::max<std::size_t>(chunk_frames, 1)) {
  filter_ = markerSmoothingFilter(smoothing, tracks_layout);
  if (filter_) smoothing_name_ = filter_->name();
  switch (smoothing.smoothing) {
    case Smoothing::moving_average:
      margin_ = static_cast<std::size_t>(std::max(0, smoothing.moving_average_window));
      break;
    case Smoothing::one_euro:
      margin_ = oneEuroMargin(smoothing, frame_interval_ms);
      break;
    case Smoothing::none:
      margin_ = 0;
      break;
  }
  normalize_ = std::make_shared<filters::FaceNormalizeFilter>(normalizeOptionsFor(calibration));
}

void AnimateStream::push(Frame frame) {
  held_.push_back(std::move(frame));
  if (held_.size() >= context_ + chunk_ + margin_) run(chunk_);
}

void AnimateStream::finish() {
  if (held_.size() > context_ || !any_chunk_) run(held_.size() - context_);
}

void AnimateStream::run(std::size_t emit_count) {
  // The chunk [context_, context_ + emit_count) with up to margin_ frames after it.
  const std::size_t end = std::min(held_.size(), context_ + emit_count + margin_);
  Clip window = clipOf(layout_, held_.begin(), held_.begin() + static_cast<std::ptrdiff_t>(end));
  Clip smoothed = window;
  if (filter_ && !window.empty()) {
    window.addFilter(filter_);
    smoothed = window.filter();
  }
  const auto from = static_cast<std::ptrdiff_t>(context_);
  const auto to = static_cast<std::ptrdiff_t>(context_ + emit_count);
  Clip tracks = clipOf(layout_, held_.begin() + from, held_.begin() + to);
  Clip middle(layout_);
  for (std::ptrdiff_t i = from; i < to; ++i) middle.append(smoothed[static_cast<std::size_t>(i)]);
  middle.addFilter(normalize_);
  const Clip face = middle.filter();
  const rig::RigMapping mapped = rig::mapToBones(rig_, face, head_);
  rig_summary_.frames += mapped.summary.frames;
  rig_summary_.bones = mapped.summary.bones;
  rig_summary_.stick_clamped += mapped.summary.stick_clamped;
  rig_summary_.limited += mapped.summary.limited;
  rig_summary_.unreal += mapped.summary.unreal;
  rig_summary_.head_missing = rig_summary_.head_missing || mapped.summary.head_missing;
  any_chunk_ = true;
  sink_(AnimatedChunk{tracks, face, mapped.bones});
  // Keep margin_ frames before the next chunk as its left context.
  const std::size_t done = context_ + emit_count;
  const std::size_t keep_from = done > margin_ ? done - margin_ : 0;
  held_.erase(held_.begin(), held_.begin() + static_cast<std::ptrdiff_t>(keep_from));
  context_ = done - keep_from;
}

// ---------------------------------------------------------------------------------------------
// tracks.csv, row by row (the rows of writeTracksCsv).

TracksCsvStream::TracksCsvStream(const ChannelLayout& tracks_layout, const fs::path& path)
    : markers_(trackMarkers(tracks_layout)), file_(std::make_unique<AtomicFile>(path)) {}

void TracksCsvStream::add(const Clip& tracks) {
  std::ostream& out = file_->stream();
  for (const Frame& frame : tracks.frames()) {
    if (!with_confidence_) {
      with_confidence_ = !frame.confidence.empty();
      out << "frame,time_ms,marker,x,y,area,state" << (*with_confidence_ ? ",confidence\n" : "\n");
    }
    for (std::size_t m = 0; m < markers_.size(); ++m) {
      const std::size_t c = m * 3;
      out << frame_ << ',' << frame.time_ms << ',' << markers_[m] << ','
          << formatNumber(frame.values[c]) << ',' << formatNumber(frame.values[c + 1]) << ','
          << formatNumber(frame.values[c + 2]) << ',' << toString(frame.states[c]);
      if (*with_confidence_) {
        out << ',';
        if (m < frame.confidence.size()) out << formatNumber(frame.confidence[m]);
      }
      out << '\n';
    }
    ++frame_;
  }
}

void TracksCsvStream::commit() {
  if (!with_confidence_) file_->stream() << "frame,time_ms,marker,x,y,area,state\n";
  file_->commit();
}

// ---------------------------------------------------------------------------------------------
// The animation file, take by take through spill files.

namespace {

// CRC-32 (IEEE 802.3, reflected 0xEDB88320, as the runtime's and zlib's), continued chunk by
// chunk.
class RunningCrc {
 public:
  RunningCrc() {
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      table_[i] = c;
    }
  }
  void add(const char* data, std::size_t size) {
    for (std::size_t i = 0; i < size; ++i) {
      crc_ = table_[(crc_ ^ static_cast<std::uint8_t>(data[i])) & 0xffu] ^ (crc_ >> 8);
    }
  }
  std::uint32_t value() const { return crc_ ^ 0xffffffffu; }

 private:
  std::array<std::uint32_t, 256> table_{};
  std::uint32_t crc_ = 0xffffffffu;
};

// Little-endian output that keeps the CRC and the byte count.
class FileWriter {
 public:
  explicit FileWriter(std::ostream& out) : out_(out) {}
  void bytes(const char* data, std::size_t size) {
    out_.write(data, static_cast<std::streamsize>(size));
    crc_.add(data, size);
    written_ += size;
  }
  void le(std::uint64_t v, int count) {
    char b[8];
    for (int i = 0; i < count; ++i) b[i] = static_cast<char>((v >> (8 * i)) & 0xff);
    bytes(b, static_cast<std::size_t>(count));
  }
  void u8(std::uint8_t v) { le(v, 1); }
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void name(const std::string& s) {
    u16(static_cast<std::uint16_t>(s.size()));
    bytes(s.data(), s.size());
  }
  std::uint32_t crc() const { return crc_.value(); }
  std::uint64_t written() const { return written_; }

 private:
  std::ostream& out_;
  RunningCrc crc_;
  std::uint64_t written_ = 0;
};

void putFloat(char* at, float v) {
  std::uint32_t bits;
  std::memcpy(&bits, &v, 4);
  for (int i = 0; i < 4; ++i) at[i] = static_cast<char>((bits >> (8 * i)) & 0xff);
}

constexpr std::size_t kHeaderSize = 32;
constexpr std::uint8_t kTakeHasHead = 1;

fs::path spillPath(const fs::path& path, std::size_t take) {
  std::random_device random;
  return path.parent_path() /
         ("." + path.filename().string() + ".take" + std::to_string(take) + ".spill-" +
          std::to_string(::getpid()) + "-" + std::to_string(random()));
}

}  // namespace

AnimationFileStream::AnimationFileStream(const std::vector<Take>& takes, const Clip* head,
                                         std::string where, fs::path path, MorphBuilder morphs)
    : where_(std::move(where)),
      path_(std::move(path)),
      head_(head),
      morph_builder_(std::move(morphs)) {
  if (takes.empty()) throw InputError("animation: no takes to write; check the cut list");
  std::set<std::string> names;
  for (const Take& take : takes) {
    if (take.name.empty()) throw InputError("animation: a take has no name; name every take");
    if (!names.insert(take.name).second) {
      throw InputError("animation: take '" + take.name +
                       "' appears twice; give every take its own name");
    }
  }
  if (head_) {
    const auto& h = head_->channels();
    if (!h.find("yaw_deg") || !h.find("pitch_deg") || !h.find("roll_deg")) {
      throw InputError("animation: take '" + takes.front().name +
                       "': the head clip has no yaw_deg, pitch_deg, roll_deg channels");
    }
    yaw_ = h.index("yaw_deg");
    pitch_ = h.index("pitch_deg");
    roll_ = h.index("roll_deg");
  }
  takes_.resize(takes.size());
  for (std::size_t i = 0; i < takes.size(); ++i) {
    takes_[i].take = takes[i];
    takes_[i].spill = spillPath(path_, i);
  }
}

AnimationFileStream::~AnimationFileStream() {
  for (TakeSpill& t : takes_) {
    if (t.stream.is_open()) t.stream.close();
    std::error_code ec;
    if (!t.spill.empty()) fs::remove(t.spill, ec);
  }
}

std::size_t AnimationFileStream::recordFloats() const {
  std::size_t n = 0;
  for (const auto& bone : bones_) {
    if (bone.channels & runtime::kRotation) n += 4;
    if (bone.channels & runtime::kTranslation) n += 3;
  }
  if (head_ && !head_->empty()) n += 4;
  return n + morphs_.size();
}

void AnimationFileStream::add(const Clip& bones) {
  if (bones.empty()) return;
  if (bones_.empty()) {
    bones_ = animation::bonesOfLayout(bones.channels());
    for (const auto& bone : bones_) {
      Channels c;
      if (bone.channels & runtime::kRotation)
        c.rotation = bones.channels().index(bone.name + ".qw");
      if (bone.channels & runtime::kTranslation) {
        c.translation = bones.channels().index(bone.name + ".tx");
      }
      channels_.push_back(c);
    }
    record_.resize(4 + 4 * recordFloats());
  }
  for (std::size_t f = 0; f < bones.size(); ++f) {
    const Frame& frame = bones[f];
    for (TakeSpill& take : takes_) {
      if (frame.time_ms >= take.take.start_ms && frame.time_ms < take.take.end_ms) {
        addFrame(take, frame);
      }
    }
  }
  for (TakeSpill& take : takes_) writePending(take);
}

void AnimationFileStream::writePending(TakeSpill& take) {
  const std::size_t n = take.fragment.times_ms.size();
  if (n == 0) return;
  std::vector<std::vector<float>> weights;
  if (morph_builder_) {
    runtime::Animation fragment;
    fragment.bones = bones_;
    fragment.takes.push_back(std::move(take.fragment));
    morph_builder_(fragment);
    if (!morphs_known_) {
      morphs_ = fragment.morphs;
      morphs_known_ = true;
    } else if (fragment.morphs != morphs_) {
      throw std::logic_error("AnimationFileStream: the morph builder changed its morph targets");
    }
    weights = std::move(fragment.takes.front().morph_weights);
    if (weights.size() != morphs_.size()) {
      throw std::logic_error("AnimationFileStream: the morph builder gave no weights");
    }
  }
  morphs_known_ = true;
  const std::size_t base = record_.size();
  std::vector<char> record(base + 4 * morphs_.size());
  for (std::size_t s = 0; s < n; ++s) {
    std::memcpy(record.data(), take.pending.data() + s * base, base);
    for (std::size_t m = 0; m < morphs_.size(); ++m) {
      const float w = weights[m].at(s);
      if (!std::isfinite(w)) {
        throw InputError("animation: take '" + take.take.name + "', morph target '" + morphs_[m] +
                         "': a weight is not finite");
      }
      putFloat(record.data() + base + 4 * m, w);
    }
    take.stream.write(record.data(), static_cast<std::streamsize>(record.size()));
  }
  take.pending.clear();
  take.fragment = runtime::Take();
}

void AnimationFileStream::addFrame(TakeSpill& take, const Frame& frame) {
  // The per-sample rule of animation::buildAnimation, carried from one chunk to the next.
  const std::string where = "animation: take '" + take.take.name + "'";
  const std::int64_t t = frame.time_ms - take.take.start_ms;
  if (t < 0 || t > std::numeric_limits<std::int32_t>::max()) {
    throw InputError(where + ": a frame at " + std::to_string(frame.time_ms) +
                     " ms lies before the take's start (" + std::to_string(take.take.start_ms) +
                     " ms) or too far after it; cut the bone clip to the take");
  }
  if (!take.stream.is_open()) {
    take.stream.open(take.spill, std::ios::binary | std::ios::in | std::ios::out | std::ios::trunc);
    if (!take.stream) throw InputError(path_.string() + ": cannot write beside it; check space");
    take.last_rotation.assign(bones_.size(), glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
    take.last_translation.assign(bones_.size(), glm::vec3(0.0f));
  }
  const bool first = take.samples == 0;
  char* at = record_.data();
  const auto i32 = static_cast<std::int32_t>(t);
  std::uint32_t u;
  std::memcpy(&u, &i32, 4);
  for (int i = 0; i < 4; ++i) at[i] = static_cast<char>((u >> (8 * i)) & 0xff);
  at += 4;
  auto bad = [&](const std::string& what) {
    throw InputError("animation: " + where.substr(11) + what);
  };
  for (std::size_t b = 0; b < bones_.size(); ++b) {
    if (bones_[b].channels & runtime::kRotation) {
      const std::size_t c = channels_[b].rotation;
      const ValueState state = frame.states[c];
      glm::quat q(1.0f, 0.0f, 0.0f, 0.0f);
      if (state == ValueState::missing || state == ValueState::hidden) {
        if (!first) q = take.last_rotation[b];
        ++summary_.unreal_held;
      } else {
        if (!isReal(state) || state == ValueState::interpolated) ++summary_.unreal_kept;
        const double* v = &frame.values[c];
        const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
        if (!(norm > 0.0) || !std::isfinite(norm)) {
          throw InputError(where + ": bone '" + bones_[b].name + "' has no valid rotation at " +
                           std::to_string(frame.time_ms) + " ms");
        }
        q = glm::quat(static_cast<float>(v[0] / norm), static_cast<float>(v[1] / norm),
                      static_cast<float>(v[2] / norm), static_cast<float>(v[3] / norm));
        if (!first && glm::dot(q, take.last_rotation[b]) < 0.0f) q = -q;  // one hemisphere
      }
      const float n2 = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
      if (!std::isfinite(n2) || std::abs(n2 - 1.0f) >= 1e-3f) {
        bad(", bone '" + bones_[b].name + "': rotation " + std::to_string(take.samples) +
            " is not a finite unit quaternion");
      }
      take.last_rotation[b] = q;
      for (float v : {q.w, q.x, q.y, q.z}) putFloat(at, v), at += 4;
    }
    if (bones_[b].channels & runtime::kTranslation) {
      const std::size_t c = channels_[b].translation;
      const ValueState state = frame.states[c];
      glm::vec3 p(0.0f);
      if (state == ValueState::missing || state == ValueState::hidden) {
        if (!first) p = take.last_translation[b];
        ++summary_.unreal_held;
      } else {
        if (!isReal(state) || state == ValueState::interpolated) ++summary_.unreal_kept;
        p = glm::vec3(static_cast<float>(frame.values[c]), static_cast<float>(frame.values[c + 1]),
                      static_cast<float>(frame.values[c + 2]));
      }
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        bad(", bone '" + bones_[b].name + "': translation " + std::to_string(take.samples) +
            " is not finite");
      }
      take.last_translation[b] = p;
      for (float v : {p.x, p.y, p.z}) putFloat(at, v), at += 4;
    }
  }
  if (head_ && !head_->empty()) {
    const auto h = head_->valueAt(frame.time_ms);
    const glm::dquat q = quatFromEuler({h->values[yaw_], h->values[pitch_], h->values[roll_]});
    glm::quat qf(static_cast<float>(q.w), static_cast<float>(q.x), static_cast<float>(q.y),
                 static_cast<float>(q.z));
    if (take.last_head && glm::dot(qf, *take.last_head) < 0.0f) qf = -qf;
    const float n2 = qf.w * qf.w + qf.x * qf.x + qf.y * qf.y + qf.z * qf.z;
    if (!std::isfinite(n2) || std::abs(n2 - 1.0f) >= 1e-3f) {
      bad(": head rotation " + std::to_string(take.samples) + " is not a finite unit quaternion");
    }
    take.last_head = qf;
    for (float v : {qf.w, qf.x, qf.y, qf.z}) putFloat(at, v), at += 4;
  }
  take.pending.insert(take.pending.end(), record_.begin(), record_.end());
  // The same sample as the runtime sees it, for the morph builder.
  runtime::Take& out = take.fragment;
  if (out.times_ms.empty()) {
    out.name = take.take.name;
    out.start_ms = take.take.start_ms;
    out.rotations.assign(bones_.size(), {});
    out.translations.assign(bones_.size(), {});
  }
  out.times_ms.push_back(static_cast<std::int32_t>(t));
  for (std::size_t b = 0; b < bones_.size(); ++b) {
    if (bones_[b].channels & runtime::kRotation) out.rotations[b].push_back(take.last_rotation[b]);
    if (bones_[b].channels & runtime::kTranslation) {
      out.translations[b].push_back(take.last_translation[b]);
    }
  }
  if (take.last_head && head_ && !head_->empty()) out.head_rotations.push_back(*take.last_head);
  ++take.samples;
}

void AnimationFileStream::finish() {
  for (const TakeSpill& t : takes_) {
    if (t.samples == 0) {
      throw InputError(where_ + ": take '" + t.take.name + "' (" + seconds(t.take.start_ms) +
                       " to " + seconds(t.take.end_ms) + " s) holds no video frame; widen it");
    }
  }
  // The header's file size first: everything is known now.
  const std::size_t floats = recordFloats();
  const bool with_head = head_ && !head_->empty();
  std::uint64_t size = kHeaderSize;
  for (const auto& bone : bones_) size += 2 + bone.name.size() + 2;
  if (!morphs_.empty()) {
    size += 4;
    for (const auto& name : morphs_) size += 2 + name.size();
  }
  for (const TakeSpill& t : takes_) {
    size += 2 + t.take.name.size() + 8 + 4 + 4;
    size += static_cast<std::uint64_t>(t.samples) * (4 + 4 * floats);
  }
  size += 4;  // the checksum

  AtomicFile file(path_, true);
  FileWriter w(file.stream());
  w.bytes(runtime::kAnimationMagic, 8);
  w.u32(morphs_.empty() ? runtime::kAnimationFormatVersionBonesOnly
                        : runtime::kAnimationFormatVersion);
  w.u32(static_cast<std::uint32_t>(kHeaderSize));
  w.u64(size);
  w.u32(static_cast<std::uint32_t>(bones_.size()));
  w.u32(static_cast<std::uint32_t>(takes_.size()));
  for (const auto& bone : bones_) {
    w.name(bone.name);
    w.u8(bone.channels);
    w.u8(0);
  }
  if (!morphs_.empty()) {
    w.u32(static_cast<std::uint32_t>(morphs_.size()));
    for (const auto& name : morphs_) w.name(name);
  }
  // Each take: its times, then per bone its rotations and translations, the head, the weights,
  // each read from the spill's records (one pass per group of values).
  const std::size_t record = 4 + 4 * floats;
  std::vector<char> block;
  std::vector<char> out;
  for (TakeSpill& t : takes_) {
    w.name(t.take.name);
    w.u64(static_cast<std::uint64_t>(t.take.start_ms));
    w.u32(static_cast<std::uint32_t>(t.samples));
    w.u8(with_head ? kTakeHasHead : 0);
    w.u8(0);
    w.u8(0);
    w.u8(0);
    // Groups of values in the file's order: (offset in the record, bytes).
    std::vector<std::pair<std::size_t, std::size_t>> groups{{0, 4}};
    std::size_t offset = 4;
    for (const auto& bone : bones_) {
      if (bone.channels & runtime::kRotation) groups.emplace_back(offset, 16), offset += 16;
      if (bone.channels & runtime::kTranslation) groups.emplace_back(offset, 12), offset += 12;
    }
    if (with_head) groups.emplace_back(offset, 16), offset += 16;
    for (std::size_t m = 0; m < morphs_.size(); ++m) groups.emplace_back(offset, 4), offset += 4;
    t.stream.flush();
    constexpr std::int64_t kBlock = 4096;  // records read at a time
    for (const auto& [at, bytes] : groups) {
      t.stream.clear();
      t.stream.seekg(0);
      for (std::int64_t done = 0; done < t.samples; done += kBlock) {
        const std::int64_t n = std::min(kBlock, t.samples - done);
        block.resize(static_cast<std::size_t>(n) * record);
        t.stream.read(block.data(), static_cast<std::streamsize>(block.size()));
        if (!t.stream) throw InputError(path_.string() + ": cannot read back its spill file");
        out.resize(static_cast<std::size_t>(n) * bytes);
        for (std::int64_t i = 0; i < n; ++i) {
          std::memcpy(out.data() + i * static_cast<std::int64_t>(bytes),
                      block.data() + i * static_cast<std::int64_t>(record) + at, bytes);
        }
        w.bytes(out.data(), out.size());
      }
    }
    t.stream.close();
    std::error_code ec;
    fs::remove(t.spill, ec);
    summary_.samples += t.samples;
  }
  const std::uint32_t crc = w.crc();
  char tail[4];
  for (int i = 0; i < 4; ++i) tail[i] = static_cast<char>((crc >> (8 * i)) & 0xff);
  file.stream().write(tail, 4);
  if (w.written() + 4 != size) {
    throw std::logic_error("AnimationFileStream: wrote " + std::to_string(w.written() + 4) +
                           " bytes, the header says " + std::to_string(size));
  }
  file.commit();
  summary_.takes = static_cast<std::int64_t>(takes_.size());
  summary_.bones = static_cast<std::int64_t>(bones_.size());
}

}  // namespace ilme::pipeline
