#include "ilme/model/clip.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <unordered_set>

#include "ilme/model/rotation.hpp"

namespace ilme {

namespace {

constexpr std::array<std::string_view, 5> kStateNames = {"found", "interpolated", "lost", "hidden",
                                                         "missing"};

bool endsWith(std::string_view text, std::string_view suffix) {
  return text.size() >= suffix.size() && text.substr(text.size() - suffix.size()) == suffix;
}

std::string_view stem(std::string_view name) { return name.substr(0, name.size() - 3); }

}  // namespace

std::string_view toString(ValueState state) { return kStateNames[static_cast<std::size_t>(state)]; }

std::optional<ValueState> valueStateFromString(std::string_view word) {
  for (std::size_t i = 0; i < kStateNames.size(); ++i) {
    if (kStateNames[i] == word) return static_cast<ValueState>(i);
  }
  return std::nullopt;
}

ChannelLayout::ChannelLayout(std::vector<std::string> names) : names_(std::move(names)) {
  std::unordered_set<std::string_view> seen;
  for (const auto& name : names_) {
    if (name.empty()) throw std::invalid_argument("channel layout: a channel has an empty name");
    if (!seen.insert(name).second) {
      throw std::invalid_argument("channel layout: channel '" + name + "' appears twice");
    }
  }
  // A rotation group: NAME.qw, NAME.qx, NAME.qy, NAME.qz, consecutive.
  for (std::size_t i = 0; i + 3 < names_.size(); ++i) {
    const std::string_view w = names_[i];
    if (!endsWith(w, ".qw")) continue;
    const std::string_view base = stem(w);
    if (endsWith(names_[i + 1], ".qx") && stem(names_[i + 1]) == base &&
        endsWith(names_[i + 2], ".qy") && stem(names_[i + 2]) == base &&
        endsWith(names_[i + 3], ".qz") && stem(names_[i + 3]) == base) {
      rotation_starts_.push_back(i);
      i += 3;
    }
  }
}

std::optional<std::size_t> ChannelLayout::find(std::string_view name) const {
  const auto it = std::find(names_.begin(), names_.end(), name);
  if (it == names_.end()) return std::nullopt;
  return static_cast<std::size_t>(it - names_.begin());
}

std::size_t ChannelLayout::index(std::string_view name) const {
  if (auto found = find(name)) return *found;
  throw std::out_of_range("no channel named '" + std::string(name) + "'");
}

bool ChannelLayout::isRotationChannel(std::size_t channel) const {
  return std::any_of(rotation_starts_.begin(), rotation_starts_.end(),
                     [channel](std::size_t s) { return channel >= s && channel < s + 4; });
}

Frame Frame::interpolate(const Frame& before, const Frame& after, std::int64_t time_ms,
                         const ChannelLayout& layout) {
  if (time_ms <= before.time_ms) {
    Frame exact = before;
    exact.time_ms = time_ms;
    return exact;
  }
  if (time_ms >= after.time_ms) {
    Frame exact = after;
    exact.time_ms = time_ms;
    return exact;
  }
  const double t = static_cast<double>(time_ms - before.time_ms) /
                   static_cast<double>(after.time_ms - before.time_ms);
  const bool nearer_is_before = t <= 0.5;
  Frame out(time_ms, before.size());

  auto blendState = [](ValueState a, ValueState b) {
    if (!ilme::isReal(a)) return a;
    if (!ilme::isReal(b)) return b;
    return (a == ValueState::interpolated || b == ValueState::interpolated)
               ? ValueState::interpolated
               : ValueState::observed;
  };

  for (std::size_t c = 0; c < before.size(); ++c) {
    const ValueState state = blendState(before.states[c], after.states[c]);
    if (ilme::isReal(state)) {
      out.values[c] = before.values[c] + (after.values[c] - before.values[c]) * t;
    } else {
      out.values[c] = nearer_is_before ? before.values[c] : after.values[c];
    }
    out.states[c] = state;
  }

  for (std::size_t s : layout.rotationStarts()) {
    bool all_real = true;
    for (std::size_t k = 0; k < 4; ++k) all_real = all_real && ilme::isReal(out.states[s + k]);
    if (!all_real) {
      // Keep the whole quaternion of the nearer side so a group never mixes two rotations.
      const Frame& source = nearer_is_before ? before : after;
      for (std::size_t k = 0; k < 4; ++k) out.values[s + k] = source.values[s + k];
      continue;
    }
    const glm::dquat a(before.values[s], before.values[s + 1], before.values[s + 2],
                       before.values[s + 3]);
    const glm::dquat b(after.values[s], after.values[s + 1], after.values[s + 2],
                       after.values[s + 3]);
    const glm::dquat q = slerpShortest(a, b, t);
    out.values[s] = q.w;
    out.values[s + 1] = q.x;
    out.values[s + 2] = q.y;
    out.values[s + 3] = q.z;
  }
  return out;
}

void Clip::append(Frame frame) {
  if (frame.values.size() != layout_.size() || frame.states.size() != layout_.size()) {
    throw std::invalid_argument("clip: frame at " + std::to_string(frame.time_ms) + " ms has " +
                                std::to_string(frame.values.size()) + " values, the clip has " +
                                std::to_string(layout_.size()) + " channels");
  }
  if (!frames_.empty() && frame.time_ms <= frames_.back().time_ms) {
    throw std::invalid_argument(
        "clip: frame at " + std::to_string(frame.time_ms) + " ms appended after the frame at " +
        std::to_string(frames_.back().time_ms) + " ms; frames must be appended in increasing time");
  }
  frames_.push_back(std::move(frame));
}

std::optional<std::size_t> Clip::indexAtOrBefore(std::int64_t time_ms) const {
  const auto it =
      std::upper_bound(frames_.begin(), frames_.end(), time_ms,
                       [](std::int64_t t, const Frame& frame) { return t < frame.time_ms; });
  if (it == frames_.begin()) return std::nullopt;
  return static_cast<std::size_t>(it - frames_.begin()) - 1;
}

std::optional<Frame> Clip::valueAt(std::int64_t time_ms) const {
  if (frames_.empty()) return std::nullopt;
  const auto index = indexAtOrBefore(time_ms);
  if (!index) return Frame::interpolate(frames_.front(), frames_.front(), time_ms, layout_);
  const Frame& before = frames_[*index];
  if (before.time_ms == time_ms || *index + 1 == frames_.size()) {
    return Frame::interpolate(before, before, time_ms, layout_);
  }
  return Frame::interpolate(before, frames_[*index + 1], time_ms, layout_);
}

Clip Clip::slice(std::int64_t start_ms, std::int64_t end_ms) const {
  Clip out(layout_);
  for (const Frame& frame : frames_) {
    if (frame.time_ms >= start_ms && frame.time_ms < end_ms) out.frames_.push_back(frame);
  }
  return out;
}

void Clip::addFilter(std::shared_ptr<const IFilter> filter) {
  if (!filter) throw std::invalid_argument("clip: null filter");
  filters_.push_back(std::move(filter));
}

Clip Clip::filter() const {
  Clip out(layout_);
  if (filters_.empty()) {
    out.frames_ = frames_;
    return out;
  }
  // The first filter reads this clip's frames where they are: no copy of the whole clip first (an
  // hour at 60 fps is about 100 MB of tracks).
  std::vector<Frame> frames;
  for (std::size_t i = 0; i < filters_.size(); ++i) {
    std::vector<Frame> next = filters_[i]->run(i == 0 ? frames_ : frames, layout_);
    if (next.size() != frames_.size()) {
      throw std::logic_error("filter " + filters_[i]->name() + " changed the frame count");
    }
    frames = std::move(next);
  }
  out.frames_ = std::move(frames);
  return out;
}

}  // namespace ilme
