#include "ilme/studio/studio_document.hpp"

#include <algorithm>

#include "ilme/markers/calibrate_video.hpp"
#include "ilme/model/assets.hpp"
#include "ilme/model/clip_csv.hpp"
#include "ilme/pipeline/animate.hpp"
#include "ilme/pipeline/process.hpp"

namespace ilme::studio {

namespace fs = std::filesystem;

namespace {

// The folder files beside the project go to: the project's, or the video's while unsaved.
fs::path besideFolder(const pipeline::Project& project) {
  if (!project.file.empty()) return project.file.parent_path();
  return project.sources.video.parent_path();
}

bool tracksMatch(const Clip& tracks, const markers::Calibration& calibration) {
  try {
    return trackMarkers(tracks.channels()) == calibration.layout.ids();
  } catch (const std::invalid_argument&) {
    return false;
  }
}

}  // namespace

pipeline::Take takeAfterCalibration(const std::array<std::int64_t, 3>& pose_times_ms,
                                    std::int64_t duration_ms) {
  const std::int64_t after =
      *std::max_element(pose_times_ms.begin(), pose_times_ms.end()) + kCalibrationHoldMs;
  if (duration_ms - after < kShortestTakeMs) return {"full", 0, duration_ms};
  return {"full", after, duration_ms};
}

template <typename Make>
void StudioDocument::guarded(Make make) {
  try {
    make();
  } catch (const std::exception& error) {
    const QString text = QString::fromStdString(error.what());
    if (text != problem_) {
      problem_ = text;
      emit problem(problem_);
    }
  }
}

StudioDocument::StudioDocument(QObject* parent) : QObject(parent) { loadRig(); }

StudioDocument::~StudioDocument() = default;

void StudioDocument::loadRig() {
  rig_ = rig::readRigProfile(project_.rig.empty() ? assetPath("rigs/default.json") : project_.rig);
  rig_modified_ = false;
}

// The calibration and the studio's tracks, when they are already there. A damaged file does not
// stop the project from opening: the message says what is wrong, and calibrating again replaces
// it.
std::string StudioDocument::loadBesideFiles() {
  head_ = Clip();
  hand_.clear();
  calibration_.reset();
  tracks_ = Clip();
  track_summary_.reset();
  expression_times_ms_ = {};
  detector_ = markers::DetectorOptions{};
  try {
    if (!fs::exists(project_.calibration)) return {};
    markers::Calibration calibration = markers::readCalibration(project_.calibration);
    markers::checkVideoSize(calibration, video_info_.width, video_info_.height,
                            project_.calibration.string(), project_.sources.video.string());
    calibration_ = std::move(calibration);
    for (markers::Expression e : markers::kExpressions) {
      expression_times_ms_[static_cast<std::size_t>(e)] = calibration_->at(e).time_ms;
    }
    detector_ = markers::detectorOptionsFrom(calibration_->threshold_parameters);
    // The studio's own tracks, else those `ilme process` wrote for the project's video.
    fs::path tracks_file = tracksPath();
    if (!fs::exists(tracks_file) && !project_.file.empty()) {
      tracks_file = pipeline::defaultOutputFolder(project_) / "tracks.csv";
    }
    if (fs::exists(tracks_file)) {
      Clip tracks = readTracksCsv(tracks_file);
      if (tracksMatch(tracks, *calibration_)) tracks_ = std::move(tracks);
    }
  } catch (const std::exception& error) {
    return std::string(error.what()) + "; calibrate again to replace it";
  }
  return {};
}

// Everything that can fail (the video, the rig) is read before anything of the open project is
// replaced, so a failed open leaves the document as it was.
void StudioDocument::load(pipeline::Project project, bool modified) {
  media::VideoSourceOptions options;
  options.colour = true;
  auto source = std::make_unique<media::VideoSource>(project.sources.video, options);
  std::vector<std::int64_t> times = source->frameTimesMs();
  if (times.empty()) {
    throw InputError(project.sources.video.string() +
                     ": the video holds no frame; pick another recording");
  }
  rig::RigProfile rig =
      rig::readRigProfile(project.rig.empty() ? assetPath("rigs/default.json") : project.rig);

  project_ = std::move(project);
  video_info_ = source->info();
  video_ = std::move(source);
  frame_times_ms_ = std::move(times);
  frame_.reset();
  image_ = QImage();
  time_ms_ = frame_times_ms_.front();
  rig_ = std::move(rig);
  rig_modified_ = false;
  const std::string beside_problem = loadBesideFiles();
  has_project_ = true;
  invalidateDerived();
  setModified(modified);
  emit projectChanged();
  emit timeChanged(time_ms_);
  if (!beside_problem.empty()) {
    problem_ = QString::fromStdString(beside_problem);
    emit problem(problem_);
  }
}

void StudioDocument::newFromVideo(const fs::path& video) {
  pipeline::Project project;
  project.sources.video = fs::absolute(video).lexically_normal();
  project.name = project.sources.video.stem().string();
  project.calibration = project.sources.video.parent_path() / "calibration.json";
  load(std::move(project), true);
}

void StudioDocument::open(const fs::path& project_file) {
  load(pipeline::loadProject(project_file), false);
}

void StudioDocument::close() {
  project_ = pipeline::Project{};
  has_project_ = false;
  video_.reset();
  video_info_ = media::VideoInfo{};
  frame_times_ms_.clear();
  frame_.reset();
  image_ = QImage();
  time_ms_ = 0;
  calibration_.reset();
  hand_.clear();
  tracks_ = Clip();
  track_summary_.reset();
  head_ = Clip();
  loadRig();
  invalidateDerived();
  setModified(false);
  emit projectChanged();
  emit timeChanged(time_ms_);
}

void StudioDocument::saveAs(const fs::path& path) {
  const fs::path target = fs::absolute(path).lexically_normal();
  pipeline::Project project = project_;
  const fs::path folder = target.parent_path();
  // Files the studio has not written yet follow the project to its new folder.
  if (!fs::exists(project.calibration)) project.calibration = folder / "calibration.json";
  if (rig_modified_ && project.rig.empty()) project.rig = folder / "rig.json";
  if (rig_modified_) {
    pipeline::Project saved = project;
    saved.file = target;
    pipeline::requireInsideProjectFolder(saved, project.rig, "rig profile");
    rig::writeRigProfile(rig_, project.rig);
  }
  // A name the studio made (the old file's or the video's stem) follows the new file's.
  const bool made_name = project.name.empty() || project.name == project.file.stem().string() ||
                         project.name == project.sources.video.stem().string();
  if (made_name) project.name = target.stem().string();
  pipeline::saveProject(project, target);
  project.file = target;
  project_ = project;
  rig_modified_ = false;
  setModified(false);
}

QString StudioDocument::displayName() const {
  if (!has_project_) return {};
  if (!project_.name.empty()) return QString::fromStdString(project_.name);
  return QString::fromStdString(project_.sources.video.filename().string());
}

const media::VideoFrame& StudioDocument::currentFrame() {
  if (!frame_ && video_) guarded([&] { frame_ = video_->frameAt(time_ms_); });
  if (!frame_) frame_ = media::VideoFrame{};
  return *frame_;
}

QImage StudioDocument::currentImage() {
  const media::VideoFrame& frame = currentFrame();
  if (image_.isNull() && !frame.bgr.empty()) {
    image_ =
        QImage(frame.bgr.data(), frame.width, frame.height, frame.width * 3, QImage::Format_BGR888)
            .convertToFormat(QImage::Format_RGB32);
  }
  return image_;
}

std::int64_t StudioDocument::durationMs() const {
  return frame_times_ms_.empty() ? 0 : frame_times_ms_.back();
}

std::size_t StudioDocument::frameIndexAt(std::int64_t time_ms) const {
  if (frame_times_ms_.empty()) return 0;
  const auto after = std::upper_bound(frame_times_ms_.begin(), frame_times_ms_.end(), time_ms);
  return after == frame_times_ms_.begin()
             ? 0
             : static_cast<std::size_t>(after - frame_times_ms_.begin() - 1);
}

void StudioDocument::setTimeMs(std::int64_t time_ms) {
  if (frame_times_ms_.empty()) return;
  const std::int64_t snapped = frame_times_ms_[frameIndexAt(time_ms)];
  if (snapped == time_ms_) return;
  time_ms_ = snapped;
  frame_.reset();
  image_ = QImage();
  emit timeChanged(time_ms_);
}

void StudioDocument::setExpressionTimeMs(markers::Expression expression, std::int64_t time_ms) {
  expression_times_ms_[static_cast<std::size_t>(expression)] = time_ms;
  emit expressionTimesChanged();
}

void StudioDocument::setHandMarker(markers::Expression expression, const std::string& marker,
                                   double x_px, double y_px) {
  hand_[expression][marker] = markers::HandMarker{x_px, y_px, std::nullopt};
  emit handMarkersChanged();
}

void StudioDocument::clearHandMarkers(markers::Expression expression) {
  if (hand_.erase(expression) > 0) emit handMarkersChanged();
}

void StudioDocument::setDetectorOptions(const markers::DetectorOptions& options) {
  throwIfInvalid(options.validate(), "threshold");
  detector_ = options;
  emit detectorOptionsChanged();
}

void StudioDocument::setCalibration(const markers::Calibration& calibration) {
  pipeline::requireInsideProjectFolder(project_, project_.calibration, "calibration");
  pipeline::requireInsideProjectFolder(project_, tracksPath(), "tracks file");
  markers::writeCalibration(calibration, project_.calibration);
  calibration_ = calibration;
  for (markers::Expression e : markers::kExpressions) {
    expression_times_ms_[static_cast<std::size_t>(e)] = calibration.at(e).time_ms;
  }
  // Tracks made with the previous calibration are gone, on disk too (or they would come back on
  // the next open).
  tracks_ = Clip();
  track_summary_.reset();
  std::error_code ignored;
  fs::remove(tracksPath(), ignored);
  invalidateDerived();
  ++inputs_version_;
  emit calibrationChanged();
  emit tracksChanged();
}

fs::path StudioDocument::tracksPath() const {
  const fs::path folder =
      project_.calibration.empty() ? besideFolder(project_) : project_.calibration.parent_path();
  return folder / "tracks.csv";
}

void StudioDocument::setTracks(const Clip& tracks, const markers::TrackSummary& summary) {
  pipeline::requireInsideProjectFolder(project_, tracksPath(), "tracks file");
  writeTracksCsv(tracks, tracksPath());
  tracks_ = tracks;
  track_summary_ = summary;
  ++inputs_version_;
  invalidateDerived();
  emit tracksChanged();
}

void StudioDocument::setTrackingSettings(const pipeline::TrackingSettings& settings) {
  markers::TrackerOptions check;
  throwIfInvalid(pipeline::applyTrackingSettings(settings, check), "tracking");
  project_.tracking = settings;
  ++inputs_version_;
  setModified(true);
  emit trackingSettingsChanged();
}

markers::TrackVideoOptions StudioDocument::trackVideoOptions() const {
  markers::TrackVideoOptions options;
  throwIfInvalid(pipeline::applyTrackingSettings(project_.tracking, options.tracker), "tracking");
  return options;
}

void StudioDocument::setFilterSettings(const pipeline::MarkerFilterSettings& settings) {
  project_.filters = settings;
  invalidateDerived();
  ++inputs_version_;
  setModified(true);
  emit filtersChanged();
}

const Clip& StudioDocument::smoothedTracks() {
  // The whole chain's when it runs; the smoothing alone without a calibration (or when the rig
  // cannot map the face).
  if (!animated().smoothed.empty()) return animated().smoothed;
  if (!smoothed_) {
    smoothed_ = Clip();
    guarded([&] { smoothed_ = pipeline::smoothTracks(tracks_, project_.filters); });
  }
  return *smoothed_;
}

const Clip& StudioDocument::face() { return animated().face; }

const pipeline::FaceAnimation& StudioDocument::animated() {
  if (!animated_) {
    animated_ = pipeline::FaceAnimation{};
    if (calibration_ && !tracks_.empty()) {
      guarded([&] {
        animated_ = pipeline::animateTracks(tracks_, *calibration_, project_.filters, rig_,
                                            head_.empty() ? nullptr : &head_);
      });
    }
  }
  return *animated_;
}

void StudioDocument::setHead(const Clip& head) {
  head_ = head;
  animated_.reset();
  animation_.reset();
  emit headChanged();
}

fs::path StudioDocument::rigPath() const {
  if (!project_.rig.empty()) return project_.rig;
  return besideFolder(project_) / "rig.json";
}

void StudioDocument::setBoneScale(const std::string& bone, glm::dvec2 scale) {
  rig::RigBone* found = rig_.find(bone);
  if (found == nullptr || found->scale == scale) return;
  found->scale = scale;
  rig_modified_ = true;
  animated_.reset();
  animation_.reset();
  ++inputs_version_;
  setModified(true);
  emit rigChanged();
}

void StudioDocument::saveRig() {
  const fs::path path = rigPath();
  rig::writeRigProfile(rig_, path);
  if (project_.rig != path) {
    project_.rig = path;
    setModified(true);
  }
  rig_modified_ = false;
}

const Clip& StudioDocument::bones() { return animated().mapped.bones; }

const runtime::Animation* StudioDocument::animation() {
  if (!animation_ && !bones().empty()) {
    guarded([&] {
      const pipeline::Take whole{"studio", bones().startMs(), bones().endMs() + 1};
      animation_ = pipeline::buildTakes(bones(), {whole}, head_.empty() ? nullptr : &head_,
                                        project_.sources.video.string())
                       .animation;
    });
  }
  return animation_ ? &*animation_ : nullptr;
}

void StudioDocument::setTakes(const pipeline::CutList& cuts) {
  const std::string source = "the timeline's takes";
  if (!cuts.takes.empty()) cuts.validate(source);  // none: processing makes one take again
  cuts.checkWithin(std::max<std::int64_t>(video_info_.duration_ms, durationMs() + 1), source);
  project_.inline_cuts = cuts;
  project_.cut_list_file.reset();
  ++inputs_version_;
  setModified(true);
  emit takesChanged();
}

void StudioDocument::setOutputFolder(const fs::path& folder) {
  if (project_.output_dir == folder) return;
  project_.output_dir = folder;
  setModified(true);
}

void StudioDocument::invalidateDerived() {
  problem_.clear();
  smoothed_.reset();
  animated_.reset();
  animation_.reset();
}

void StudioDocument::setModified(bool modified) {
  if (modified_ == modified) return;
  modified_ = modified;
  emit modifiedChanged(modified_);
}

}  // namespace ilme::studio
