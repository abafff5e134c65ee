#include "ilme/rig/rig_profile.hpp"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QString>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "ilme/model/atomic_file.hpp"
#include "ilme/rig/bindings.hpp"

namespace ilme::rig {
namespace {

constexpr const char* kFormat = "ilme-rig-profile";
constexpr int kVersion = 2;  // 2 added `targets`; version 1 files still load
constexpr const char* kAxisNames[3] = {"X", "Y", "Z"};
constexpr const char* kLimitKeys[3] = {"x", "y", "z"};

bool endsWithAxis(const std::string& text, const char* tail) {
  return text.compare(text.size() - 2, 2, tail) == 0;
}

std::string axisText(const AxisTarget& target) {
  return std::string(target.sign < 0 ? "-" : "+") + kAxisNames[target.axis];
}

std::string number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// Reads fields of one JSON object with errors naming the source, the bone and the field.
class Fields {
 public:
  Fields(const QJsonObject& object, std::string where)
      : object_(object), where_(std::move(where)) {}
  [[noreturn]] void fail(const std::string& field, const std::string& message) const {
    throw InputError(where_ + ": '" + field + "' " + message);
  }
  bool has(const char* field) const { return object_.contains(field); }
  std::string text(const char* field, bool required, const std::string& fallback = {}) const {
    if (!has(field)) {
      if (required) fail(field, "is missing");
      return fallback;
    }
    const QJsonValue v = object_.value(field);
    if (!v.isString()) fail(field, "must be a string");
    return v.toString().toStdString();
  }
  double real(const QJsonValue& v, const std::string& field) const {
    if (!v.isDouble() || !std::isfinite(v.toDouble())) fail(field, "must be a finite number");
    return v.toDouble();
  }
  double real(const char* field, double fallback) const {
    return has(field) ? real(object_.value(field), field) : fallback;
  }
  std::vector<double> reals(const QJsonValue& v, const std::string& field, int count) const {
    if (!v.isArray() || v.toArray().size() != count) {
      fail(field, "must be an array of " + std::to_string(count) + " numbers");
    }
    std::vector<double> out;
    for (const auto& item : v.toArray()) out.push_back(real(item, field));
    return out;
  }
  QJsonObject object(const char* field) const {
    if (!has(field)) return {};
    if (!object_.value(field).isObject()) fail(field, "must be an object");
    return object_.value(field).toObject();
  }
  const std::string& where() const { return where_; }

 private:
  QJsonObject object_;
  std::string where_;
};

AxisTarget parseAxis(const Fields& f, const QJsonValue& value, const std::string& field) {
  const std::string text = value.isString() ? value.toString().toStdString() : std::string();
  if (text.size() == 2 && (text[0] == '+' || text[0] == '-')) {
    for (int axis = 0; axis < 3; ++axis) {
      if (text[1] == kAxisNames[axis][0] || text[1] == kLimitKeys[axis][0]) {
        return {axis, text[0] == '-' ? -1.0 : 1.0};
      }
    }
  }
  f.fail(field, "must be one of \"+X\", \"-X\", \"+Y\", \"-Y\", \"+Z\", \"-Z\"");
}

RigBone parseBone(const QJsonObject& object, const std::string& source, int index) {
  std::string where = source + ": bone " + std::to_string(index);
  if (object.value("bone").isString()) {
    where = source + ": bone '" + object.value("bone").toString().toStdString() + "'";
  }
  const Fields f(object, where);
  RigBone bone;
  bone.bone = f.text("bone", true);
  bone.source = f.text("source", true);
  const std::string mode = f.text("mode", true);
  if (mode == "rotate") {
    bone.mode = BoneMode::rotate;
  } else if (mode == "translate") {
    bone.mode = BoneMode::translate;
  } else {
    f.fail("mode", "is \"" + mode + "\"; use \"rotate\" or \"translate\"");
  }
  const QJsonObject axes = f.object("axes");
  if (axes.contains("x")) bone.stick_x = parseAxis(f, axes.value("x"), "axes.x");
  if (axes.contains("y")) bone.stick_y = parseAxis(f, axes.value("y"), "axes.y");
  if (f.has("scale")) {
    if (bone.isHead()) f.fail("scale", "is for marker sources; a head bone takes 'gain'");
    const auto s = f.reals(object.value("scale"), "scale", 2);
    bone.scale = {s[0], s[1]};
  }
  bone.head_gain = f.real("gain", 1.0);
  if (f.has("gain") && !bone.isHead()) f.fail("gain", "is for the head source; use 'scale'");
  const QJsonObject limits = f.object("limits");
  for (auto it = limits.begin(); it != limits.end(); ++it) {
    const std::string key = it.key().toStdString();
    const auto found = std::find(std::begin(kLimitKeys), std::end(kLimitKeys), key);
    if (found == std::end(kLimitKeys)) {
      f.fail("limits." + key, "is not a bone axis; use \"x\", \"y\" or \"z\"");
    }
    const auto r = f.reals(it.value(), "limits." + key, 2);
    bone.limits[found - std::begin(kLimitKeys)] = Range{r[0], r[1]};
  }
  bone.parent = f.text("parent", false);
  if (f.has("offset_from_parent_m")) {
    const auto o = f.reals(object.value("offset_from_parent_m"), "offset_from_parent_m", 3);
    bone.offset_from_parent_m = {o[0], o[1], o[2]};
  }
  return bone;
}

CharacterTarget parseTarget(const QJsonObject& object, const std::string& source, int index) {
  std::string where = source + ": target " + std::to_string(index);
  for (const char* key : {"bone", "morph"}) {
    if (object.value(key).isString()) {
      where = source + ": target " + key + " '" + object.value(key).toString().toStdString() + "'";
    }
  }
  const Fields f(object, where);
  CharacterTarget t;
  if (f.has("bone") == f.has("morph")) {
    f.fail("bone", "or 'morph' must be given (exactly one): the character's bone or morph target");
  }
  t.kind = f.has("bone") ? TargetKind::bone : TargetKind::morph;
  t.target = f.text(t.kind == TargetKind::bone ? "bone" : "morph", true);
  t.gain = f.real("gain", 1.0);
  if (t.kind == TargetKind::bone) {
    t.from = f.text("from", true);
    for (const char* field : {"source", "dead_zone", "clamp"}) {
      if (f.has(field))
        f.fail(field, "is for morph targets; a bone target takes 'from' and 'gain'");
    }
    return t;
  }
  if (f.has("from")) f.fail("from", "is for bone targets; a morph target takes 'source'");
  const QJsonValue src = object.value("source");
  if (src.isString()) {
    std::string text = src.toString().toStdString();
    double weight = 1.0;
    if (!text.empty() && (text[0] == '-' || text[0] == '+')) {
      weight = text[0] == '-' ? -1.0 : 1.0;
      text = text.substr(1);
    }
    t.terms.push_back({text, weight});
  } else if (src.isArray()) {
    for (const auto& item : src.toArray()) {
      if (!item.isObject())
        f.fail("source", "must hold objects {\"source\": ..., \"weight\": ...}");
      const Fields term(item.toObject(), where + ": source term");
      std::string text = term.text("source", true);
      double weight = term.real("weight", 1.0);
      if (!text.empty() && (text[0] == '-' || text[0] == '+')) {
        if (text[0] == '-') weight = -weight;
        text = text.substr(1);
      }
      t.terms.push_back({text, weight});
    }
  } else {
    f.fail("source",
           "must be a string (\"arkit:JawOpen\", \"chin.y\", \"-chin.y\") or an array of "
           "{\"source\", \"weight\"} terms");
  }
  t.dead_zone = f.real("dead_zone", 0.0);
  if (f.has("clamp")) {
    const auto c = f.reals(object.value("clamp"), "clamp", 2);
    t.clamp = {c[0], c[1]};
  }
  return t;
}

int lineOf(const std::string& text, int offset) {
  const auto end = text.begin() + std::clamp(offset, 0, static_cast<int>(text.size()));
  return 1 + static_cast<int>(std::count(text.begin(), end, '\n'));
}

QJsonArray pair(double a, double b) { return QJsonArray{a, b}; }

}  // namespace

Status RigProfile::validate() const {
  std::set<std::string> names;
  for (const auto& b : bones) {
    const std::string where = "bone '" + b.bone + "'";
    if (b.bone.empty()) return Status::invalid("a bone has no name; give every bone its name");
    if (!names.insert(b.bone).second) {
      return Status::invalid(where + " appears twice; map each bone once");
    }
    if (b.source.empty()) return Status::invalid(where + " has no source; name a marker or head");
    if (b.isHead() && b.mode != BoneMode::rotate) {
      return Status::invalid(where + ": the head source can only rotate a bone; use mode rotate");
    }
    if (!b.isHead() && b.stick_x.axis == b.stick_y.axis) {
      return Status::invalid(where + ": axes x and y both go to " + kAxisNames[b.stick_x.axis] +
                             "; send them to two different bone axes");
    }
    if (!std::isfinite(b.scale.x) || !std::isfinite(b.scale.y) || !std::isfinite(b.head_gain)) {
      return Status::invalid(where + ": scale and gain must be finite numbers");
    }
    for (int axis = 0; axis < 3; ++axis) {
      if (b.limits[axis] && !(b.limits[axis]->min <= b.limits[axis]->max)) {
        return Status::invalid(where + ": limits." + kLimitKeys[axis] + " has min " +
                               number(b.limits[axis]->min) + " above max " +
                               number(b.limits[axis]->max));
      }
    }
  }
  std::set<std::string> target_names;
  for (const CharacterTarget& t : targets) {
    const bool bone = t.kind == TargetKind::bone;
    const std::string where =
        std::string(bone ? "target bone '" : "target morph '") + t.target + "'";
    if (t.target.empty())
      return Status::invalid("a target has no name; name the character's bone or morph");
    if (!target_names.insert((bone ? "b:" : "m:") + t.target).second) {
      return Status::invalid(where + " appears twice; bind each target once");
    }
    if (!std::isfinite(t.gain) || !std::isfinite(t.dead_zone) || t.dead_zone < 0.0) {
      return Status::invalid(where + ": gain must be finite and dead_zone a number >= 0");
    }
    if (bone) {
      if (t.from != kHeadSource && find(t.from) == nullptr) {
        return Status::invalid(where + ": 'from' is '" + t.from +
                               "', which is neither a bone of this rig nor \"head\"");
      }
      continue;
    }
    if (!(t.clamp.min <= t.clamp.max)) return Status::invalid(where + ": clamp has min above max");
    if (t.terms.empty()) return Status::invalid(where + " has no source");
    for (const SourceTerm& term : t.terms) {
      if (!std::isfinite(term.weight))
        return Status::invalid(where + ": a term's weight is not finite");
      const std::string& src = term.source;
      if (src.rfind(kArkitSource, 0) == 0) {
        const std::string name = src.substr(std::string(kArkitSource).size());
        const auto& arkit = arkitNames();
        if (std::find(arkit.begin(), arkit.end(), name) == arkit.end()) {
          return Status::invalid(where + ": source '" + src +
                                 "' is not an ARKit curve; use a Live Link name such as "
                                 "arkit:JawOpen or arkit:MouthSmileLeft");
        }
        continue;
      }
      const bool axis = src.size() > 2 && (endsWithAxis(src, ".x") || endsWithAxis(src, ".y"));
      const std::string marker = axis ? src.substr(0, src.size() - 2) : std::string();
      const bool driven = std::any_of(bones.begin(), bones.end(), [&](const RigBone& b) {
        return !b.isHead() && b.source == marker;
      });
      if (!axis || !driven) {
        return Status::invalid(where + ": source '" + src +
                               "' is neither arkit:NAME nor MARKER.x / MARKER.y of a marker one of "
                               "this rig's bones follows");
      }
    }
  }
  for (const auto& b : bones) {
    if (b.parent.empty()) continue;
    const std::string where = "bone '" + b.bone + "'";
    const RigBone* parent = find(b.parent);
    if (b.parent == b.bone) return Status::invalid(where + " names itself as its parent");
    if (!parent || parent->mode != BoneMode::rotate) {
      return Status::invalid(where + ": parent '" + b.parent +
                             "' must be a rotate bone of this rig (such as the jaw)");
    }
    if (b.mode != BoneMode::translate) {
      return Status::invalid(where + ": only translate bones take a parent");
    }
  }
  return Status::ok();
}

void RigProfile::requireMarkers(const std::vector<std::string>& markers,
                                const std::string& where) const {
  for (const auto& b : bones) {
    if (b.isHead()) continue;
    if (std::find(markers.begin(), markers.end(), b.source) != markers.end()) continue;
    std::string available;
    for (const auto& m : markers) available += (available.empty() ? "" : ", ") + m;
    throw InputError(where + ": bone '" + b.bone + "' follows marker '" + b.source +
                     "', which the marker layout" + (layout.empty() ? "" : " '" + layout + "'") +
                     " does not have (it has: " + available +
                     "); change the bone's source or use the layout the rig was made for");
  }
}

std::vector<std::string> RigProfile::missingBones(
    const std::vector<std::string>& skeleton_bones) const {
  std::vector<std::string> missing;
  for (const auto& b : bones) {
    if (std::find(skeleton_bones.begin(), skeleton_bones.end(), b.bone) == skeleton_bones.end()) {
      missing.push_back(b.bone);
    }
  }
  return missing;
}

const RigBone* RigProfile::find(const std::string& bone) const {
  for (const auto& b : bones) {
    if (b.bone == bone) return &b;
  }
  return nullptr;
}

RigBone* RigProfile::find(const std::string& bone) {
  return const_cast<RigBone*>(static_cast<const RigProfile*>(this)->find(bone));
}

RigProfile rigProfileFromJson(const std::string& text, const std::string& source) {
  QJsonParseError error;
  const QJsonDocument doc = QJsonDocument::fromJson(QByteArray::fromStdString(text), &error);
  if (error.error != QJsonParseError::NoError) {
    throw InputError(source + ":" + std::to_string(lineOf(text, error.offset)) +
                     ": not valid JSON (" + error.errorString().toStdString() +
                     "); fix the rig profile's syntax");
  }
  if (!doc.isObject()) throw InputError(source + ": a rig profile must be a JSON object");
  const QJsonObject root = doc.object();
  const Fields f(root, source);
  const std::string format = f.text("format", true);
  if (format != kFormat) {
    f.fail("format", "is \"" + format + "\", not \"" + kFormat + "\"; is this a rig profile?");
  }
  if (!root.value("version").isDouble()) f.fail("version", "is missing or not a number");
  const double version = root.value("version").toDouble();
  if (version != 1 && version != kVersion) {
    f.fail("version", "is " + number(version) + "; this Ilme reads rig profile versions 1 to " +
                          std::to_string(kVersion));
  }
  RigProfile rig;
  rig.name = f.text("name", false);
  rig.layout = f.text("layout", false);
  if (!root.value("bones").isArray()) f.fail("bones", "must be an array of bones");
  int index = 0;
  for (const auto& value : root.value("bones").toArray()) {
    if (!value.isObject()) f.fail("bones", "must hold objects, one per bone");
    rig.bones.push_back(parseBone(value.toObject(), source, index++));
  }
  if (root.contains("targets")) {
    if (version < 2) f.fail("targets", "needs rig profile version 2; set \"version\": 2");
    if (!root.value("targets").isArray()) f.fail("targets", "must be an array of targets");
    index = 0;
    for (const auto& value : root.value("targets").toArray()) {
      if (!value.isObject()) f.fail("targets", "must hold objects, one per target");
      rig.targets.push_back(parseTarget(value.toObject(), source, index++));
    }
  }
  throwIfInvalid(rig.validate(), source);
  return rig;
}

std::string rigProfileToJson(const RigProfile& rig) {
  QJsonArray bones;
  for (const auto& b : rig.bones) {
    QJsonObject o;
    o["bone"] = QString::fromStdString(b.bone);
    o["source"] = QString::fromStdString(b.source);
    o["mode"] = b.mode == BoneMode::rotate ? "rotate" : "translate";
    if (b.isHead()) {
      o["gain"] = b.head_gain;
    } else {
      o["axes"] = QJsonObject{{"x", QString::fromStdString(axisText(b.stick_x))},
                              {"y", QString::fromStdString(axisText(b.stick_y))}};
      o["scale"] = pair(b.scale.x, b.scale.y);
    }
    QJsonObject limits;
    for (int axis = 0; axis < 3; ++axis) {
      if (b.limits[axis]) limits[kLimitKeys[axis]] = pair(b.limits[axis]->min, b.limits[axis]->max);
    }
    if (!limits.isEmpty()) o["limits"] = limits;
    if (!b.parent.empty()) {
      o["parent"] = QString::fromStdString(b.parent);
      o["offset_from_parent_m"] =
          QJsonArray{b.offset_from_parent_m.x, b.offset_from_parent_m.y, b.offset_from_parent_m.z};
    }
    bones.append(o);
  }
  QJsonArray targets;
  for (const CharacterTarget& t : rig.targets) {
    if (t.automatic) continue;
    QJsonObject o;
    if (t.kind == TargetKind::bone) {
      o["bone"] = QString::fromStdString(t.target);
      o["from"] = QString::fromStdString(t.from);
      o["gain"] = t.gain;
    } else {
      o["morph"] = QString::fromStdString(t.target);
      if (t.terms.size() == 1 && t.terms[0].weight == 1.0) {
        o["source"] = QString::fromStdString(t.terms[0].source);
      } else {
        QJsonArray terms;
        for (const SourceTerm& term : t.terms) {
          terms.append(QJsonObject{{"source", QString::fromStdString(term.source)},
                                   {"weight", term.weight}});
        }
        o["source"] = terms;
      }
      o["gain"] = t.gain;
      o["dead_zone"] = t.dead_zone;
      o["clamp"] = pair(t.clamp.min, t.clamp.max);
    }
    targets.append(o);
  }
  QJsonObject root{{"format", kFormat},
                   {"version", kVersion},
                   {"name", QString::fromStdString(rig.name)},
                   {"layout", QString::fromStdString(rig.layout)},
                   {"bones", bones}};
  if (!targets.isEmpty()) root["targets"] = targets;
  return QJsonDocument(root).toJson(QJsonDocument::Indented).toStdString();
}

RigProfile readRigProfile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(path.string() +
                     ": cannot open the rig profile; check the path (the default "
                     "is assets/rigs/default.json)");
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  return rigProfileFromJson(buffer.str(), path.string());
}

void writeRigProfile(const RigProfile& rig, const std::filesystem::path& path) {
  throwIfInvalid(rig.validate(), path.string());
  const std::string text = rigProfileToJson(rig);
  writeFileAtomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace ilme::rig
