#include "ilme/filters/face_normalize.hpp"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <set>

#include "ilme/model/clip_csv.hpp"

namespace ilme::filters {
namespace {

bool finite(const glm::dvec2& v) { return std::isfinite(v.x) && std::isfinite(v.y); }

// Complex multiplication and division: a 2D similarity (rotation and uniform scale) as a number.
glm::dvec2 multiply(const glm::dvec2& a, const glm::dvec2& b) {
  return {a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x};
}
glm::dvec2 divide(const glm::dvec2& a, const glm::dvec2& b) {
  const double d = b.x * b.x + b.y * b.y;
  return {(a.x * b.x + a.y * b.y) / d, (a.y * b.x - a.x * b.y) / d};
}

std::string names(const std::map<std::string, MarkerExpressions>& calibration) {
  std::string out;
  for (const auto& [id, expressions] : calibration) out += (out.empty() ? "" : ", ") + id;
  return out;
}

// The frame's positions of one expression, mapped into the control frame (see the header).
struct ControlFrame {
  glm::dvec2 origin_px{0.0};
  glm::dvec2 similarity{1.0, 0.0};  // complex factor; (1, 0) = identity
  glm::dvec2 map(const glm::dvec2& p) const { return multiply(similarity, p - origin_px); }
};

// Builds the normalization constants; a non-ok Status names the marker and rule.
Status derive(const FaceNormalizeOptions& o, std::map<std::string, MarkerNormalization>* out) {
  if (o.control_markers.empty() || o.control_markers.size() > 2) {
    return Status::invalid("control_markers has " + std::to_string(o.control_markers.size()) +
                           " names; give one control marker (or two, to cancel camera roll)");
  }
  if (o.control_markers.size() == 2 && o.control_markers[0] == o.control_markers[1]) {
    return Status::invalid("control_markers names '" + o.control_markers[0] +
                           "' twice; the second control marker must be another marker");
  }
  if (!(o.min_axis_fraction > 0.0 && o.min_axis_fraction <= 1.0)) {
    return Status::invalid("min_axis_fraction is " + std::to_string(o.min_axis_fraction) +
                           "; it must be in (0, 1] (try 0.25)");
  }
  if (!(o.min_scale_px > 0.0) || !std::isfinite(o.min_scale_px)) {
    return Status::invalid("min_scale_px is " + std::to_string(o.min_scale_px) +
                           "; it must be a positive number of pixels (try 2)");
  }
  for (const auto& control : o.control_markers) {
    if (!o.calibration.count(control)) {
      return Status::invalid("the calibration has no control marker '" + control + "' (it has: " +
                             names(o.calibration) + "); use the layout's control marker");
    }
  }
  for (const auto& [id, e] : o.calibration) {
    if (!finite(e.neutral_px) || !finite(e.min_px) || !finite(e.max_px)) {
      return Status::invalid("marker '" + id + "' has a position that is not a finite number");
    }
  }
  const MarkerExpressions& c1 = o.calibration.at(o.control_markers[0]);
  const bool two = o.control_markers.size() == 2;
  const MarkerExpressions* c2 = two ? &o.calibration.at(o.control_markers[1]) : nullptr;
  auto frameOf = [&](glm::dvec2 MarkerExpressions::*expression) {
    ControlFrame frame;
    frame.origin_px = c1.*expression;
    if (two) {
      frame.similarity = divide(c2->neutral_px - c1.neutral_px, c2->*expression - c1.*expression);
    }
    return frame;
  };
  if (two) {
    for (auto expression :
         {&MarkerExpressions::neutral_px, &MarkerExpressions::min_px, &MarkerExpressions::max_px}) {
      if (glm::length(c2->*expression - c1.*expression) < 1.0) {
        return Status::invalid("the control markers '" + o.control_markers[0] + "' and '" +
                               o.control_markers[1] +
                               "' are less than 1 px apart in a calibration expression; use two "
                               "control markers set well apart");
      }
    }
  }
  const ControlFrame neutral = frameOf(&MarkerExpressions::neutral_px);
  const ControlFrame min = frameOf(&MarkerExpressions::min_px);
  const ControlFrame max = frameOf(&MarkerExpressions::max_px);
  const std::set<std::string> controls(o.control_markers.begin(), o.control_markers.end());
  for (const auto& [id, e] : o.calibration) {
    MarkerNormalization n;
    n.neutral_offset_px = neutral.map(e.neutral_px);
    if (controls.count(id)) {
      n.scale_px = glm::dvec2(1.0);  // its output is 0 by construction (C1) or nearly (C2)
      (*out)[id] = n;
      continue;
    }
    const glm::dvec2 to_min = min.map(e.min_px) - n.neutral_offset_px;
    const glm::dvec2 to_max = max.map(e.max_px) - n.neutral_offset_px;
    const double length = std::max(glm::length(to_min), glm::length(to_max));
    if (length < o.min_scale_px) {
      return Status::invalid(
          "marker '" + id + "' moves only " + std::to_string(length) +
          " px from neutral in the min and max calibration expressions (at least " +
          std::to_string(o.min_scale_px) +
          " px needed); pick min / max frames with stronger expressions");
    }
    if (o.scale == FaceScale::length) {
      n.scale_px = glm::dvec2(length);
    } else {
      const double floor = o.min_axis_fraction * length;
      n.scale_px.x = std::max({std::abs(to_min.x), std::abs(to_max.x), floor});
      n.scale_px.y = std::max({std::abs(to_min.y), std::abs(to_max.y), floor});
    }
    (*out)[id] = n;
  }
  return Status::ok();
}

// The state of a value computed from several: the first unreal one, else interpolated if any is,
// else observed.
ValueState combine(ValueState so_far, ValueState next) {
  if (!isReal(so_far)) return so_far;
  if (!isReal(next)) return next;
  return (so_far == ValueState::interpolated || next == ValueState::interpolated)
             ? ValueState::interpolated
             : ValueState::observed;
}

}  // namespace

Status FaceNormalizeOptions::validate() const {
  std::map<std::string, MarkerNormalization> scratch;
  return derive(*this, &scratch);
}

FaceNormalizeFilter::FaceNormalizeFilter(FaceNormalizeOptions options)
    : options_(std::move(options)) {
  throwIfInvalid(derive(options_, &normalization_), "face normalize");
}

std::string FaceNormalizeFilter::name() const {
  std::string out = "face-normalize(";
  for (std::size_t i = 0; i < options_.control_markers.size(); ++i) {
    out += (i ? "+" : "") + options_.control_markers[i];
  }
  return out + (options_.scale == FaceScale::length ? ", length)" : ", per-axis)");
}

std::vector<Frame> FaceNormalizeFilter::run(const std::vector<Frame>& frames,
                                            const ChannelLayout& layout) const {
  std::vector<std::string> markers;
  try {
    markers = trackMarkers(layout);
  } catch (const std::invalid_argument& error) {
    throw InputError(std::string("face normalize: the clip is not a tracks clip (") + error.what() +
                     "); normalize the marker tracks");
  }
  struct Channels {
    std::size_t x, y;
    const MarkerNormalization* normalization;
    bool control;
  };
  std::vector<Channels> channels;
  std::map<std::string, std::size_t> x_of;
  for (const auto& marker : markers) {
    const auto found = normalization_.find(marker);
    if (found == normalization_.end()) {
      throw InputError(
          "face normalize: the tracks have marker '" + marker +
          "', which the calibration does not have (it has: " + names(options_.calibration) +
          "); calibrate with the same marker layout as the tracks");
    }
    const std::size_t x = layout.index(marker + ".x");
    x_of[marker] = x;
    bool control = false;
    for (const auto& c : options_.control_markers) control = control || c == marker;
    channels.push_back({x, layout.index(marker + ".y"), &found->second, control});
  }
  std::vector<std::size_t> control_x;
  for (const auto& c : options_.control_markers) {
    const auto found = x_of.find(c);
    if (found == x_of.end()) {
      throw InputError("face normalize: the tracks have no control marker '" + c +
                       "'; track with a layout that has it");
    }
    control_x.push_back(found->second);
  }
  const bool two = control_x.size() == 2;
  const glm::dvec2 neutral_c1_to_c2 =
      two ? options_.calibration.at(options_.control_markers[1]).neutral_px -
                options_.calibration.at(options_.control_markers[0]).neutral_px
          : glm::dvec2(0.0);

  std::vector<Frame> out = frames;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Frame& in = frames[i];
    auto position = [&](std::size_t x) { return glm::dvec2(in.values[x], in.values[x + 1]); };
    ValueState control_state = ValueState::observed;
    for (std::size_t x : control_x) {
      control_state = combine(combine(control_state, in.states[x]), in.states[x + 1]);
    }
    ControlFrame frame;
    frame.origin_px = position(control_x[0]);
    if (two) {
      const glm::dvec2 c1_to_c2 = position(control_x[1]) - frame.origin_px;
      if (glm::length(c1_to_c2) < 1e-6) {
        control_state = combine(control_state, ValueState::lost);  // cannot orient: not real
      } else {
        frame.similarity = divide(neutral_c1_to_c2, c1_to_c2);
      }
    }
    Frame& o = out[i];
    for (const auto& c : channels) {
      glm::dvec2 value(0.0);
      if (!(c.control && c.x == control_x[0])) {
        const glm::dvec2 r = frame.map(position(c.x)) - c.normalization->neutral_offset_px;
        value = {r.x / c.normalization->scale_px.x, -r.y / c.normalization->scale_px.y};
      }
      const ValueState state = combine(
          combine(combine(ValueState::observed, in.states[c.x]), in.states[c.y]), control_state);
      o.set(c.x, value.x, state);
      o.set(c.y, value.y, state);
    }
  }
  return out;
}

}  // namespace ilme::filters
