#include "ilme/markers/layout.hpp"

#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <set>

#include "ilme/model/assets.hpp"

namespace ilme::markers {

namespace {

constexpr const char* kFormat = "ilme-marker-layout";
constexpr int kVersion = 1;

[[noreturn]] void fail(const std::string& source, const std::string& message) {
  throw InputError(source + ": " + message);
}

}  // namespace

std::string_view toString(FaceRegion region) {
  return region == FaceRegion::upper ? "upper" : "lower";
}

std::string_view toString(FaceSide side) {
  switch (side) {
    case FaceSide::right: return "right";
    case FaceSide::left: return "left";
    case FaceSide::centre: break;
  }
  return "centre";
}

std::optional<std::size_t> MarkerLayout::find(std::string_view id) const {
  for (std::size_t i = 0; i < markers.size(); ++i) {
    if (markers[i].id == id) return i;
  }
  return std::nullopt;
}

std::size_t MarkerLayout::indexOf(std::string_view id) const {
  if (auto index = find(id)) return *index;
  throw InputError("marker layout '" + name + "' has no marker '" + std::string(id) + "'");
}

std::vector<std::string> MarkerLayout::ids() const {
  std::vector<std::string> out;
  for (const auto& m : markers) out.push_back(m.id);
  return out;
}

Status MarkerLayout::validate() const {
  if (markers.size() < 3) {
    return Status::invalid("has " + std::to_string(markers.size()) +
                           " markers; a layout needs at least 3");
  }
  std::set<std::string> seen;
  for (const auto& m : markers) {
    if (m.id.empty()) return Status::invalid("a marker has an empty id");
    if (m.id.find_first_of(", \t\"") != std::string::npos) {
      return Status::invalid("marker id '" + m.id + "' contains a comma, space or quote");
    }
    if (!seen.insert(m.id).second) return Status::invalid("marker id '" + m.id + "' appears twice");
  }
  if (control_markers.empty() || control_markers.size() > 2) {
    return Status::invalid("control_markers lists " + std::to_string(control_markers.size()) +
                           " markers; give one or two");
  }
  for (const auto& c : control_markers) {
    if (!find(c)) return Status::invalid("control marker '" + c + "' is not one of the markers");
  }
  return Status::ok();
}

MarkerLayout parseMarkerLayout(const std::string& json, const std::string& source) {
  QJsonParseError error;
  const QJsonDocument doc = QJsonDocument::fromJson(QByteArray::fromStdString(json), &error);
  if (doc.isNull()) {
    fail(source, "not valid JSON (" + error.errorString().toStdString() + " at byte " +
                     std::to_string(error.offset) + ")");
  }
  const QJsonObject root = doc.object();
  if (root.value("format").toString() != kFormat) {
    fail(source, std::string("not a marker layout (\"format\" must be \"") + kFormat + "\")");
  }
  if (root.value("version").toInt() != kVersion) {
    fail(source, "layout version " + std::to_string(root.value("version").toInt()) +
                     " is not supported; this Ilme reads version " + std::to_string(kVersion));
  }
  MarkerLayout layout;
  layout.name = root.value("name").toString().toStdString();
  layout.description = root.value("description").toString().toStdString();
  for (const auto& value : root.value("control_markers").toArray()) {
    layout.control_markers.push_back(value.toString().toStdString());
  }
  const QJsonArray markers = root.value("markers").toArray();
  for (qsizetype i = 0; i < markers.size(); ++i) {
    const QJsonObject m = markers[i].toObject();
    MarkerSpec spec;
    spec.id = m.value("id").toString().toStdString();
    spec.label = m.value("label").toString(QString::fromStdString(spec.id)).toStdString();
    const QString region = m.value("region").toString();
    if (region == "upper") {
      spec.region = FaceRegion::upper;
    } else if (region == "lower") {
      spec.region = FaceRegion::lower;
    } else {
      fail(source, "marker '" + spec.id + "': region must be \"upper\" or \"lower\"");
    }
    const QString side = m.value("side").toString("centre");
    if (side == "left") {
      spec.side = FaceSide::left;
    } else if (side == "right") {
      spec.side = FaceSide::right;
    } else if (side == "centre") {
      spec.side = FaceSide::centre;
    } else {
      fail(source, "marker '" + spec.id + "': side must be \"left\", \"right\" or \"centre\"");
    }
    const QJsonArray neutral = m.value("neutral").toArray();
    if (neutral.size() != 2 || !neutral[0].isDouble() || !neutral[1].isDouble()) {
      fail(source, "marker '" + spec.id + "': \"neutral\" must be [x, y] in face units");
    }
    spec.neutral_x = neutral[0].toDouble();
    spec.neutral_y = neutral[1].toDouble();
    layout.markers.push_back(std::move(spec));
  }
  throwIfInvalid(layout.validate(), source);
  return layout;
}

MarkerLayout loadMarkerLayout(const std::filesystem::path& path) {
  QFile file(QString::fromStdString(path.string()));
  if (!file.exists()) throw InputError(path.string() + ": no such layout file; check the path");
  if (!file.open(QIODevice::ReadOnly)) throw InputError(path.string() + ": cannot be read");
  return parseMarkerLayout(file.readAll().toStdString(), path.string());
}

std::string markerLayoutToJson(const MarkerLayout& layout) {
  QJsonObject root;
  root["format"] = kFormat;
  root["version"] = kVersion;
  root["name"] = QString::fromStdString(layout.name);
  root["description"] = QString::fromStdString(layout.description);
  QJsonArray controls;
  for (const auto& c : layout.control_markers) controls.append(QString::fromStdString(c));
  root["control_markers"] = controls;
  QJsonArray markers;
  for (const auto& m : layout.markers) {
    QJsonObject o;
    o["id"] = QString::fromStdString(m.id);
    o["label"] = QString::fromStdString(m.label);
    o["region"] = QString::fromUtf8(toString(m.region).data());
    o["side"] = QString::fromUtf8(toString(m.side).data());
    o["neutral"] = QJsonArray{m.neutral_x, m.neutral_y};
    markers.append(o);
  }
  root["markers"] = markers;
  return QJsonDocument(root).toJson(QJsonDocument::Indented).toStdString();
}

MarkerLayout defaultMarkerLayout() { return loadMarkerLayout(assetPath("layouts/thesis-12.json")); }

}  // namespace ilme::markers
