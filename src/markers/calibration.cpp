#include "ilme/markers/calibration.hpp"

#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>

#include "ilme/markers/tracker.hpp"
#include "ilme/model/atomic_file.hpp"

namespace ilme::markers {

namespace {

constexpr const char* kFormat = "ilme-calibration";
constexpr int kVersion = 1;

[[noreturn]] void fail(const std::string& source, const std::string& message) {
  throw InputError(source + ": " + message);
}

std::string fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

std::string seconds(std::int64_t time_ms) {
  return fixed(static_cast<double>(time_ms) / 1000.0, 2) + " s";
}

std::string where(Point2d p) { return "(" + fixed(p.x, 0) + ", " + fixed(p.y, 0) + ")"; }

QJsonObject readObject(const std::string& json, const std::string& source, const char* what) {
  QJsonParseError error;
  const QJsonDocument doc = QJsonDocument::fromJson(QByteArray::fromStdString(json), &error);
  if (doc.isNull()) {
    fail(source, "not valid JSON (" + error.errorString().toStdString() + " at byte " +
                     std::to_string(error.offset) + ")");
  }
  if (!doc.isObject()) fail(source, std::string("not ") + what + " (the top level is no object)");
  return doc.object();
}

std::string readWhole(const std::filesystem::path& path, const char* what) {
  QFile file(QString::fromStdString(path.string()));
  if (!file.exists()) {
    throw InputError(path.string() + ": no such " + what + " file; check the path");
  }
  if (!file.open(QIODevice::ReadOnly)) throw InputError(path.string() + ": cannot be read");
  return file.readAll().toStdString();
}

std::optional<Expression> expressionFromString(const QString& word) {
  if (word == "neutral") return Expression::neutral;
  if (word == "min") return Expression::min;
  if (word == "max") return Expression::max;
  return std::nullopt;
}

double number(const QJsonObject& o, const char* key, const std::string& source,
              const std::string& context) {
  const QJsonValue v = o.value(key);
  if (!v.isDouble() || !std::isfinite(v.toDouble())) {
    fail(source, context + ": \"" + key + "\" must be a number");
  }
  return v.toDouble();
}

}  // namespace

std::string_view toString(Expression expression) {
  switch (expression) {
    case Expression::neutral:
      return "neutral";
    case Expression::min:
      return "min";
    case Expression::max:
      break;
  }
  return "max";
}

std::vector<Point2d> Calibration::positions(Expression e) const {
  std::vector<Point2d> out;
  for (const auto& m : at(e).markers) out.push_back(m.position());
  return out;
}

Status Calibration::validate() const {
  if (Status s = layout.validate(); !s) return Status::invalid("layout: " + s.message());
  if (video_width <= 0 || video_height <= 0) {
    return Status::invalid("video size " + std::to_string(video_width) + "x" +
                           std::to_string(video_height) + " must be positive");
  }
  for (Expression e : kExpressions) {
    const auto& markers = at(e).markers;
    if (markers.size() != layout.size()) {
      return Status::invalid("expression '" + std::string(toString(e)) + "' has " +
                             std::to_string(markers.size()) + " markers, the layout '" +
                             layout.name + "' needs " + std::to_string(layout.size()));
    }
    for (std::size_t i = 0; i < markers.size(); ++i) {
      const auto& m = markers[i];
      if (!std::isfinite(m.x) || !std::isfinite(m.y) || !(m.area_px2 >= 0.0)) {
        return Status::invalid("expression '" + std::string(toString(e)) + "' marker '" +
                               layout.markers[i].id + "' has a non-finite position or area");
      }
    }
  }
  if (!(image_from_face.scale() > 0.0)) return Status::invalid("the face scale is zero");
  return Status::ok();
}

std::string calibrationToJson(const Calibration& c) {
  QJsonObject root;
  root["format"] = kFormat;
  root["version"] = kVersion;
  root["layout"] =
      QJsonDocument::fromJson(QByteArray::fromStdString(markerLayoutToJson(c.layout))).object();
  QJsonObject threshold;
  for (const auto& [name, value] : c.threshold_parameters) {
    threshold[QString::fromStdString(name)] = value;
  }
  root["threshold"] = threshold;
  QJsonObject video;
  video["file"] = QString::fromStdString(c.video_file);
  video["width"] = c.video_width;
  video["height"] = c.video_height;
  video["rotation_deg"] = c.video_rotation_deg;
  root["video"] = video;
  QJsonObject face;
  face["scale_px"] = c.image_from_face.scale();
  face["rotation_deg"] = c.image_from_face.rotationDeg();
  face["mirrored"] = c.image_from_face.mirrored;
  face["origin"] = QJsonArray{c.image_from_face.tx, c.image_from_face.ty};
  root["face"] = face;
  QJsonObject expressions;
  for (Expression e : kExpressions) {
    QJsonObject ex;
    ex["time_ms"] = static_cast<qint64>(c.at(e).time_ms);
    QJsonArray markers;
    for (std::size_t i = 0; i < c.at(e).markers.size(); ++i) {
      const CalibratedMarker& m = c.at(e).markers[i];
      QJsonObject o;
      o["id"] = QString::fromStdString(c.layout.markers[i].id);
      o["x"] = m.x;
      o["y"] = m.y;
      o["area_px2"] = m.area_px2;
      o["mean_luma"] = m.mean_luma;
      o["peak_luma"] = m.peak_luma;
      o["elongation"] = m.elongation;
      o["by_hand"] = m.by_hand;
      markers.append(o);
    }
    ex["markers"] = markers;
    expressions[QString::fromUtf8(toString(e).data())] = ex;
  }
  root["expressions"] = expressions;
  return QJsonDocument(root).toJson(QJsonDocument::Indented).toStdString();
}

Calibration parseCalibration(const std::string& json, const std::string& source) {
  const QJsonObject root = readObject(json, source, "a calibration file");
  if (root.value("format").toString() != kFormat) {
    fail(source, std::string("not a calibration file (\"format\" must be \"") + kFormat +
                     "\"); make one with 'ilme calibrate'");
  }
  if (root.value("version").toInt() != kVersion) {
    fail(source, "calibration version " + std::to_string(root.value("version").toInt()) +
                     " is not supported; this Ilme reads version " + std::to_string(kVersion) +
                     "; run 'ilme calibrate' again");
  }
  Calibration c;
  if (!root.value("layout").isObject()) fail(source, "has no embedded \"layout\" object");
  c.layout = parseMarkerLayout(
      QJsonDocument(root.value("layout").toObject()).toJson().toStdString(), source + " (layout)");
  const QJsonObject threshold = root.value("threshold").toObject();
  for (auto it = threshold.begin(); it != threshold.end(); ++it) {
    if (!it.value().isDouble()) {
      fail(source, "threshold parameter '" + it.key().toStdString() + "' must be a number");
    }
    c.threshold_parameters[it.key().toStdString()] = it.value().toDouble();
  }
  const QJsonObject video = root.value("video").toObject();
  c.video_file = video.value("file").toString().toStdString();
  c.video_width = video.value("width").toInt();
  c.video_height = video.value("height").toInt();
  c.video_rotation_deg = video.value("rotation_deg").toInt();
  if (c.video_width <= 0 || c.video_height <= 0) {
    fail(source, "\"video\" must give a positive \"width\" and \"height\"");
  }
  const QJsonObject face = root.value("face").toObject();
  {
    const double scale = number(face, "scale_px", source, "face");
    const double rotation = number(face, "rotation_deg", source, "face") * std::numbers::pi / 180.0;
    const QJsonArray origin = face.value("origin").toArray();
    if (origin.size() != 2) fail(source, "face: \"origin\" must be [x, y]");
    c.image_from_face.a = scale * std::cos(rotation);
    c.image_from_face.b = scale * std::sin(rotation);
    c.image_from_face.mirrored = face.value("mirrored").toBool();
    c.image_from_face.tx = origin[0].toDouble();
    c.image_from_face.ty = origin[1].toDouble();
  }
  const QJsonObject expressions = root.value("expressions").toObject();
  for (Expression e : kExpressions) {
    const std::string name(toString(e));
    const QJsonValue value = expressions.value(QString::fromStdString(name));
    if (!value.isObject()) {
      fail(source, "has no expression '" + name + "'; run 'ilme calibrate' again");
    }
    const QJsonObject ex = value.toObject();
    c.at(e).time_ms = static_cast<std::int64_t>(ex.value("time_ms").toDouble());
    const QJsonArray markers = ex.value("markers").toArray();
    if (static_cast<std::size_t>(markers.size()) != c.layout.size()) {
      std::string missing;
      std::set<std::string> listed;
      for (const auto& m : markers)
        listed.insert(m.toObject().value("id").toString().toStdString());
      for (const auto& spec : c.layout.markers) {
        if (!listed.count(spec.id)) missing += (missing.empty() ? "" : ", ") + spec.id;
      }
      fail(source, "expression '" + name + "' lists " + std::to_string(markers.size()) +
                       " markers, the layout '" + c.layout.name + "' needs " +
                       std::to_string(c.layout.size()) +
                       (missing.empty() ? "" : " (missing " + missing + ")") +
                       "; run 'ilme calibrate' again");
    }
    c.at(e).markers.assign(c.layout.size(), CalibratedMarker{});
    std::vector<char> seen(c.layout.size(), 0);
    for (const auto& mv : markers) {
      const QJsonObject o = mv.toObject();
      const std::string id = o.value("id").toString().toStdString();
      const auto index = c.layout.find(id);
      const std::string context = "expression '" + name + "' marker '" + id + "'";
      if (!index) {
        fail(source, context + " is not in the layout '" + c.layout.name + "'");
      }
      if (seen[*index]) fail(source, context + " is listed twice");
      seen[*index] = 1;
      CalibratedMarker& m = c.at(e).markers[*index];
      m.x = number(o, "x", source, context);
      m.y = number(o, "y", source, context);
      m.area_px2 = number(o, "area_px2", source, context);
      m.mean_luma = o.value("mean_luma").toDouble(0.0);
      m.peak_luma = o.value("peak_luma").toDouble(0.0);
      m.elongation = o.value("elongation").toDouble(1.0);
      m.by_hand = o.value("by_hand").toBool(false);
    }
  }
  throwIfInvalid(c.validate(), source);
  return c;
}

void writeCalibration(const Calibration& calibration, const std::filesystem::path& path) {
  throwIfInvalid(calibration.validate(), path.string());
  const std::string text = calibrationToJson(calibration);
  writeFileAtomically(path, [&](std::ostream& out) { out << text; });
}

Calibration readCalibration(const std::filesystem::path& path) {
  return parseCalibration(readWhole(path, "calibration"), path.string());
}

void checkVideoSize(const Calibration& c, int width, int height,
                    const std::string& calibration_source, const std::string& video_source) {
  if (c.video_width == width && c.video_height == height) return;
  throw InputError(calibration_source + ": made on a " + std::to_string(c.video_width) + "x" +
                   std::to_string(c.video_height) + " video, but " + video_source + " is " +
                   std::to_string(width) + "x" + std::to_string(height) +
                   "; calibrate on a video from the same camera setting");
}

void checkLayout(const Calibration& c, const MarkerLayout& layout,
                 const std::string& calibration_source) {
  if (c.layout.name == layout.name && c.layout.ids() == layout.ids()) return;
  throw InputError(calibration_source + ": made for the marker layout '" + c.layout.name + "' (" +
                   std::to_string(c.layout.size()) + " markers), not '" + layout.name + "' (" +
                   std::to_string(layout.size()) +
                   " markers); calibrate again with the layout you want, or drop --layout");
}

void checkExpressionTimes(const std::array<std::int64_t, 3>& times_ms, std::int64_t duration_ms,
                          const std::string& video_source) {
  for (Expression e : kExpressions) {
    const std::int64_t t = times_ms[static_cast<std::size_t>(e)];
    const std::string option = "--" + std::string(toString(e));
    if (t < 0) throw InputError(option + " " + seconds(t) + " is negative; give a time in seconds");
    if (t > duration_ms) {
      throw InputError(option + " " + seconds(t) + " is beyond the end of " + video_source + " (" +
                       seconds(duration_ms) + "); pick a time within the video");
    }
  }
}

HandMarkers parseHandMarkers(const std::string& json, const std::string& source,
                             const MarkerLayout& layout) {
  const QJsonObject root = readObject(json, source, "a hand-marker file");
  HandMarkers out;
  for (auto it = root.begin(); it != root.end(); ++it) {
    if (it.key() == "format" || it.key() == "version") continue;
    const auto expression = expressionFromString(it.key());
    if (!expression) {
      fail(source, "unknown expression '" + it.key().toStdString() +
                       "'; use \"neutral\", \"min\" or \"max\"");
    }
    const QJsonObject markers = it.value().toObject();
    for (auto m = markers.begin(); m != markers.end(); ++m) {
      const std::string id = m.key().toStdString();
      if (!layout.find(id)) {
        fail(
            source, "marker '" + id + "' is not in the layout '" + layout.name + "' (" + [&] {
              std::string all;
              for (const auto& s : layout.markers) all += (all.empty() ? "" : ", ") + s.id;
              return all;
            }() + ")");
      }
      const QJsonArray v = m.value().toArray();
      if ((v.size() != 2 && v.size() != 3) || !v[0].isDouble() || !v[1].isDouble() ||
          (v.size() == 3 && !v[2].isDouble())) {
        fail(source, it.key().toStdString() + " marker '" + id +
                         "' must be [x, y] or [x, y, area] in image pixels");
      }
      HandMarker hand{v[0].toDouble(), v[1].toDouble(), std::nullopt};
      if (v.size() == 3) hand.area_px2 = v[2].toDouble();
      out[*expression][id] = hand;
    }
  }
  return out;
}

HandMarkers readHandMarkers(const std::filesystem::path& path, const MarkerLayout& layout) {
  return parseHandMarkers(readWhole(path, "hand-marker"), path.string(), layout);
}

Status CalibrateOptions::validate() const {
  if (Status s = identify.validate(); !s) return Status::invalid("identify: " + s.message());
  if (!(min_peak_ratio >= 0.0 && min_peak_ratio <= 1.0)) {
    return Status::invalid("min_peak_ratio must be in [0, 1] (default 0.8; 0 = off)");
  }
  if (!(hand_snap_px_at_720p >= 0.0)) {
    return Status::invalid("hand_snap_px_at_720p must be >= 0");
  }
  return Status::ok();
}

namespace {

// Identifies one expression. `reference` in reference units; hand markers fixed.
std::vector<CalibratedMarker> identifyExpression(const CalibrationInput& input, Expression e,
                                                 const std::vector<Point2d>& reference,
                                                 const IdentifyOptions& identify, double snap_px,
                                                 double min_peak_luma, Similarity2d* fitted) {
  const MarkerLayout& layout = input.layout;
  const ExpressionFrame& frame = input.frames[static_cast<std::size_t>(e)];
  const std::string name(toString(e));
  std::vector<Candidate> candidates = frame.candidates;
  std::vector<std::optional<CalibratedMarker>> result(layout.size());

  // Hand-given markers first: they take the nearest region's area within the snap radius.
  std::vector<std::pair<std::size_t, Point2d>> hand_points;
  if (auto it = input.hand.find(e); it != input.hand.end()) {
    for (const auto& [id, hand] : it->second) {
      const std::size_t index = layout.indexOf(id);
      CalibratedMarker m;
      m.x = hand.x;
      m.y = hand.y;
      m.by_hand = true;
      std::optional<std::size_t> nearest;
      double best = snap_px * snap_px;
      for (std::size_t j = 0; j < candidates.size(); ++j) {
        const double d = distSq({candidates[j].x, candidates[j].y}, {hand.x, hand.y});
        if (d <= best) {
          best = d;
          nearest = j;
        }
      }
      if (nearest) {
        m.area_px2 = candidates[*nearest].area_px2;
        m.mean_luma = candidates[*nearest].mean_luma;
        m.peak_luma = candidates[*nearest].peak_luma;
        m.elongation = candidates[*nearest].elongation;
        candidates.erase(candidates.begin() + static_cast<std::ptrdiff_t>(*nearest));
      }
      if (hand.area_px2) m.area_px2 = *hand.area_px2;
      result[index] = m;
      hand_points.emplace_back(index, Point2d{hand.x, hand.y});
    }
  }

  // Regions too dim at their brightest to be tape (teeth, skin) take no part.
  if (min_peak_luma > 0.0) {
    std::erase_if(candidates, [&](const Candidate& c) {
      return c.peak_luma > 0.0 && c.peak_luma < min_peak_luma;
    });
  }
  // Identify the rest with the hand points among the candidates, then pin the hand points.
  std::vector<Point2d> points = centres(candidates);
  for (const auto& [index, p] : hand_points) points.push_back(p);
  Identification id;
  if (hand_points.size() < layout.size()) {
    id = identifyPoints(layout, reference, points, identify);
    if (fitted) *fitted = id.image_from_reference;
  } else {
    id.candidate_of_marker.assign(layout.size(), std::nullopt);
    std::vector<Point2d> to(layout.size());
    for (const auto& [index, p] : hand_points) to[index] = p;
    id.image_from_reference = Similarity2d::fit(reference, to, identify.mirror == MirrorMode::yes);
    if (fitted) *fitted = id.image_from_reference;
  }
  for (std::size_t i = 0; i < layout.size(); ++i) {
    if (result[i] || !id.candidate_of_marker[i]) continue;
    const std::size_t j = *id.candidate_of_marker[i];
    if (j >= candidates.size()) continue;  // a hand point taken by another marker: not found
    const Candidate& c = candidates[j];
    result[i] =
        CalibratedMarker{c.x, c.y, c.area_px2, c.mean_luma, c.peak_luma, c.elongation, false};
  }

  std::vector<std::size_t> missing;
  for (std::size_t i = 0; i < layout.size(); ++i) {
    if (!result[i]) missing.push_back(i);
  }
  if (!missing.empty()) {
    const std::size_t shown = frame.candidates.size();
    std::string message = "calibration: expression '" + name + "' at " + seconds(frame.time_ms) +
                          " shows " + std::to_string(shown) + " bright region" +
                          (shown == 1 ? "" : "s") + ", the layout '" + layout.name + "' needs " +
                          std::to_string(layout.size());
    if (shown > 0) {
      message += "; regions at";
      const std::size_t listed = std::min<std::size_t>(shown, 30);
      for (std::size_t j = 0; j < listed; ++j) {
        message += " " + where({frame.candidates[j].x, frame.candidates[j].y});
      }
      if (listed < shown) message += " ...";
    }
    message += "; not identified:";
    for (std::size_t k = 0; k < missing.size(); ++k) {
      const Point2d expected = id.image_from_reference.apply(reference[missing[k]]);
      message += std::string(k ? "," : "") + " " + layout.markers[missing[k]].id +
                 " (expected near " + where(expected) + ")";
    }
    message += "; pick another frame with --" + name +
               ", tune --block-size/--offset, or give the missing marker by hand with --markers";
    throw InputError(message);
  }
  std::vector<CalibratedMarker> out;
  for (auto& m : result) out.push_back(*m);
  return out;
}

}  // namespace

Calibration calibrate(const CalibrationInput& input, const CalibrateOptions& options) {
  throwIfInvalid(options.validate(), "calibration options");
  throwIfInvalid(input.layout.validate(), "layout '" + input.layout.name + "'");
  if (input.video_width <= 0 || input.video_height <= 0) {
    throw InputError("calibration: the video size is unknown");
  }
  Calibration c;
  c.layout = input.layout;
  c.threshold_parameters = input.threshold_parameters;
  c.video_width = input.video_width;
  c.video_height = input.video_height;
  c.video_rotation_deg = input.video_rotation_deg;
  c.video_file = input.video_file;
  for (Expression e : kExpressions)
    c.at(e).time_ms = input.frames[static_cast<std::size_t>(e)].time_ms;
  const double snap = options.hand_snap_px_at_720p * input.video_height / 720.0;

  // Neutral against the layout's nominal shape (any orientation); min and max against neutral.
  const std::vector<Point2d> nominal = nominalPositions(input.layout);
  auto median_peak = [](std::vector<double> peaks) {
    std::erase_if(peaks, [](double p) { return !(p > 0.0); });
    if (peaks.empty()) return 0.0;
    std::nth_element(peaks.begin(), peaks.begin() + static_cast<std::ptrdiff_t>(peaks.size() / 2),
                     peaks.end());
    return peaks[peaks.size() / 2];
  };
  std::vector<double> peaks;
  for (const auto& cand : input.frames[0].candidates) peaks.push_back(cand.peak_luma);
  // Actors' faces and tape placement differ from the layout's nominal positions: when the
  // nominal fit leaves markers unidentified, try again with a wider outlier radius and without
  // the regions clearly dimmer than tape (skin glints: the nose tip, the eyes). The neutral's
  // own geometry then becomes the reference for min and max.
  const double min_peak_neutral = options.min_peak_ratio * median_peak(peaks);
  try {
    c.at(Expression::neutral).markers = identifyExpression(
        input, Expression::neutral, nominal, options.identify, snap, min_peak_neutral, nullptr);
  } catch (const InputError&) {
    CalibrationInput bright = input;
    auto& candidates = bright.frames[static_cast<std::size_t>(Expression::neutral)].candidates;
    std::vector<double> means;
    for (const auto& cand : candidates) means.push_back(cand.mean_luma);
    const double typical = median_peak(means);
    std::erase_if(candidates, [&](const Candidate& cand) {
      return cand.mean_luma > 0.0 && cand.mean_luma < 0.8 * typical;
    });
    bool done = false;
    for (double fraction : {0.55, 0.8}) {
      IdentifyOptions wider = options.identify;
      wider.outlier_fraction = std::max(wider.outlier_fraction, fraction);
      try {
        c.at(Expression::neutral).markers = identifyExpression(
            bright, Expression::neutral, nominal, wider, snap, min_peak_neutral, nullptr);
        done = true;
        break;
      } catch (const InputError&) {
      }
    }
    if (!done) throw;
  }
  c.image_from_face = Similarity2d::fit(nominal, c.positions(Expression::neutral), [&] {
    // Keep the mirroring the identification chose.
    const auto p = c.positions(Expression::neutral);
    const auto proper = Similarity2d::fit(nominal, p, false);
    const auto flipped = Similarity2d::fit(nominal, p, true);
    auto residual = [&](const Similarity2d& t) {
      double s = 0;
      for (std::size_t i = 0; i < p.size(); ++i) s += distSq(t.apply(nominal[i]), p[i]);
      return s;
    };
    return residual(flipped) < residual(proper);
  }());
  IdentifyOptions relative;
  relative.method = IdentifyMethod::similarity;
  relative.mirror = MirrorMode::no;
  relative.outlier_fraction = 0.9;
  relative.max_rotation_deg = 25.0;
  relative.min_scale = 0.75;
  relative.max_scale = 1.33;
  const std::vector<Point2d> neutral = c.positions(Expression::neutral);
  // With the mouth open the teeth show as rows of bright blobs between the lips, and may merge
  // into wide regions: neither is tape. Rows (the teeth's signature, tracker.hpp toothLike),
  // regions far larger or more elongated than any neutral marker take no part in min and max.
  CalibrationInput open_mouth = input;
  {
    Point2d across = c.image_from_face.applyVector({1.0, 0.0});
    const double len = std::hypot(across.x, across.y);
    across = len > 0.0 ? (1.0 / len) * across : Point2d{1.0, 0.0};
    double gap = 0.075 * c.faceScalePx();
    for (std::size_t i = 0; i < neutral.size(); ++i) {
      for (std::size_t k = i + 1; k < neutral.size(); ++k) {
        const Point2d d = neutral[k] - neutral[i];
        const double dx = std::abs(d.x * across.x + d.y * across.y);
        const double dy = std::abs(-d.x * across.y + d.y * across.x);
        if (dy <= 0.4 * dx) gap = std::min(gap, 0.6 * dx);
      }
    }
    double max_area = 0.0, max_elongation = 1.0;
    for (const auto& m : c.at(Expression::neutral).markers) {
      max_area = std::max(max_area, m.area_px2);
      max_elongation = std::max(max_elongation, m.elongation);
    }
    for (Expression e : {Expression::min, Expression::max}) {
      auto& candidates = open_mouth.frames[static_cast<std::size_t>(e)].candidates;
      const std::vector<char> tooth = toothLike(candidates, across, gap);
      std::vector<Candidate> kept;
      for (std::size_t j = 0; j < candidates.size(); ++j) {
        const Candidate& cand = candidates[j];
        if (tooth[j] || (max_area > 0.0 && cand.area_px2 > 4.0 * max_area) ||
            cand.elongation > std::max(3.5, 1.5 * max_elongation)) {
          continue;
        }
        kept.push_back(cand);
      }
      candidates = std::move(kept);
    }
  }
  peaks.clear();
  for (const auto& m : c.at(Expression::neutral).markers) peaks.push_back(m.peak_luma);
  const double min_peak = options.min_peak_ratio * median_peak(peaks);
  for (Expression e : {Expression::min, Expression::max}) {
    c.at(e).markers = identifyExpression(open_mouth, e, neutral, relative, snap, min_peak, nullptr);
  }
  throwIfInvalid(c.validate(), "calibration");
  return c;
}

}  // namespace ilme::markers
