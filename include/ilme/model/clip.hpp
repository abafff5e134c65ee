// The Clip/Frame data model shared by every pane and command (thesis §9).
//
// A Clip is a sequence of Frames in strictly increasing integer-millisecond time. Every Frame of a
// Clip holds one value per channel of the Clip's ChannelLayout (a marker's x or y, an accelerometer
// axis, a bone's rotation component), each with a ValueState that says whether it is real.
//
// Rotations: four consecutive channels named `NAME.qw, NAME.qx, NAME.qy, NAME.qz` form a unit
// quaternion (conventions in rotation.hpp). ChannelLayout finds such groups by name, and
// interpolation treats them as one rotation (shortest-path slerp), never component by component.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ilme {

// What a value is. Only `observed` and `interpolated` values are real; the others keep a value
// (a lost marker keeps its previous position, as the thesis does) that must not be trusted.
enum class ValueState : std::uint8_t {
  observed,      // measured in this frame (a tracks CSV says `found`)
  interpolated,  // filled in from real values on both sides (gap filling)
  lost,          // the tracker could not find it; the value is the last known one
  hidden,        // ground truth only: the marker is occluded in this frame
  missing,       // no value at all (an empty cell in a wide CSV)
};

constexpr bool isReal(ValueState state) {
  return state == ValueState::observed || state == ValueState::interpolated;
}

// "found", "interpolated", "lost", "hidden", "missing" (the tracks CSV's words).
std::string_view toString(ValueState state);
// The inverse of toString; nullopt for any other word.
std::optional<ValueState> valueStateFromString(std::string_view word);

// The names of a Clip's channels, and which of them form rotations.
class ChannelLayout {
 public:
  ChannelLayout() = default;
  // Throws std::invalid_argument on an empty or duplicate name.
  explicit ChannelLayout(std::vector<std::string> names);

  std::size_t size() const { return names_.size(); }
  bool empty() const { return names_.empty(); }
  const std::string& name(std::size_t channel) const { return names_.at(channel); }
  const std::vector<std::string>& names() const { return names_; }

  // Index of the channel with that name, or nullopt.
  std::optional<std::size_t> find(std::string_view name) const;
  // Index of the channel with that name; throws std::out_of_range naming the channel.
  std::size_t index(std::string_view name) const;

  // First channel (the `.qw`) of every rotation group, in channel order.
  const std::vector<std::size_t>& rotationStarts() const { return rotation_starts_; }
  // True when `channel` is one of the four channels of a rotation group.
  bool isRotationChannel(std::size_t channel) const;

  bool operator==(const ChannelLayout& other) const { return names_ == other.names_; }

 private:
  std::vector<std::string> names_;
  std::vector<std::size_t> rotation_starts_;
};

// The values of one instant.
struct Frame {
  std::int64_t time_ms = 0;
  std::vector<double> values;
  std::vector<ValueState> states;  // same size as values
  // Optional: how sure the measurement is, 0..1, one value per channel group (a tracks clip: one
  // per marker, in marker order); empty when unknown. Written as the tracks CSV's `confidence`.
  // The tracker reports 0 for lost markers; gap filling leaves the values as they were.
  std::vector<float> confidence;

  Frame() = default;
  // A frame of `channel_count` values, all 0 and `missing`.
  Frame(std::int64_t time, std::size_t channel_count)
      : time_ms(time), values(channel_count, 0.0), states(channel_count, ValueState::missing) {}

  std::size_t size() const { return values.size(); }
  bool isReal(std::size_t channel) const { return ilme::isReal(states[channel]); }
  void set(std::size_t channel, double value, ValueState state = ValueState::observed) {
    values[channel] = value;
    states[channel] = state;
  }

  // The frame at `time_ms` between `before` and `after` (thesis Frame.Interpolate), with
  // before.time_ms <= time_ms <= after.time_ms. Per channel:
  //  - both sides real: linear interpolation (slerp for rotation groups); the result is
  //    `interpolated` if either side is, else `observed`;
  //  - otherwise the value of the nearer side (ties go to `before`) with the unreal state of
  //    the side that is not real, so an invalid sample is never treated as real.
  // At time_ms == before.time_ms (or after's) the result equals that frame exactly.
  static Frame interpolate(const Frame& before, const Frame& after, std::int64_t time_ms,
                           const ChannelLayout& layout);
};

class IFilter;

// A stream of Frames with a fixed ChannelLayout.
class Clip {
 public:
  Clip() = default;
  explicit Clip(ChannelLayout layout) : layout_(std::move(layout)) {}

  const ChannelLayout& channels() const { return layout_; }
  std::size_t channelCount() const { return layout_.size(); }

  // Appends a frame. Throws std::invalid_argument when its time is not after the last frame's or
  // its value count differs from the layout's.
  void append(Frame frame);
  void reserve(std::size_t frame_count) { frames_.reserve(frame_count); }

  bool empty() const { return frames_.empty(); }
  std::size_t size() const { return frames_.size(); }
  const Frame& operator[](std::size_t index) const { return frames_[index]; }
  // Mutable access to a frame's values; its time must not change (use append for new frames).
  Frame& frameAt(std::size_t index) { return frames_.at(index); }
  const std::vector<Frame>& frames() const { return frames_; }
  std::int64_t startMs() const { return frames_.front().time_ms; }
  std::int64_t endMs() const { return frames_.back().time_ms; }

  // Index of the last frame whose time is <= time_ms, or nullopt if time_ms is before the first.
  std::optional<std::size_t> indexAtOrBefore(std::int64_t time_ms) const;

  // The values at `time_ms` (thesis Clip.GetValueAt): the frame at that time, or
  // Frame::interpolate of the frames on each side. Before the first frame and after the last the
  // nearest end frame is held (its values and states, at the asked time). nullopt on an empty clip.
  std::optional<Frame> valueAt(std::int64_t time_ms) const;

  // The frames with start_ms <= time_ms < end_ms, as a new clip with the same layout (no filters).
  Clip slice(std::int64_t start_ms, std::int64_t end_ms) const;

  // Filters (strategy pattern): addFilter appends to the chain; filter() runs the chain in order
  // over a copy of the frames and returns the filtered clip (which has no filters of its own).
  void addFilter(std::shared_ptr<const IFilter> filter);
  const std::vector<std::shared_ptr<const IFilter>>& filters() const { return filters_; }
  Clip filter() const;

 private:
  ChannelLayout layout_;
  std::vector<Frame> frames_;
  std::vector<std::shared_ptr<const IFilter>> filters_;
};

// A filter turns a clip's frames into new frames (thesis IFilter.Run). It may change values and
// states but not times or the channel layout.
class IFilter {
 public:
  virtual ~IFilter() = default;
  virtual std::vector<Frame> run(const std::vector<Frame>& frames,
                                 const ChannelLayout& layout) const = 0;
  // A short name for summaries and the studio's filter list, e.g. "moving-average(2)".
  virtual std::string name() const = 0;
};

}  // namespace ilme
