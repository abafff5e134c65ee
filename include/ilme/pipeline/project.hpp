// The project file (JSON `ilme-project` version 1, docs/formats.md "Project file"): everything
// `ilme process` needs to turn one shoot's footage into animation takes with no user action.
// Relative paths in the file are relative to the file's folder; loadProject makes them absolute.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ilme/markers/tracker.hpp"
#include "ilme/model/status.hpp"
#include "ilme/pipeline/cut_list.hpp"
#include "ilme/sensors/head.hpp"
#include "ilme/sensors/readers.hpp"

namespace ilme::pipeline {

// The project file's words for its choices are spelled here and in sensors/ (SensorFormat,
// HeadMode) only: every reader, writer and menu goes through these.
enum class SyncMode { automatic, offset };  // "auto" (taps, falling back to the offset), "offset"
enum class Smoothing { one_euro, moving_average, none };  // "one-euro", "moving-average", "none"
std::string_view toString(SyncMode mode);
std::string_view toString(Smoothing smoothing);
// The inverses; nullopt for any other word.
std::optional<SyncMode> syncModeFromString(std::string_view text);
std::optional<Smoothing> smoothingFromString(std::string_view text);
// A head mode as the project spells it: "auto" for nullopt (imu9 with a magnetometer, imu6 with a
// gyroscope, else tilt), else sensors::toString.
std::string_view headModeName(const std::optional<sensors::HeadMode>& mode);

struct ProjectSources {
  std::filesystem::path video;                 // the helmet phone's video (its audio is used)
  std::vector<std::filesystem::path> sensors;  // sensor logs; empty = no head motion
  sensors::SensorFormat sensor_format = sensors::SensorFormat::automatic;  // `ilme head --help`
  // A Sensor Logger export's phone; automatic = Metadata.csv, else told by the files.
  sensors::PhonePlatform sensor_platform = sensors::PhonePlatform::automatic;
  std::optional<std::filesystem::path> audio;  // another audio file instead of the video's own
  // The animator's fixes to the tracks (markers/corrections.hpp, docs/formats.md); none = as
  // tracked. The studio writes it beside the project.
  std::optional<std::filesystem::path> corrections;
};

struct HeadSettings {
  std::optional<sensors::HeadMode> mode;  // nullopt = auto (imu9 when a magnetometer is logged;
                                          // phone with only the phone's attitude)
  SyncMode sync = SyncMode::automatic;    // taps, falling back to offset_ms; or the offset only
  std::int64_t offset_ms = 500;  // sensor log start minus video start; thesis phone: ~500 ms
  std::string mounting;          // empty = the default mounting (docs/head.md)
  double gyro_delay_ms = 0.0;    // the gyroscope lags the other sensors by this much (docs/head.md)
};

struct MarkerFilterSettings {
  Smoothing smoothing = Smoothing::one_euro;  // bench/smoothing_bench compares them
  int moving_average_window = 2;              // samples each side (thesis: 2)
  // One Euro settings for marker tracks in pixels. Measured end to end (tests/pipeline/
  // process_e2e_test.cpp, synthetic speech at 640x360): the filter's generic defaults (0.5 Hz,
  // 0.1) keep the slowest-moving channel (upper lip, vertical) at 0.93 correlation with the truth,
  // the thesis's moving average (2) at 0.94; 3 Hz and 0.5 keep every channel above 0.99.
  double one_euro_min_cutoff_hz = 3.0;  // Hz; lower = less jitter at rest, more speech lost
  double one_euro_beta = 0.5;           // per px/s; higher = less lag in fast motion
};

// A further clip of the shoot (one line recorded as its own video): its own video, sensor logs and
// takes, processed with the project's calibration, rig and settings.
// Tracker settings by name (markers::TrackerOptions::set; docs/tracking.md "Tuning"), e.g.
// {"max_area_ratio": 4}; empty = the defaults.
using TrackingSettings = std::map<std::string, double>;
// Applies each named setting to `options` and checks the result: an unknown name or a value out
// of range is an invalid Status naming it.
Status applyTrackingSettings(const TrackingSettings& settings, markers::TrackerOptions& options);

struct ProjectClip {
  std::string name;  // its output subfolder and animation file; unique; default: the video's stem
  ProjectSources sources;
  std::optional<std::filesystem::path> cut_list_file;  // CSV or EDL, or else:
  CutList inline_cuts;  // takes written in the project file; neither: one take "full"
};

struct Project {
  std::filesystem::path file;  // where it was loaded from (empty for a new project)
  std::string name;
  ProjectSources sources;
  std::filesystem::path calibration;  // calibration.json (`ilme calibrate`)
  std::filesystem::path rig;          // rig profile; empty = the default rig in assets/
  // The animator's character (.glb, .gltf, .vrm, .fbx, .dae; character/import.hpp) the studio
  // previews and exports the takes onto, or "default" (the default head with its ARKit morphs);
  // empty = the default head. Not read by `ilme process`.
  std::filesystem::path character;
  std::optional<std::filesystem::path> cut_list_file;  // CSV or EDL, or else:
  CutList inline_cuts;                                 // takes written in the project file itself
  HeadSettings head;
  MarkerFilterSettings filters;
  TrackingSettings tracking;
  std::filesystem::path output_dir;  // where `ilme process` writes; empty = beside the file
  std::vector<ProjectClip> clips;    // the shoot's further clips (`clips` in the file)
};

// Reads and checks a project; throws InputError naming the file and the field. A project file is
// untrusted (it may come with someone else's footage): its paths are resolved against its folder,
// a path with a NUL or another control character is refused, and `output` must be inside the
// project's folder (ilme process -o writes anywhere the user chooses).
Project loadProject(const std::filesystem::path& path);
// The same from the project file's text in memory; `path` names it in messages and its folder is
// the one the project's paths are resolved against.
Project parseProject(const std::string& text, const std::filesystem::path& path);

// True when `path` is `folder` itself or inside it, comparing the absolute paths with symbolic
// links of their existing parts resolved (a link inside the folder to elsewhere is outside).
bool isInsideFolder(const std::filesystem::path& path, const std::filesystem::path& folder);
// Files Ilme writes for a project (the studio's calibration, tracks and rig) stay inside the
// project's folder. Throws InputError naming `what`, the path and the folder otherwise; a project
// not saved yet (no file) writes anywhere.
void requireInsideProjectFolder(const Project& project, const std::filesystem::path& path,
                                const std::string& what);
// The project's takes: the cut list file (EDL timecodes at `video_fps`) or the inline takes; with
// neither, one take "full" spanning the whole video.
CutList resolveCuts(const Project& project, double video_fps, std::int64_t video_duration_ms);
// The same for one of the project's further clips (`source` names the file in messages).
CutList resolveCuts(const ProjectClip& clip, const std::string& source, double video_fps,
                    std::int64_t video_duration_ms);
// Writes atomically; paths are stored relative to the file's folder where they lie beneath it.
void saveProject(const Project& project, const std::filesystem::path& path);

}  // namespace ilme::pipeline
