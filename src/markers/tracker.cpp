#include "ilme/markers/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

#include "ilme/markers/assignment.hpp"
#include "ilme/model/clip_csv.hpp"

namespace ilme::markers {

namespace {

constexpr double kInfeasible = 1e9;
// Peak luma from which a region has clipped, as retro-reflective tape does (teeth: 150..245).
constexpr double kTapePeakLuma = 250.0;

std::string percent(std::int64_t part, std::int64_t whole) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2f %%",
                whole > 0 ? 100.0 * static_cast<double>(part) / static_cast<double>(whole) : 0.0);
  return buffer;
}

}  // namespace

double thesisWeight(Point2d m_min, Point2d m_neutral, Point2d m_max, double m_area_neutral_px2,
                    Point2d m_prev, Point2d p, double p_area_px2) {
  const double calib_dist_sq =
      std::min(distSqToSegment(p, m_min, m_neutral), distSqToSegment(p, m_neutral, m_max));
  return (2.0 * calib_dist_sq + distSq(m_prev, p)) * std::abs(m_area_neutral_px2 - p_area_px2);
}

std::vector<char> toothLike(const std::vector<Candidate>& candidates, Point2d across,
                            double max_gap_px) {
  const std::size_t n = candidates.size();
  std::vector<char> tooth(n, 0);
  if (!(max_gap_px > 0.0)) return tooth;
  const Point2d down{-across.y, across.x};
  for (std::size_t j = 0; j < n; ++j) {
    const Candidate& a = candidates[j];
    for (std::size_t k = j + 1; k < n; ++k) {
      const Candidate& b = candidates[k];
      const Point2d d{b.x - a.x, b.y - a.y};
      const double dx = std::abs(d.x * across.x + d.y * across.y);
      const double dy = std::abs(d.x * down.x + d.y * down.y);
      if (dx > max_gap_px || dy > 0.4 * dx) continue;
      const double ratio = std::max(a.area_px2, 1e-3) / std::max(b.area_px2, 1e-3);
      if (ratio < 0.4 || ratio > 2.5) continue;
      // Similar blobs: teeth in a row are alike in brightness too. Tape clips (its peak
      // saturates), teeth do not: a saturated region beside an unsaturated one is the lower lip's
      // tape (often merged with a tooth) beside the teeth, not two teeth.
      if ((a.peak_luma >= kTapePeakLuma) != (b.peak_luma >= kTapePeakLuma)) continue;
      tooth[j] = tooth[k] = 1;
    }
  }
  return tooth;
}

namespace {

// The tunable settings of TrackerOptions by name (docs/tracking.md "Tuning").
std::vector<std::pair<const char*, double TrackerOptions::*>> tunables() {
  return {{"max_move_px_at_720p", &TrackerOptions::max_move_px_at_720p},
          {"velocity_gain", &TrackerOptions::velocity_gain},
          {"move_sigma_face", &TrackerOptions::move_sigma_face},
          {"envelope_sigma_face", &TrackerOptions::envelope_sigma_face},
          {"area_sigma_log", &TrackerOptions::area_sigma_log},
          {"lost_cost", &TrackerOptions::lost_cost},
          {"max_area_ratio", &TrackerOptions::max_area_ratio},
          {"min_area_ratio", &TrackerOptions::min_area_ratio},
          {"min_luma_ratio", &TrackerOptions::min_luma_ratio},
          {"min_peak_ratio", &TrackerOptions::min_peak_ratio},
          {"max_elongation", &TrackerOptions::max_elongation},
          {"envelope_margin_face", &TrackerOptions::envelope_margin_face},
          {"lost_growth", &TrackerOptions::lost_growth},
          {"swap_gain_face_sq", &TrackerOptions::swap_gain_face_sq},
          {"teeth_row_face", &TrackerOptions::teeth_row_face},
          {"articulation_face", &TrackerOptions::articulation_face},
          {"min_confidence", &TrackerOptions::min_confidence},
          {"merged_doubt", &TrackerOptions::merged_doubt}};
}

}  // namespace

std::vector<std::string> TrackerOptions::tunableNames() {
  std::vector<std::string> names;
  for (const auto& [name, field] : tunables()) names.emplace_back(name);
  return names;
}

std::optional<double> TrackerOptions::get(const std::string& name) const {
  for (const auto& [known, field] : tunables()) {
    if (name == known) return this->*field;
  }
  return std::nullopt;
}

Status TrackerOptions::set(const std::string& name, double value) {
  for (const auto& [known, field] : tunables()) {
    if (name == known) {
      this->*field = value;
      return Status::ok();
    }
  }
  std::string list;
  for (const std::string& n : tunableNames()) list += (list.empty() ? "" : ", ") + n;
  return Status::invalid("unknown tracker setting '" + name + "'; the settings are " + list);
}

Status TrackerOptions::validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(max_move_px_at_720p)) {
    return Status::invalid("max_move_px_at_720p " + std::to_string(max_move_px_at_720p) +
                           " must be > 0 (default 75)");
  }
  if (!(velocity_gain >= 0.0 && velocity_gain <= 1.5)) {
    return Status::invalid("velocity_gain " + std::to_string(velocity_gain) +
                           " must be in [0, 1.5] (default 0.8)");
  }
  if (!positive(move_sigma_face) || !positive(envelope_sigma_face) || !positive(area_sigma_log)) {
    return Status::invalid("move_sigma_face, envelope_sigma_face and area_sigma_log must be > 0");
  }
  if (!positive(lost_cost)) return Status::invalid("lost_cost must be > 0 (default 30)");
  if (!(max_area_ratio >= 1.0)) return Status::invalid("max_area_ratio must be >= 1 (default 3)");
  if (!(min_area_ratio >= 0.0 && min_area_ratio <= 1.0)) {
    return Status::invalid("min_area_ratio must be in [0, 1] (default 0.15)");
  }
  if (!(min_luma_ratio >= 0.0 && min_luma_ratio <= 1.0)) {
    return Status::invalid("min_luma_ratio must be in [0, 1] (default 0.75; 0 = off)");
  }
  if (!(min_peak_ratio >= 0.0 && min_peak_ratio <= 1.0)) {
    return Status::invalid("min_peak_ratio must be in [0, 1] (default 0.8; 0 = off)");
  }
  if (!(max_elongation >= 1.0)) return Status::invalid("max_elongation must be >= 1 (default 3)");
  if (!positive(envelope_margin_face)) {
    return Status::invalid("envelope_margin_face must be > 0 (default 0.2)");
  }
  if (!(lost_growth >= 0.0)) return Status::invalid("lost_growth must be >= 0 (default 0.5)");
  if (!(swap_gain_face_sq >= 0.0)) return Status::invalid("swap_gain_face_sq must be >= 0");
  if (!(teeth_row_face >= 0.0 && teeth_row_face <= 0.5)) {
    return Status::invalid("teeth_row_face must be in [0, 0.5] (default 0.075; 0 = off)");
  }
  if (!(articulation_face >= 0.0 && articulation_face <= 0.5)) {
    return Status::invalid("articulation_face must be in [0, 0.5] (default 0.022; 0 = off)");
  }
  if (!(merged_doubt >= 0.0 && merged_doubt <= 1.0)) {
    return Status::invalid("merged_doubt must be in [0, 1] (default 0.6; 1 = off)");
  }
  if (!(min_confidence >= 0.0 && min_confidence < 1.0)) {
    return Status::invalid("min_confidence must be in [0, 1) (default 0.25; 0 = off)");
  }
  return Status::ok();
}

std::int64_t TrackSummary::found() const {
  std::int64_t n = 0;
  for (const auto& m : markers) n += m.found;
  return n;
}
std::int64_t TrackSummary::lost() const {
  std::int64_t n = 0;
  for (const auto& m : markers) n += m.lost;
  return n;
}
std::int64_t TrackSummary::interpolated() const {
  std::int64_t n = 0;
  for (const auto& m : markers) n += m.interpolated;
  return n;
}

std::string TrackSummary::brief() const {
  const std::int64_t all = found() + lost();
  return std::to_string(frames) + " frames, " + std::to_string(found()) + " found, " +
         std::to_string(lost()) + " lost (" + percent(lost(), all) + "), " +
         std::to_string(interpolated()) + " interpolated, " + std::to_string(swaps_resolved) +
         " swaps resolved, rejected: area " + std::to_string(rejected_area) + ", brightness " +
         std::to_string(rejected_brightness) + ", shape " + std::to_string(rejected_shape) +
         ", envelope " + std::to_string(rejected_envelope) + ", teeth " +
         std::to_string(rejected_teeth) + ", articulation " +
         std::to_string(rejected_articulation) + ", low confidence " +
         std::to_string(rejected_confidence) + "; both directions: disagreed " +
         std::to_string(directions_disagreed) + ", found backward " +
         std::to_string(found_backward);
}

std::string TrackSummary::perMarker() const {
  std::string out;
  for (const auto& m : markers) {
    char line[200];
    std::snprintf(line, sizeof line,
                  "%-16s found %7lld  lost %6lld  interpolated %6lld  reacquired %4lld\n",
                  m.id.c_str(), static_cast<long long>(m.found), static_cast<long long>(m.lost),
                  static_cast<long long>(m.interpolated), static_cast<long long>(m.reacquired));
    out += line;
  }
  return out;
}

Tracker::Tracker(Calibration calibration, TrackerOptions options)
    : calibration_(std::move(calibration)), options_(options) {
  throwIfInvalid(options_.validate(), "tracker options");
  throwIfInvalid(calibration_.validate(), "calibration");
  max_move_px_ = options_.max_move_px_at_720p * calibration_.video_height / 720.0;
  face_px_ = calibration_.faceScalePx();
  const std::size_t m = calibration_.layout.size();
  envelope_.resize(m);
  for (std::size_t i = 0; i < m; ++i) {
    const auto& n = calibration_.marker(Expression::neutral, i);
    const auto& lo = calibration_.marker(Expression::min, i);
    const auto& hi = calibration_.marker(Expression::max, i);
    Envelope& e = envelope_[i];
    e.neutral = n.position();
    e.min = lo.position();
    e.max = hi.position();
    e.area_neutral = n.area_px2;
    e.area_at_min = lo.area_px2;
    e.area_at_max = hi.area_px2;
    e.area_min = std::min({n.area_px2, lo.area_px2, hi.area_px2});
    e.area_max = std::max({n.area_px2, lo.area_px2, hi.area_px2});
    // Brightness and shape: the least bright / most elongated calibrated appearance (by-hand
    // markers without a region carry 0 and do not count).
    double luma = 0.0, peak = 0.0, elongation = 1.0;
    for (const auto* c : {&n, &lo, &hi}) {
      if (c->mean_luma > 0.0) luma = luma > 0.0 ? std::min(luma, c->mean_luma) : c->mean_luma;
      if (c->peak_luma > 0.0) peak = peak > 0.0 ? std::min(peak, c->peak_luma) : c->peak_luma;
      elongation = std::max(elongation, c->elongation);
    }
    e.luma = luma;
    e.peak = peak;
    e.elongation = elongation;
    // The tape alone: at neutral and min the mouth is closed; at a wide-open max the lower lip's
    // tape may have merged with the teeth beside it (larger, dimmer).
    e.clean_area = std::max(n.area_px2, lo.area_px2);
    e.clean_luma = 0.0;
    for (const auto* c : {&n, &lo}) {
      if (c->mean_luma > 0.0) {
        e.clean_luma = e.clean_luma > 0.0 ? std::min(e.clean_luma, c->mean_luma) : c->mean_luma;
      }
    }
    if (hi.mean_luma > 0.0 && e.clean_luma > 0.0 && hi.mean_luma < 0.88 * e.clean_luma) {
      e.luma = e.clean_luma;  // max merged: judge brightness by the tape alone
    }
  }
  for (const auto& id : calibration_.layout.control_markers) {
    controls_.push_back(calibration_.layout.indexOf(id));
  }
  summary_.markers.resize(m);
  for (std::size_t i = 0; i < m; ++i) summary_.markers[i].id = calibration_.layout.markers[i].id;

  // The face's axes in the image, and the teeth's largest gap: never as close as the layout's
  // own markers lie beside each other.
  const Similarity2d& f = calibration_.image_from_face;
  {
    const Point2d a = f.applyVector({1.0, 0.0});
    const double len = std::hypot(a.x, a.y);
    if (len > 0.0) across_ = {a.x / len, a.y / len};
  }
  teeth_gap_px_ = options_.teeth_row_face * face_px_;
  for (std::size_t i = 0; i < m; ++i) {
    for (std::size_t k = i + 1; k < m; ++k) {
      const Point2d d = envelope_[k].neutral - envelope_[i].neutral;
      const double dx = std::abs(d.x * across_.x + d.y * across_.y);
      const double dy = std::abs(-d.x * across_.y + d.y * across_.x);
      if (dy <= 0.4 * dx) teeth_gap_px_ = std::min(teeth_gap_px_, 0.6 * dx);
    }
  }
  // Jaw riders: moved down the face by more than 0.1 face units from neutral to max.
  const Point2d down{-across_.y, across_.x};
  std::vector<std::size_t> riders;
  for (std::size_t i = 0; i < m; ++i) {
    const Point2d d = envelope_[i].max - envelope_[i].neutral;
    if (d.x * down.x + d.y * down.y > 0.1 * face_px_) riders.push_back(i);
  }
  anchor_offsets_.assign(m, {});
  if (riders.size() >= 2 && options_.articulation_face > 0.0 && !controls_.empty()) {
    const Point2d c = envelope_[controls_.front()].neutral;
    std::size_t anchor = riders.front();
    for (std::size_t i : riders) {
      if (distSq(envelope_[i].neutral, c) > distSq(envelope_[anchor].neutral, c)) anchor = i;
    }
    anchor_ = static_cast<std::int64_t>(anchor);
    const Envelope& a = envelope_[anchor];
    const Envelope& a0 = envelope_[anchor];
    const double anchor_drop = (a0.max - a0.neutral).x * down.x + (a0.max - a0.neutral).y * down.y;
    for (std::size_t i : riders) {
      if (i == anchor) continue;
      // A follower drops nearly as far as the anchor and sits on the jaw's middle (mouth corners
      // move with the jaw only in part, and with the smile).
      const Point2d d = envelope_[i].max - envelope_[i].neutral;
      const Point2d side = envelope_[i].neutral - a0.neutral;
      if (d.x * down.x + d.y * down.y < 0.7 * anchor_drop ||
          std::abs(side.x * across_.x + side.y * across_.y) > 0.15 * face_px_) {
        continue;
      }
      followers_.push_back(i);
      const Envelope& e = envelope_[i];
      anchor_offsets_[i] = {e.neutral - a.neutral, e.min - a.min, e.max - a.max};
    }
  }
  initialise();
}

void Tracker::initialise() {
  const std::size_t m = calibration_.layout.size();
  state_.assign(m, MarkerState{});
  current_.assign(m, MarkerObservation{});
  for (std::size_t i = 0; i < m; ++i) {
    state_[i].position = envelope_[i].neutral;
    state_[i].face_relative = envelope_[i].neutral;
    state_[i].area_px2 = envelope_[i].area_neutral;
    state_[i].frames_lost = 1000;  // unknown: search the whole calibration envelope
    current_[i] = {
        envelope_[i].neutral.x, envelope_[i].neutral.y, envelope_[i].area_neutral, false, -1, 0.0};
  }
  face_motion_ = Similarity2d{};
  started_ = false;
}

void Tracker::reset() {
  initialise();
  for (auto& m : summary_.markers) m = MarkerTrackCounts{m.id};
  const std::vector<MarkerTrackCounts> markers = summary_.markers;
  summary_ = TrackSummary{};
  summary_.markers = markers;
}

void Tracker::restartFrom(const std::vector<MarkerObservation>& observations) {
  if (observations.size() != state_.size()) {
    throw std::invalid_argument("Tracker::restartFrom: " + std::to_string(observations.size()) +
                                " observations for " + std::to_string(state_.size()) + " markers");
  }
  for (std::size_t i = 0; i < state_.size(); ++i) {
    MarkerState& s = state_[i];
    const MarkerObservation& o = observations[i];
    s.position = {o.x, o.y};
    s.velocity = {};
    if (o.area_px2 > 0.0) s.area_px2 = o.area_px2;
    s.found = o.found;
    s.frames_lost = o.found ? 0 : 1;
    current_[i] = o;
  }
  started_ = true;
  updateFaceMotion();
  const Similarity2d back = face_motion_.inverse();
  for (auto& s : state_) {
    if (s.found) s.face_relative = back.apply(s.position);
  }
  // Jaw followers restart from the offsets these positions show (or forget a stale one).
  if (anchor_ >= 0) {
    const MarkerState& a = state_[static_cast<std::size_t>(anchor_)];
    for (std::size_t i : followers_) {
      MarkerState& s = state_[i];
      s.offset_known = s.found && a.found;
      if (s.offset_known) s.anchor_offset = s.position - a.position;
    }
  }
}

void Tracker::place(std::size_t marker, const MarkerObservation& observation) {
  std::vector<MarkerObservation> all = current_;
  all.at(marker) = observation;
  // Velocities of the other markers survive a placement: only the placed one starts afresh.
  std::vector<Point2d> velocities;
  for (const auto& s : state_) velocities.push_back(s.velocity);
  restartFrom(all);
  for (std::size_t i = 0; i < state_.size(); ++i) {
    if (i != marker && state_[i].found) state_[i].velocity = velocities[i];
  }
}

bool Tracker::refindsNext() const {
  if (options_.method == AssignmentMethod::thesis) return true;  // no envelope bound
  std::size_t lost = 0;
  for (const auto& s : state_) lost += s.found ? 0 : 1;
  return !started_ || 2 * lost > state_.size();
}

Tracker::SearchBox Tracker::searchBox(std::size_t marker) const {
  const MarkerState& s = state_.at(marker);
  const Envelope& e = envelope_[marker];
  if (s.found) {
    const Point2d pred = s.position + options_.velocity_gain * s.velocity;
    return {pred.x - max_move_px_, pred.y - max_move_px_, pred.x + max_move_px_,
            pred.y + max_move_px_};
  }
  // As updateOptimal: within the grown radius of the face-relative prediction and within the
  // envelope margin of the calibration segments moved with the face.
  const Similarity2d& T = face_motion_;
  const Point2d pred = T.apply(s.face_relative);
  const double radius =
      max_move_px_ * (1.0 + options_.lost_growth * static_cast<double>(s.frames_lost));
  const Point2d a = T.apply(e.min), b = T.apply(e.neutral), c = T.apply(e.max);
  const double margin = options_.envelope_margin_face * face_px_;
  SearchBox box{std::min({a.x, b.x, c.x}) - margin, std::min({a.y, b.y, c.y}) - margin,
                std::max({a.x, b.x, c.x}) + margin, std::max({a.y, b.y, c.y}) + margin};
  box.x0 = std::max(box.x0, pred.x - radius);
  box.y0 = std::max(box.y0, pred.y - radius);
  box.x1 = std::min(box.x1, pred.x + radius);
  box.y1 = std::min(box.y1, pred.y + radius);
  if (box.x1 < box.x0) box.x1 = box.x0;
  if (box.y1 < box.y0) box.y1 = box.y0;
  return box;
}

const std::vector<MarkerObservation>& Tracker::update(const FrameCandidates& frame) {
  if (options_.method == AssignmentMethod::thesis) {
    updateThesis(frame);
  } else {
    updateOptimal(frame);
  }
  started_ = true;
  ++summary_.frames;
  return current_;
}

void Tracker::updateFaceMotion() {
  // The face's motion in the image since neutral, from the control marker(s): a translation with
  // one, a similarity (also roll and distance) with two.
  std::vector<Point2d> from, to;
  for (std::size_t c : controls_) {
    if (!state_[c].found) continue;
    from.push_back(envelope_[c].neutral);
    to.push_back(state_[c].position);
  }
  if (from.size() == 1) {
    face_motion_ = Similarity2d{};
    face_motion_.tx = to[0].x - from[0].x;
    face_motion_.ty = to[0].y - from[0].y;
  } else if (from.size() >= 2) {
    Similarity2d t = Similarity2d::fit(from, to, false);
    if (t.scale() > 0.8 && t.scale() < 1.25) face_motion_ = t;
  }
}

void Tracker::commit(const FrameCandidates& frame, const std::vector<std::int32_t>& choice,
                     const std::vector<double>& confidence) {
  const std::size_t m = state_.size();
  std::vector<char> used(frame.candidates.size(), 0);
  for (std::size_t i = 0; i < m; ++i) {
    MarkerState& s = state_[i];
    MarkerTrackCounts& counts = summary_.markers[i];
    if (choice[i] >= 0) {
      const Candidate& c = frame.candidates[static_cast<std::size_t>(choice[i])];
      used[static_cast<std::size_t>(choice[i])] = 1;
      const Point2d p{c.x, c.y};
      if (s.found) {
        s.velocity = p - s.position;
      } else {
        s.velocity = {};
        if (started_) ++counts.reacquired;
      }
      s.position = p;
      s.area_px2 = c.area_px2;
      s.found = true;
      s.frames_lost = 0;
      ++counts.found;
      current_[i] = {p.x,  p.y,       c.area_px2,
                     true, choice[i], confidence.empty() ? 1.0 : confidence[i]};
    } else {
      s.found = false;
      s.velocity = {};
      ++s.frames_lost;
      ++counts.lost;
      current_[i] = {s.position.x, s.position.y, s.area_px2, false, -1, 0.0};
    }
  }
  for (char u : used) summary_.unassigned_candidates += u ? 0 : 1;
  updateFaceMotion();
  const Similarity2d back = face_motion_.inverse();
  for (auto& s : state_) {
    if (s.found) s.face_relative = back.apply(s.position);
  }
  if (anchor_ >= 0) {
    const MarkerState& a = state_[static_cast<std::size_t>(anchor_)];
    for (std::size_t i : followers_) {
      MarkerState& s = state_[i];
      if (s.found && a.found) {
        s.anchor_offset = s.position - a.position;
        s.offset_known = true;
      }
    }
  }
}

void Tracker::updateOptimal(const FrameCandidates& frame) {
  const std::size_t m = state_.size();
  const std::size_t n = frame.candidates.size();

  // At the start, and when most markers are lost, find the face again from scratch: identify the
  // frame against the neutral expression to learn where the face has moved.
  std::size_t lost = 0;
  for (const auto& s : state_) lost += s.found ? 0 : 1;
  if (n >= 2 && (!started_ || 2 * lost > m)) {
    const IdentifyOptions relative = identifyAgainstNeutral(AgainstNeutral::refind);
    const Identification id =
        identifyPoints(calibration_.layout, calibration_.positions(Expression::neutral),
                       centres(frame.candidates), relative);
    if (2 * id.foundCount() >= m) {
      face_motion_ = id.image_from_reference;
      for (auto& s : state_) {
        if (!s.found) s.frames_lost = std::max<std::int64_t>(s.frames_lost, 1000);
      }
    }
  }

  const Similarity2d& T = face_motion_;
  const std::size_t cols = n + m;
  cost_.assign(m * cols, kInfeasible);
  const double sm2 = std::pow(options_.move_sigma_face * face_px_, 2);
  const double se2 = std::pow(options_.envelope_sigma_face * face_px_, 2);
  const double sa2 = options_.area_sigma_log * options_.area_sigma_log;
  const double margin2 = std::pow(options_.envelope_margin_face * face_px_, 2);
  std::vector<double> env_cost(m * std::max<std::size_t>(n, 1), 0.0);
  const std::vector<char> tooth = toothLike(frame.candidates, across_, teeth_gap_px_);
  for (char t : tooth) summary_.rejected_teeth += t ? 1 : 0;

  for (std::size_t i = 0; i < m; ++i) {
    const MarkerState& s = state_[i];
    const Envelope& e = envelope_[i];
    Point2d pred;
    double radius;
    if (s.found) {
      pred = s.position + options_.velocity_gain * s.velocity;
      radius = max_move_px_;
    } else {
      pred = T.apply(s.face_relative);
      radius = max_move_px_ * (1.0 + options_.lost_growth * static_cast<double>(s.frames_lost));
    }
    const double radius2 = radius * radius;
    const Point2d a = T.apply(e.min), b = T.apply(e.neutral), c = T.apply(e.max);
    const double max_elongation = std::max(options_.max_elongation, 1.5 * e.elongation);
    for (std::size_t j = 0; j < n; ++j) {
      const Candidate& cand = frame.candidates[j];
      const Point2d p{cand.x, cand.y};
      const double d2 = distSq(p, pred);
      if (d2 > radius2 || tooth[j]) continue;
      double t_min = 0.0, t_max = 0.0;
      const double env_min = distSqToSegment(p, b, a, &t_min);
      const double env_max = distSqToSegment(p, b, c, &t_max);
      const double env2 = std::min(env_min, env_max);
      // Plausibility: the first test failed is counted.
      if (cand.area_px2 > options_.max_area_ratio * e.area_max ||
          cand.area_px2 < options_.min_area_ratio * e.area_min) {
        ++summary_.rejected_area;
        continue;
      }
      // Tape merged with a tooth beside it (a region that clips, larger than the tape alone):
      // its mean is diluted by the tooth's area, so the share asked of it shrinks with the area
      // the tape fills (never under 0.6 of the ratio); its confidence says "merged" below.
      double luma_ratio = options_.min_luma_ratio;
      if (cand.peak_luma >= kTapePeakLuma && e.clean_area > 0.0 &&
          cand.area_px2 > 1.3 * e.clean_area) {
        luma_ratio *= std::max(0.6, e.clean_area / cand.area_px2);
      }
      if (options_.min_luma_ratio > 0.0 && e.luma > 0.0 && cand.mean_luma > 0.0 &&
          cand.mean_luma < luma_ratio * e.luma) {
        ++summary_.rejected_brightness;
        continue;
      }
      if (options_.min_peak_ratio > 0.0 && e.peak > 0.0 && cand.peak_luma > 0.0 &&
          cand.peak_luma < options_.min_peak_ratio * e.peak) {
        ++summary_.rejected_brightness;
        continue;
      }
      if (cand.elongation > max_elongation) {
        ++summary_.rejected_shape;
        continue;
      }
      if (env2 > margin2) {
        ++summary_.rejected_envelope;
        continue;
      }
      const double expected_area = env_min <= env_max
                                       ? e.area_neutral + t_min * (e.area_at_min - e.area_neutral)
                                       : e.area_neutral + t_max * (e.area_at_max - e.area_neutral);
      const double log_ratio =
          std::log(std::max(cand.area_px2, 1e-3) / std::max(expected_area, 1e-3));
      // A lost marker's old position says little: weigh its prediction less.
      const double move_weight = s.found ? 1.0 : 0.25;
      cost_[i * cols + j] = move_weight * d2 / sm2 + 2.0 * env2 / se2 + log_ratio * log_ratio / sa2;
      env_cost[i * n + j] = env2;
    }
    for (std::size_t k = 0; k < m; ++k) cost_[i * cols + n + k] = options_.lost_cost;
  }

  // A lost marker never takes a region that a tracked marker's prediction explains (within two
  // move sigmas): recovering it must not cost a tracked marker its identity.
  if (n > 0) {
    std::vector<double> claimed(n, std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < m; ++i) {
      const MarkerState& s = state_[i];
      if (!s.found) continue;
      const Point2d pred = s.position + options_.velocity_gain * s.velocity;
      for (std::size_t j = 0; j < n; ++j) {
        const Point2d p{frame.candidates[j].x, frame.candidates[j].y};
        claimed[j] = std::min(claimed[j], distSq(p, pred) / sm2);
      }
    }
    for (std::size_t i = 0; i < m; ++i) {
      if (state_[i].found) continue;
      for (std::size_t j = 0; j < n; ++j) {
        double& c = cost_[i * cols + j];
        if (c < kInfeasible && claimed[j] < 4.0) c += options_.lost_cost;
      }
    }
  }
  const std::vector<std::size_t> col = minCostAssignment(cost_, m, cols);
  std::vector<std::int32_t> choice(m, -1);
  for (std::size_t i = 0; i < m; ++i) {
    if (col[i] < n && cost_[i * cols + col[i]] < kInfeasible) {
      choice[i] = static_cast<std::int32_t>(col[i]);
    }
  }

  // Re-identification: swap two found markers whose candidates fit each other's calibration
  // envelopes much better (both pairings must be plausible).
  const double gain = options_.swap_gain_face_sq * face_px_ * face_px_;
  for (std::size_t i = 0; i < m; ++i) {
    for (std::size_t k = i + 1; k < m; ++k) {
      if (choice[i] < 0 || choice[k] < 0) continue;
      const auto ji = static_cast<std::size_t>(choice[i]);
      const auto jk = static_cast<std::size_t>(choice[k]);
      if (cost_[i * cols + jk] >= kInfeasible || cost_[k * cols + ji] >= kInfeasible) continue;
      const double now = env_cost[i * n + ji] + env_cost[k * n + jk];
      const double swapped = env_cost[i * n + jk] + env_cost[k * n + ji];
      if (swapped + gain < now) {
        std::swap(choice[i], choice[k]);
        ++summary_.swaps_resolved;
      }
    }
  }
  // Articulation: a jaw follower stays where the anchor (chin) and its offset put it.
  std::vector<double> confidence(m, 1.0);
  if (anchor_ >= 0 && n > 0) {
    const auto anchor = static_cast<std::size_t>(anchor_);
    const double r = options_.articulation_face * face_px_;
    const double bound = 0.05 * face_px_;
    for (std::size_t f : followers_) {
      if (choice[anchor] < 0) {
        if (choice[f] >= 0) confidence[f] *= 0.8;  // nothing to check it against
        continue;
      }
      const Candidate& ac = frame.candidates[static_cast<std::size_t>(choice[anchor])];
      const Point2d anchor_p{ac.x, ac.y};
      // The offset expected: the last one seen, else the neutral one turned with the face.
      const auto& cal = anchor_offsets_[f];
      const Point2d offset =
          state_[f].offset_known ? state_[f].anchor_offset : T.applyVector(cal[0]);
      const Point2d expected = anchor_p + offset;
      // A follower lost for some frames: its last offset may no longer hold (the lips part and
      // close as the jaw moves, or the offset was last seen on a region pulled toward the
      // teeth), so look further, up to 3x, but beyond r only at regions that clip as tape does
      // and only toward the anchor.
      const double r_look =
          state_[f].found
              ? r
              : std::min(3.0 * r, r * (1.0 + 0.25 * static_cast<double>(state_[f].frames_lost)));
      std::int32_t best = -1;
      double best_d2 = r_look * r_look;
      for (std::size_t j = 0; j < n; ++j) {
        if (cost_[f * cols + j] >= kInfeasible) continue;
        bool taken = false;
        for (std::size_t k = 0; k < m; ++k) {
          taken = taken || (k != f && choice[k] == static_cast<std::int32_t>(j));
        }
        if (taken) continue;
        const Point2d p{frame.candidates[j].x, frame.candidates[j].y};
        const double d2 = distSq(p, expected);
        // Beyond r: only clipped tape, and not farther from the anchor than expected (the
        // teeth sit on the lip's far side from the chin, toward the nose).
        if (d2 > r * r &&
            (frame.candidates[j].peak_luma < kTapePeakLuma ||
             std::sqrt(distSq(p, anchor_p)) > std::hypot(offset.x, offset.y) + 0.5 * r)) {
          continue;
        }
        // The offset must stay within the calibration's offsets (turned with the face).
        const Point2d o = p - anchor_p;
        const double env =
            std::min(distSqToSegment(o, T.applyVector(cal[0]), T.applyVector(cal[1])),
                     distSqToSegment(o, T.applyVector(cal[0]), T.applyVector(cal[2])));
        if (env > bound * bound) continue;
        if (d2 < best_d2) {
          best_d2 = d2;
          best = static_cast<std::int32_t>(j);
        }
      }
      if (best != choice[f]) {
        ++summary_.rejected_articulation;
        choice[f] = best;
      }
      if (best >= 0) confidence[f] *= 1.0 - 0.5 * best_d2 / (r_look * r_look);
    }
  }

  // Confidence: the cost against lost_cost, and the margin to the next candidate this marker
  // could have taken.
  for (std::size_t i = 0; i < m; ++i) {
    if (choice[i] < 0) {
      confidence[i] = 0.0;
      continue;
    }
    const double chosen = cost_[i * cols + static_cast<std::size_t>(choice[i])];
    double second = options_.lost_cost;
    for (std::size_t j = 0; j < n; ++j) {
      if (static_cast<std::int32_t>(j) == choice[i]) continue;
      bool taken = false;
      for (std::size_t k = 0; k < m; ++k)
        taken = taken || choice[k] == static_cast<std::int32_t>(j);
      if (!taken) second = std::min(second, cost_[i * cols + j]);
    }
    double fit = std::clamp(1.0 - chosen / options_.lost_cost, 0.0, 1.0);
    // A region far larger and dimmer than the tape ever was: the tape merged with something
    // (a tooth beside the lip); its centre is pulled toward it.
    const Candidate& cand = frame.candidates[static_cast<std::size_t>(choice[i])];
    const Envelope& e = envelope_[i];
    if (cand.area_px2 > 1.8 * e.clean_area && e.clean_luma > 0.0 && cand.mean_luma > 0.0 &&
        cand.mean_luma < 0.88 * e.clean_luma) {
      fit *= options_.merged_doubt;
    }
    // A region cut by the image's edge: its centre is pulled inward.
    const double reach = 0.5 * std::max(cand.box_width, cand.box_height) + 1.0;
    if (cand.x < reach || cand.y < reach || cand.x > calibration_.video_width - reach ||
        cand.y > calibration_.video_height - reach) {
      fit *= 0.2;
    }
    const double margin = std::clamp((second - chosen) / 4.0, 0.0, 1.0);
    confidence[i] *= fit * (0.5 + 0.5 * margin);
    if (confidence[i] < options_.min_confidence) {
      ++summary_.rejected_confidence;
      choice[i] = -1;
      confidence[i] = 0.0;
    }
  }
  commit(frame, choice, confidence);
}

void Tracker::updateThesis(const FrameCandidates& frame) {
  const std::size_t m = state_.size();
  const std::size_t n = frame.candidates.size();
  const double move2 = max_move_px_ * max_move_px_;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> w(m * n, kInf);
  for (std::size_t i = 0; i < m; ++i) {
    const Envelope& e = envelope_[i];
    for (std::size_t j = 0; j < n; ++j) {
      const Candidate& c = frame.candidates[j];
      const Point2d p{c.x, c.y};
      if (distSq(p, state_[i].position) > move2) continue;
      w[i * n + j] =
          thesisWeight(e.min, e.neutral, e.max, e.area_neutral, state_[i].position, p, c.area_px2);
    }
  }
  // The thesis's loop: best candidate per marker; duplicates go to the marker whose previous
  // position is closer (final); the others look again, never at a candidate they lost.
  std::vector<std::int32_t> choice(m, -1);
  std::vector<std::set<std::size_t>> excluded(m);
  std::vector<char> exhausted(m, 0);
  for (std::size_t iteration = 0; iteration <= m * n + m; ++iteration) {
    for (std::size_t i = 0; i < m; ++i) {
      if (choice[i] >= 0 || exhausted[i]) continue;
      double best = kInf;
      std::int32_t best_j = -1;
      for (std::size_t j = 0; j < n; ++j) {
        if (excluded[i].count(j)) continue;
        if (w[i * n + j] < best) {
          best = w[i * n + j];
          best_j = static_cast<std::int32_t>(j);
        }
      }
      choice[i] = best_j;
      if (best_j < 0) exhausted[i] = 1;
    }
    bool duplicates = false;
    for (std::size_t j = 0; j < n; ++j) {
      std::vector<std::size_t> holders;
      for (std::size_t i = 0; i < m; ++i) {
        if (choice[i] == static_cast<std::int32_t>(j)) holders.push_back(i);
      }
      if (holders.size() < 2) continue;
      duplicates = true;
      const Point2d p{frame.candidates[j].x, frame.candidates[j].y};
      const std::size_t winner =
          *std::min_element(holders.begin(), holders.end(), [&](auto a, auto b) {
            return distSq(state_[a].position, p) < distSq(state_[b].position, p);
          });
      for (std::size_t i : holders) {
        if (i == winner) continue;
        choice[i] = -1;
        excluded[i].insert(j);
        ++summary_.swaps_resolved;
      }
    }
    if (!duplicates) break;
  }

  // Identify the result again (thesis §5) and reorder if the identification disagrees.
  if (std::all_of(choice.begin(), choice.end(), [](auto c) { return c >= 0; })) {
    std::vector<Point2d> points;
    for (auto j : choice) {
      points.push_back({frame.candidates[static_cast<std::size_t>(j)].x,
                        frame.candidates[static_cast<std::size_t>(j)].y});
    }
    IdentifyOptions thesis;
    thesis.method = IdentifyMethod::thesis;
    thesis.image_from_face = calibration_.image_from_face;
    const Identification id =
        identifyPoints(calibration_.layout, nominalPositions(calibration_.layout), points, thesis);
    if (id.complete()) {
      std::vector<std::int32_t> reordered(m);
      for (std::size_t i = 0; i < m; ++i) reordered[i] = choice[*id.candidate_of_marker[i]];
      if (reordered != choice) {
        ++summary_.swaps_resolved;
        choice = reordered;
      }
    }
  }
  commit(frame, choice, {});
}

std::vector<std::vector<MarkerObservation>> combineDirections(
    const std::vector<FrameCandidates>& frames,
    const std::vector<std::vector<MarkerObservation>>& forward,
    const std::vector<std::vector<MarkerObservation>>& backward, TrackSummary& summary) {
  if (forward.size() != frames.size() || backward.size() != frames.size()) {
    throw std::invalid_argument("combineDirections: passes of different lengths");
  }
  std::vector<std::vector<MarkerObservation>> out = forward;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    std::vector<MarkerObservation>& o = out[f];
    const std::vector<MarkerObservation>& b = backward[f];
    if (b.size() != o.size()) throw std::invalid_argument("combineDirections: marker counts");
    std::vector<char> used(frames[f].candidates.size(), 0);
    for (std::size_t i = 0; i < o.size(); ++i) {
      if (!o[i].found || !b[i].found) continue;
      if (o[i].candidate != b[i].candidate && std::hypot(o[i].x - b[i].x, o[i].y - b[i].y) > 1.5) {
        if (f > 0) {  // lost holds the previous position, as the tracker's own losses do
          o[i].x = out[f - 1][i].x;
          o[i].y = out[f - 1][i].y;
        }
        o[i].found = false;
        o[i].candidate = -1;
        o[i].confidence = 0.0;
        ++summary.directions_disagreed;
        continue;
      }
      o[i].confidence = std::max(o[i].confidence, b[i].confidence);
    }
    for (const MarkerObservation& x : o) {
      if (x.found && x.candidate >= 0) used[static_cast<std::size_t>(x.candidate)] = 1;
    }
    for (std::size_t i = 0; i < o.size(); ++i) {
      if (o[i].found || !b[i].found || b[i].candidate < 0) continue;
      if (forward[f][i].found) continue;  // disagreed above: stays lost
      const auto c = static_cast<std::size_t>(b[i].candidate);
      if (c >= used.size() || used[c]) continue;
      used[c] = 1;
      o[i] = b[i];
      ++summary.found_backward;
    }
  }
  // Per-marker counts from the combined result (found again: a lost-to-found step).
  for (std::size_t i = 0; i < summary.markers.size(); ++i) {
    MarkerTrackCounts& counts = summary.markers[i];
    counts.found = counts.lost = counts.reacquired = 0;
    for (std::size_t f = 0; f < out.size(); ++f) {
      if (i >= out[f].size()) continue;
      if (out[f][i].found) {
        ++counts.found;
        if (f > 0 && !out[f - 1][i].found) ++counts.reacquired;
      } else {
        ++counts.lost;
      }
    }
  }
  return out;
}

Frame tracksFrame(std::int64_t time_ms, const std::vector<MarkerObservation>& observations) {
  Frame out(time_ms, observations.size() * 3);
  for (std::size_t i = 0; i < observations.size(); ++i) {
    const MarkerObservation& o = observations[i];
    const ValueState state = o.found ? ValueState::observed : ValueState::lost;
    out.set(i * 3, o.x, state);
    out.set(i * 3 + 1, o.y, state);
    out.set(i * 3 + 2, o.area_px2, state);
    out.confidence.push_back(static_cast<float>(o.confidence));
  }
  return out;
}

Clip trackFrames(const Calibration& calibration, const std::vector<FrameCandidates>& frames,
                 const TrackerOptions& options, const Progress& progress, TrackSummary* summary) {
  Tracker tracker(calibration, options);
  const std::vector<std::string> ids = calibration.layout.ids();
  const bool both =
      options.both_directions && options.method == AssignmentMethod::optimal && frames.size() > 1;
  const auto total = static_cast<std::int64_t>(both ? 2 * frames.size() : frames.size());
  std::vector<std::vector<MarkerObservation>> forward;
  forward.reserve(frames.size());
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if ((f & 255) == 0) {
      progress.checkCancelled();
      progress.report(static_cast<std::int64_t>(f), total, "track");
    }
    if (f > 0 && frames[f].time_ms <= frames[f - 1].time_ms) {
      throw InputError("detections: frame " + std::to_string(frames[f].frame) + " at " +
                       std::to_string(frames[f].time_ms) +
                       " ms does not come after the previous "
                       "frame's " +
                       std::to_string(frames[f - 1].time_ms) + " ms; detect again from the video");
    }
    forward.push_back(tracker.update(frames[f]));
  }
  TrackSummary result = tracker.summary();
  std::vector<std::vector<MarkerObservation>> combined;
  if (both) {
    Tracker back(calibration, options);
    std::vector<std::vector<MarkerObservation>> backward(frames.size());
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const std::size_t f = frames.size() - 1 - k;
      if ((k & 255) == 0) {
        progress.checkCancelled();
        progress.report(static_cast<std::int64_t>(frames.size() + k), total, "track");
      }
      backward[f] = back.update(frames[f]);
    }
    combined = combineDirections(frames, forward, backward, result);
  }
  const std::vector<std::vector<MarkerObservation>>& final_obs = both ? combined : forward;
  Clip clip(tracksLayout(ids));
  clip.reserve(frames.size());
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const auto& obs = final_obs[f];
    Frame out = tracksFrame(frames[f].time_ms, obs);
    clip.append(std::move(out));
  }
  progress.report(total, total, "track");
  if (summary) *summary = result;
  return clip;
}

}  // namespace ilme::markers
