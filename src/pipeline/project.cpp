#include "ilme/pipeline/project.hpp"

#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <cmath>
#include <set>

#include "ilme/model/atomic_file.hpp"

namespace ilme::pipeline {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "ilme-project";
constexpr int kVersion = 1;

// The project file's words, in the order of the enums' values.
const std::vector<std::string_view> kSyncNames = {"auto", "offset"};
const std::vector<std::string_view> kSmoothingNames = {"one-euro", "moving-average", "none"};
constexpr sensors::HeadMode kHeadModes[] = {sensors::HeadMode::tilt, sensors::HeadMode::imu6,
                                            sensors::HeadMode::imu9, sensors::HeadMode::phone};
constexpr sensors::PhonePlatform kPlatforms[] = {sensors::PhonePlatform::automatic,
                                                 sensors::PhonePlatform::android,
                                                 sensors::PhonePlatform::ios};
constexpr sensors::SensorFormat kSensorFormats[] = {
    sensors::SensorFormat::automatic, sensors::SensorFormat::generic_csv,
    sensors::SensorFormat::sensor_logger, sensors::SensorFormat::phyphox,
    sensors::SensorFormat::gpmf};

// "auto", then the sensors layer's names.
std::vector<std::string_view> headModeNames() {
  std::vector<std::string_view> names = {headModeName(std::nullopt)};
  for (sensors::HeadMode mode : kHeadModes) names.push_back(sensors::toString(mode));
  return names;
}

std::vector<std::string_view> platformNames() {
  std::vector<std::string_view> names;
  for (sensors::PhonePlatform platform : kPlatforms) names.push_back(sensors::toString(platform));
  return names;
}

std::vector<std::string_view> sensorFormatNames() {
  std::vector<std::string_view> names;
  for (sensors::SensorFormat format : kSensorFormats) names.push_back(sensors::toString(format));
  return names;
}

QString qstring(std::string_view text) {
  return QString::fromUtf8(text.data(), static_cast<qsizetype>(text.size()));
}

class Reader {
 public:
  Reader(const fs::path& file, QJsonObject root) : file_(file), root_(std::move(root)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& message) const {
    throw InputError(file_.string() + ": \"" + field + "\" " + message);
  }
  // A path of the file, relative to its folder (or absolute).
  fs::path resolve(const QString& text, const std::string& field) const {
    const std::string path = text.toStdString();
    for (const char c : path) {
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
        fail(field, "holds a NUL or another control character; give a plain file path");
      }
    }
    const fs::path p(path);
    return p.is_absolute() ? p.lexically_normal() : (file_.parent_path() / p).lexically_normal();
  }
  fs::path requiredPath(const QJsonObject& o, const char* key, const std::string& field) const {
    const QJsonValue v = o.value(key);
    if (!v.isString() || v.toString().isEmpty()) fail(field, "must be a file path");
    return resolve(v.toString(), field);
  }
  std::optional<fs::path> optionalPath(const QJsonObject& o, const char* key,
                                       const std::string& field) const {
    const QJsonValue v = o.value(key);
    if (v.isUndefined() || v.isNull()) return std::nullopt;
    if (!v.isString() || v.toString().isEmpty()) fail(field, "must be a file path");
    return resolve(v.toString(), field);
  }
  // The index in `names` of the word a field holds (`fallback` when it is absent).
  std::size_t choice(const QJsonObject& o, const char* key, const std::string& field,
                     const std::vector<std::string_view>& names, std::size_t fallback) const {
    const QJsonValue v = o.value(key);
    if (v.isUndefined()) return fallback;
    const std::string value = v.toString().toStdString();
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == value) return i;
    }
    std::string list;
    for (const auto& a : names) list += (list.empty() ? "" : ", ") + std::string(a);
    fail(field, "is '" + value + "'; use one of " + list);
  }
  double number(const QJsonObject& o, const char* key, const std::string& field,
                double fallback) const {
    const QJsonValue v = o.value(key);
    if (v.isUndefined()) return fallback;
    if (!v.isDouble() || !std::isfinite(v.toDouble())) fail(field, "must be a number");
    return v.toDouble();
  }
  const QJsonObject& root() const { return root_; }
  const fs::path& file() const { return file_; }

 private:
  fs::path file_;
  QJsonObject root_;
};

QString relativeTo(const fs::path& path, const fs::path& folder) {
  const fs::path rel = path.lexically_relative(folder);
  const bool beneath = !rel.empty() && *rel.begin() != "..";
  return QString::fromStdString((beneath ? rel : path).generic_string());
}

// `video`, `sensors`, `sensor_format`, `sensor_platform` and `audio` of `o`; `prefix` names the
// fields in messages.
ProjectSources readSources(const Reader& r, const QJsonObject& o, const std::string& prefix) {
  ProjectSources sources;
  sources.video = r.requiredPath(o, "video", prefix + "video");
  const QJsonValue sensors = o.value("sensors");
  if (!sensors.isUndefined() && !sensors.isArray()) {
    r.fail(prefix + "sensors", "must be a list of file paths");
  }
  for (const auto& v : sensors.toArray()) {
    if (!v.isString()) r.fail(prefix + "sensors", "must be a list of file paths");
    sources.sensors.push_back(r.resolve(v.toString(), prefix + "sensors"));
  }
  sources.sensor_format = kSensorFormats[r.choice(o, "sensor_format", prefix + "sensor_format",
                                                  sensorFormatNames(), 0)];
  sources.sensor_platform =
      kPlatforms[r.choice(o, "sensor_platform", prefix + "sensor_platform", platformNames(), 0)];
  sources.audio = r.optionalPath(o, "audio", prefix + "audio");
  sources.corrections = r.optionalPath(o, "corrections", prefix + "corrections");
  return sources;
}

// `cut_list` or `takes` of `o`.
void readCuts(const Reader& r, const QJsonObject& o, const std::string& prefix,
              std::optional<fs::path>& cut_list_file, CutList& inline_cuts) {
  cut_list_file = r.optionalPath(o, "cut_list", prefix + "cut_list");
  const QJsonValue takes = o.value("takes");
  if (takes.isUndefined()) return;
  if (cut_list_file) r.fail(prefix + "takes", "and \"cut_list\" are both given; keep one");
  for (const auto& v : takes.toArray()) {
    const QJsonObject t = v.toObject();
    Take take;
    take.name = t.value("name").toString().toStdString();
    const double start = r.number(t, "start", prefix + "takes[].start", NAN);
    const double end = r.number(t, "end", prefix + "takes[].end", NAN);
    if (!std::isfinite(start) || !std::isfinite(end)) {
      r.fail(prefix + "takes", "entries need \"name\", \"start\" and \"end\" (seconds)");
    }
    take.start_ms = std::llround(start * 1000.0);
    take.end_ms = std::llround(end * 1000.0);
    inline_cuts.takes.push_back(take);
  }
  inline_cuts.validate(r.file().string());
}

QJsonObject sourcesJson(const ProjectSources& sources, const fs::path& folder) {
  QJsonObject o;
  o["video"] = relativeTo(sources.video, folder);
  QJsonArray sensors;
  for (const auto& s : sources.sensors) sensors.append(relativeTo(s, folder));
  o["sensors"] = sensors;
  o["sensor_format"] = qstring(sensors::toString(sources.sensor_format));
  o["sensor_platform"] = qstring(sensors::toString(sources.sensor_platform));
  if (sources.audio) o["audio"] = relativeTo(*sources.audio, folder);
  if (sources.corrections) o["corrections"] = relativeTo(*sources.corrections, folder);
  return o;
}

void writeCuts(QJsonObject& o, const std::optional<fs::path>& cut_list_file,
               const CutList& inline_cuts, const fs::path& folder) {
  if (cut_list_file) {
    o["cut_list"] = relativeTo(*cut_list_file, folder);
  } else if (!inline_cuts.takes.empty()) {
    QJsonArray takes;
    for (const Take& t : inline_cuts.takes) {
      takes.append(QJsonObject{{"name", QString::fromStdString(t.name)},
                               {"start", static_cast<double>(t.start_ms) / 1000.0},
                               {"end", static_cast<double>(t.end_ms) / 1000.0}});
    }
    o["takes"] = takes;
  }
}

CutList resolveCutsFrom(const std::optional<fs::path>& cut_list_file, const CutList& inline_cuts,
                        const std::string& source, double video_fps,
                        std::int64_t video_duration_ms) {
  CutList cuts;
  std::string where = source;
  if (cut_list_file) {
    cuts = readCutList(*cut_list_file, video_fps);
    where = cut_list_file->string();
  } else if (!inline_cuts.takes.empty()) {
    cuts = inline_cuts;
  } else {
    cuts.takes.push_back(Take{"full", 0, video_duration_ms});
  }
  cuts.checkWithin(video_duration_ms, where);
  return cuts;
}

}  // namespace

std::string_view toString(SyncMode mode) { return kSyncNames[static_cast<std::size_t>(mode)]; }

std::string_view toString(Smoothing smoothing) {
  return kSmoothingNames[static_cast<std::size_t>(smoothing)];
}

std::optional<SyncMode> syncModeFromString(std::string_view text) {
  for (std::size_t i = 0; i < kSyncNames.size(); ++i) {
    if (kSyncNames[i] == text) return static_cast<SyncMode>(i);
  }
  return std::nullopt;
}

std::optional<Smoothing> smoothingFromString(std::string_view text) {
  for (std::size_t i = 0; i < kSmoothingNames.size(); ++i) {
    if (kSmoothingNames[i] == text) return static_cast<Smoothing>(i);
  }
  return std::nullopt;
}

std::string_view headModeName(const std::optional<sensors::HeadMode>& mode) {
  return mode ? sensors::toString(*mode) : std::string_view("auto");
}

namespace {

Project parseProjectJson(const QByteArray& text, const fs::path& path);

}  // namespace

Project loadProject(const fs::path& path) {
  QFile file(QString::fromStdString(path.string()));
  if (!file.exists()) throw InputError(path.string() + ": no such project file; check the path");
  if (!file.open(QIODevice::ReadOnly)) throw InputError(path.string() + ": cannot be read");
  return parseProjectJson(file.readAll(), path);
}

Project parseProject(const std::string& text, const fs::path& path) {
  return parseProjectJson(QByteArray(text.data(), static_cast<qsizetype>(text.size())), path);
}

namespace {

Project parseProjectJson(const QByteArray& text, const fs::path& path) {
  QJsonParseError error;
  const QJsonDocument doc = QJsonDocument::fromJson(text, &error);
  if (doc.isNull() || !doc.isObject()) {
    throw InputError(path.string() + ": not valid JSON (" + error.errorString().toStdString() +
                     " at byte " + std::to_string(error.offset) + ")");
  }
  const fs::path absolute = fs::absolute(path).lexically_normal();
  const Reader r(absolute, doc.object());
  const QJsonObject& root = r.root();
  if (root.value("format").toString() != kFormat) {
    throw InputError(path.string() + ": not an Ilme project (\"format\" must be \"" + kFormat +
                     "\")");
  }
  if (root.value("version").toInt() != kVersion) {
    throw InputError(path.string() + ": project version " +
                     std::to_string(root.value("version").toInt()) +
                     " is not supported; this Ilme reads version " + std::to_string(kVersion));
  }

  Project project;
  project.file = absolute;
  project.name =
      root.value("name").toString(QString::fromStdString(path.stem().string())).toStdString();

  project.sources = readSources(r, root.value("sources").toObject(), "sources.");
  project.calibration = r.requiredPath(root, "calibration", "calibration");
  if (auto rig = r.optionalPath(root, "rig", "rig")) project.rig = *rig;
  if (root.value("character").toString() == "default") {
    project.character = "default";
  } else if (auto character = r.optionalPath(root, "character", "character")) {
    project.character = *character;
  }
  readCuts(r, root, "", project.cut_list_file, project.inline_cuts);
  const QJsonValue clips = root.value("clips");
  if (!clips.isUndefined() && !clips.isArray()) r.fail("clips", "must be a list of clips");
  std::set<std::string> names;
  for (qsizetype i = 0; i < clips.toArray().size(); ++i) {
    const std::string field = "clips[" + std::to_string(i) + "].";
    const QJsonValue v = clips.toArray().at(i);
    if (!v.isObject()) r.fail(field.substr(0, field.size() - 1), "must be an object");
    const QJsonObject o = v.toObject();
    ProjectClip clip;
    clip.sources = readSources(r, o, field);
    clip.name = o.value("name")
                    .toString(QString::fromStdString(clip.sources.video.stem().string()))
                    .toStdString();
    if (clip.name.empty()) r.fail(field + "name", "must not be empty");
    if (!names.insert(clip.name).second) {
      r.fail(field + "name", "'" + clip.name + "' is used by another clip; name each clip once");
    }
    readCuts(r, o, field, clip.cut_list_file, clip.inline_cuts);
    project.clips.push_back(std::move(clip));
  }

  const QJsonObject head = root.value("head").toObject();
  if (const std::size_t mode = r.choice(head, "mode", "head.mode", headModeNames(), 0); mode > 0) {
    project.head.mode = kHeadModes[mode - 1];  // 0 is auto
  }
  project.head.sync = static_cast<SyncMode>(r.choice(head, "sync", "head.sync", kSyncNames, 0));
  project.head.offset_ms = std::llround(r.number(head, "offset_ms", "head.offset_ms", 500));
  project.head.mounting = head.value("mounting").toString().toStdString();
  project.head.gyro_delay_ms = r.number(head, "gyro_delay_ms", "head.gyro_delay_ms", 0.0);
  if (std::abs(project.head.gyro_delay_ms) > 100.0) {
    r.fail("head.gyro_delay_ms",
           "must be within +-100 ms (a gyroscope's filter delay is a few ms)");
  }

  const QJsonObject filters = root.value("filters").toObject();
  project.filters.smoothing =
      static_cast<Smoothing>(r.choice(filters, "smoothing", "filters.smoothing", kSmoothingNames,
                                      static_cast<std::size_t>(Smoothing::one_euro)));
  const double window =
      r.number(filters, "moving_average_window", "filters.moving_average_window", 2);
  if (window < 0 || window != std::floor(window)) {
    r.fail("filters.moving_average_window", "must be a whole number of samples, 0 or more");
  }
  project.filters.moving_average_window = static_cast<int>(window);
  project.filters.one_euro_min_cutoff_hz =
      r.number(filters, "one_euro_min_cutoff_hz", "filters.one_euro_min_cutoff_hz",
               project.filters.one_euro_min_cutoff_hz);
  project.filters.one_euro_beta =
      r.number(filters, "one_euro_beta", "filters.one_euro_beta", project.filters.one_euro_beta);
  if (project.filters.one_euro_min_cutoff_hz <= 0) {
    r.fail("filters.one_euro_min_cutoff_hz", "must be above 0 Hz");
  }

  const QJsonValue tracking = root.value("tracking");
  if (!tracking.isUndefined() && !tracking.isObject()) {
    r.fail("tracking", "must be an object of tracker settings, e.g. {\"max_area_ratio\": 4}");
  }
  const QJsonObject settings = tracking.toObject();
  for (auto it = settings.begin(); it != settings.end(); ++it) {
    const std::string name = it.key().toStdString();
    project.tracking[name] =
        r.number(settings, it.key().toUtf8().constData(), "tracking." + name, NAN);
  }
  markers::TrackerOptions check;
  if (Status status = applyTrackingSettings(project.tracking, check); !status) {
    r.fail("tracking", status.message());
  }

  if (auto out = r.optionalPath(root, "output", "output")) {
    if (!isInsideFolder(*out, absolute.parent_path())) {
      r.fail("output", "is '" + out->string() + "', outside the project's folder " +
                           absolute.parent_path().string() +
                           "; a project writes its results only inside its folder: give a "
                           "relative folder such as \"out\", or pass -o to ilme process");
    }
    project.output_dir = *out;
  }
  return project;
}

}  // namespace

bool isInsideFolder(const fs::path& path, const fs::path& folder) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::absolute(path), ec);
  if (ec) return false;
  const fs::path f = fs::weakly_canonical(fs::absolute(folder), ec);
  if (ec) return false;
  const fs::path rel = p.lexically_relative(f);
  return !rel.empty() && *rel.begin() != ".." && !rel.is_absolute();
}

void requireInsideProjectFolder(const Project& project, const fs::path& path,
                                const std::string& what) {
  if (project.file.empty()) return;
  const fs::path folder = project.file.parent_path();
  if (isInsideFolder(path, folder)) return;
  throw InputError(project.file.string() + ": the " + what + " '" + path.string() +
                   "' is outside the project's folder " + folder.string() +
                   "; Ilme writes a project's files only inside its folder: save the project "
                   "(File > Save As) into a folder of your own, or copy the " +
                   what + " beside it");
}

Status applyTrackingSettings(const TrackingSettings& settings, markers::TrackerOptions& options) {
  for (const auto& [name, value] : settings) {
    if (Status status = options.set(name, value); !status) return status;
  }
  return options.validate();
}

CutList resolveCuts(const Project& project, double video_fps, std::int64_t video_duration_ms) {
  return resolveCutsFrom(project.cut_list_file, project.inline_cuts, project.file.string(),
                         video_fps, video_duration_ms);
}

CutList resolveCuts(const ProjectClip& clip, const std::string& source, double video_fps,
                    std::int64_t video_duration_ms) {
  return resolveCutsFrom(clip.cut_list_file, clip.inline_cuts, source, video_fps,
                         video_duration_ms);
}

void saveProject(const Project& project, const fs::path& path) {
  const fs::path folder = fs::absolute(path).parent_path();
  QJsonObject root;
  root["format"] = kFormat;
  root["version"] = kVersion;
  root["name"] = QString::fromStdString(project.name);
  root["sources"] = sourcesJson(project.sources, folder);
  root["calibration"] = relativeTo(project.calibration, folder);
  if (!project.rig.empty()) root["rig"] = relativeTo(project.rig, folder);
  if (project.character == "default") {
    root["character"] = "default";
  } else if (!project.character.empty()) {
    root["character"] = relativeTo(project.character, folder);
  }
  writeCuts(root, project.cut_list_file, project.inline_cuts, folder);
  if (!project.clips.empty()) {
    QJsonArray clips;
    for (const ProjectClip& clip : project.clips) {
      QJsonObject o = sourcesJson(clip.sources, folder);
      o["name"] = QString::fromStdString(clip.name);
      writeCuts(o, clip.cut_list_file, clip.inline_cuts, folder);
      clips.append(o);
    }
    root["clips"] = clips;
  }
  root["head"] = QJsonObject{{"mode", qstring(headModeName(project.head.mode))},
                             {"sync", qstring(toString(project.head.sync))},
                             {"offset_ms", static_cast<double>(project.head.offset_ms)},
                             {"mounting", QString::fromStdString(project.head.mounting)},
                             {"gyro_delay_ms", project.head.gyro_delay_ms}};
  root["filters"] = QJsonObject{{"smoothing", qstring(toString(project.filters.smoothing))},
                                {"moving_average_window", project.filters.moving_average_window},
                                {"one_euro_min_cutoff_hz", project.filters.one_euro_min_cutoff_hz},
                                {"one_euro_beta", project.filters.one_euro_beta}};
  if (!project.tracking.empty()) {
    QJsonObject tracking;
    for (const auto& [name, value] : project.tracking)
      tracking[QString::fromStdString(name)] = value;
    root["tracking"] = tracking;
  }
  if (!project.output_dir.empty()) root["output"] = relativeTo(project.output_dir, folder);
  const QByteArray bytes = QJsonDocument(root).toJson(QJsonDocument::Indented);
  writeFileAtomically(path, [&](std::ostream& out) { out.write(bytes.data(), bytes.size()); });
}

}  // namespace ilme::pipeline
