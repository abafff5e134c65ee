#include "ilme/studio/studio_document.hpp"

#include <QDateTime>
#include <QStandardPaths>
#include <QTimer>
#include <QUndoCommand>
#include <QUndoStack>
#include <algorithm>
#include <fstream>
#include <iterator>

#include "ilme/markers/calibrate_video.hpp"
#include "ilme/markers/gap_fill.hpp"
#include "ilme/model/assets.hpp"
#include "ilme/model/atomic_file.hpp"
#include "ilme/model/clip_csv.hpp"
#include "ilme/model/track_states.hpp"
#include "ilme/pipeline/animate.hpp"
#include "ilme/pipeline/cut_list.hpp"
#include "ilme/pipeline/process.hpp"
#include "ilme/preview/character_take.hpp"
#include "ilme/rig/bindings.hpp"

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

// The frames an edit of the tracks changed, as they were and as they became: what the undo step
// of a correction keeps, instead of two copies of the whole take (an hour at 60 fps is 216,000
// frames, about 110 MB of tracks; a drag changes a few hundred).
struct TracksPatch {
  std::size_t first = 0;  // index of the first changed frame
  std::vector<Frame> before, after;
};

bool sameFrame(const Frame& a, const Frame& b) {
  return a.time_ms == b.time_ms && a.values == b.values && a.states == b.states &&
         a.confidence == b.confidence;
}

// The span from the first to the last frame that differs; both clips have the same frames' times.
std::shared_ptr<const TracksPatch> patchBetween(const Clip& before, const Clip& after) {
  auto patch = std::make_shared<TracksPatch>();
  std::size_t first = 0;
  std::size_t end = before.size();
  while (first < end && sameFrame(before[first], after[first])) ++first;
  while (end > first && sameFrame(before[end - 1], after[end - 1])) --end;
  patch->first = first;
  const auto from = static_cast<std::ptrdiff_t>(first);
  const auto to = static_cast<std::ptrdiff_t>(end);
  patch->before.assign(before.frames().begin() + from, before.frames().begin() + to);
  patch->after.assign(after.frames().begin() + from, after.frames().begin() + to);
  return patch;
}

// One edit: two closures that set the document to the state before and after it.
class EditCommand : public QUndoCommand {
 public:
  EditCommand(const QString& text, std::function<void()> undo, std::function<void()> redo,
              int merge_id)
      : QUndoCommand(text),
        undo_(std::move(undo)),
        redo_(std::move(redo)),
        merge_id_(merge_id),
        made_ms_(QDateTime::currentMSecsSinceEpoch()) {}
  void undo() override { undo_(); }
  void redo() override { redo_(); }
  int id() const override { return merge_id_; }
  // A slider dragged through many values is one step: keep this one's undo, take the newer redo.
  bool mergeWith(const QUndoCommand* other) override {
    const auto* newer = dynamic_cast<const EditCommand*>(other);
    if (newer == nullptr || newer->made_ms_ - made_ms_ > 1000) return false;
    redo_ = newer->redo_;
    made_ms_ = newer->made_ms_;
    return true;
  }

 private:
  std::function<void()> undo_;
  std::function<void()> redo_;
  int merge_id_;
  qint64 made_ms_;
};

enum MergeId { kMergeThreshold = 1, kMergeSmoothing, kMergeTracking, kMergeBoneScale };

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

StudioDocument::StudioDocument(QObject* parent) : QObject(parent), undo_(new QUndoStack(this)) {
  connect(undo_, &QUndoStack::cleanChanged, this, [this] { updateModified(); });
  // Every edit, undone and redone ones too, is on disk at once; the timer catches the rest.
  connect(undo_, &QUndoStack::indexChanged, this, [this] { autosave(); });
  auto* timer = new QTimer(this);
  timer->setInterval(30000);
  connect(timer, &QTimer::timeout, this, [this] { autosave(); });
  timer->start();
  autosave_timer_ = timer;
  loadRig();
}

namespace {

fs::path recoverySibling(const fs::path& project_file, const std::string& suffix) {
  return project_file.parent_path() / ("." + project_file.stem().string() + suffix);
}

}  // namespace

fs::path StudioDocument::recoveryPath(const fs::path& project_file) {
  return recoverySibling(project_file, ".recovery.json");
}

fs::path StudioDocument::unsavedRecoveryFolder() {
  const QByteArray chosen = qgetenv("ILME_RECOVERY_DIR");
  if (!chosen.isEmpty()) return fs::path(chosen.toStdString());
  return fs::path(
             QStandardPaths::writableLocation(QStandardPaths::AppLocalDataLocation).toStdString()) /
         "recovery";
}

std::optional<fs::path> StudioDocument::newestUnsavedRecovery() {
  std::error_code ec;
  const fs::path folder = unsavedRecoveryFolder();
  std::optional<fs::path> newest;
  fs::file_time_type newest_time{};
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    const std::string suffix = ".recovery.json";
    if (name.rfind(".unsaved-", 0) != 0 || name.size() < suffix.size() ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
      continue;
    }
    const fs::file_time_type when = fs::last_write_time(entry.path(), ec);
    if (!newest || when > newest_time) {
      newest = entry.path();
      newest_time = when;
    }
  }
  return newest;
}

// The recovery file with this suffix of the current project: beside its file, or, never saved,
// in unsavedRecoveryFolder() named after its video.
fs::path StudioDocument::recoveryFile(const std::string& suffix) const {
  if (hasFile()) return recoverySibling(project_.file, suffix);
  return unsavedRecoveryFolder() / (".unsaved-" + project_.sources.video.stem().string() + suffix);
}

bool StudioDocument::hasNewerRecovery(const fs::path& project_file) {
  std::error_code ec;
  const fs::path recovery = recoveryPath(project_file);
  if (!fs::exists(recovery, ec)) return false;
  if (!fs::exists(project_file, ec)) return true;
  return fs::last_write_time(recovery, ec) >= fs::last_write_time(project_file, ec);
}

void StudioDocument::autosave() {
  if (!has_project_) return;
  // Back at the saved state (undone to it): nothing to recover. (The stack says so before its
  // cleanChanged updates modified_.) A project never saved: once it has an edit.
  if (!hasFile() && undo_->index() == 0) {
    if (undo_->count() > 0) discardRecovery();
    return;
  }
  if (hasFile() && !unsaved_ && undo_->isClean()) {
    if (undo_->count() == 0) return;  // just opened or cleared: a recovery there is the user's
    discardRecovery();
    return;
  }
  // A failed autosave must not interrupt editing; the next edit tries again.
  try {
    writeRecovery();
  } catch (const std::exception&) {
  }
}

void StudioDocument::writeRecovery() {
  if (!has_project_) return;
  if (!hasFile()) ensureDirectory(unsavedRecoveryFolder());
  pipeline::Project recovery = project_;
  // Written first, so a recovery project never names files that are not there yet.
  const fs::path corrections = recoveryFile(".recovery-corrections.csv");
  markers::writeCorrectionsCsv(corrections_, corrections);
  recovery.sources.corrections = corrections;
  if (rig_modified_) {
    const fs::path rig = recoveryFile(".recovery-rig.json");
    rig::writeRigProfile(rig_, rig);
    recovery.rig = rig;
  }
  recovery.file = recoveryFile(".recovery.json");
  pipeline::saveProject(recovery, recovery.file);
}

void StudioDocument::discardRecovery() {
  if (!has_project_) return;
  std::error_code ignored;
  for (const char* suffix : {".recovery.json", ".recovery-corrections.csv", ".recovery-rig.json"}) {
    fs::remove(recoveryFile(suffix), ignored);
  }
}

void StudioDocument::discardUnsavedRecovery(const fs::path& recovery) {
  std::error_code ignored;
  const std::string name = recovery.filename().string();
  const std::string stem = name.substr(0, name.size() - std::string(".recovery.json").size());
  for (const char* suffix : {".recovery.json", ".recovery-corrections.csv", ".recovery-rig.json"}) {
    fs::remove(recovery.parent_path() / (stem + suffix), ignored);
  }
}

void StudioDocument::restoreUnsaved(const fs::path& recovery_file) {
  pipeline::Project recovery = pipeline::loadProject(recovery_file);
  const std::optional<fs::path> rig_file =
      recovery.rig.empty() ? std::nullopt : std::optional<fs::path>(recovery.rig);
  recovery.file.clear();  // a new project again: Save asks where
  load(recovery, true);
  project_.sources.corrections.reset();  // they live in memory until Save
  project_.rig.clear();
  rig_modified_ = rig_file.has_value();
  reapplyCorrections();
}

void StudioDocument::reapplyCorrections() {
  if (!corrections_.empty() && calibration_ && !tracks_.empty()) {
    std::vector<std::string> markers;
    for (const markers::Correction& c : corrections_.items()) {
      if (std::find(markers.begin(), markers.end(), c.marker) == markers.end()) {
        markers.push_back(c.marker);
      }
    }
    tracks_ = retracked(corrections_, markers);
    ++inputs_version_;
    invalidateDerived();
    emit tracksChanged();
  }
  corrections_edited_ = !corrections_.empty();
  emit correctionsChanged();
}

void StudioDocument::restoreRecovery() {
  const fs::path file = project_.file;
  const pipeline::Project saved = project_;
  pipeline::Project recovery = pipeline::loadProject(recoveryPath(file));
  const bool rig_edited = recovery.rig != saved.rig;
  recovery.file = file;
  load(recovery, true);
  // The files the project itself names, not the recovery's own.
  project_.sources.corrections = saved.sources.corrections;
  project_.rig = saved.rig;
  rig_modified_ = rig_edited;
  reapplyCorrections();
}

void StudioDocument::pushEdit(const QString& text, std::function<void()> undo,
                              std::function<void()> redo, int merge_id) {
  undo_->push(new EditCommand(text, std::move(undo), std::move(redo), merge_id));
}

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
  corrections_ = markers::Corrections{};
  corrections_edited_ = false;
  corrections_problem_.clear();
  candidates_.reset();
  kept_.reset();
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
  // The corrections need the layout; a bad file is reported and left as it is on disk.
  try {
    if (project_.sources.corrections && calibration_) {
      corrections_ =
          markers::readCorrectionsCsv(*project_.sources.corrections, calibration_->layout,
                                      static_cast<std::int64_t>(frame_times_ms_.size()));
    }
  } catch (const std::exception& error) {
    corrections_ = markers::Corrections{};
    corrections_problem_ = QString::fromStdString(error.what());
    return std::string(error.what()) +
           "; the studio leaves that file as it is: fix it, or make new corrections to replace it";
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
  std::string beside_problem = loadBesideFiles();
  character_.reset();
  character_targets_.clear();
  ++targets_version_;
  if (!project_.character.empty()) {
    try {
      auto loaded = std::make_shared<const character::LoadedCharacter>(
          preview::loadCharacterOrDefault(project_.character));
      character_targets_ = bindTo(*loaded);
      character_ = std::move(loaded);
    } catch (const std::exception& error) {
      if (beside_problem.empty()) {
        beside_problem = std::string(error.what()) +
                         "; load the character again (File > Load "
                         "character) or pick another";
      }
    }
  }
  has_project_ = true;
  invalidateDerived();
  undo_->clear();
  setModified(modified);
  emit projectChanged();
  emit characterChanged();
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
  discardRecovery();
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
  corrections_ = markers::Corrections{};
  corrections_edited_ = false;
  corrections_problem_.clear();
  candidates_.reset();
  kept_.reset();
  character_.reset();
  character_targets_.clear();
  ++targets_version_;
  loadRig();
  invalidateDerived();
  undo_->clear();
  setModified(false);
  emit projectChanged();
  emit characterChanged();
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
  // The corrections: written when edited (a bad file stays untouched until then), listed once
  // there are any.
  if (corrections_edited_) {
    if (!project.sources.corrections) project.sources.corrections = folder / "corrections.csv";
    pipeline::Project saved = project;
    saved.file = target;
    pipeline::requireInsideProjectFolder(saved, *project.sources.corrections, "corrections file");
    markers::writeCorrectionsCsv(corrections_, *project.sources.corrections);
    // The tracks file holds the corrected tracks, so the next open shows them.
    if (!tracks_.empty()) writeTracksCsv(tracks_, tracksPath());
  }
  pipeline::saveProject(project, target);
  project.file = target;
  discardRecovery();  // of the old file, when saved under a new name
  project_ = project;
  rig_modified_ = false;
  corrections_edited_ = false;
  setModified(false);
  discardRecovery();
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
  const auto i = static_cast<std::size_t>(expression);
  const std::int64_t before = expression_times_ms_[i];
  if (before == time_ms) {
    emit expressionTimesChanged();
    return;
  }
  auto set = [this, i](std::int64_t value) {
    expression_times_ms_[i] = value;
    emit expressionTimesChanged();
  };
  pushEdit(
      tr("Pick the %1 frame")
          .arg(QString::fromStdString(std::string(markers::toString(expression)))),
      [set, before] { set(before); }, [set, time_ms] { set(time_ms); });
}

void StudioDocument::setHandMarker(markers::Expression expression, const std::string& marker,
                                   double x_px, double y_px) {
  const markers::HandMarkers before = hand_;
  markers::HandMarkers after = hand_;
  after[expression][marker] = markers::HandMarker{x_px, y_px, std::nullopt};
  auto set = [this](const markers::HandMarkers& value) {
    hand_ = value;
    emit handMarkersChanged();
  };
  pushEdit(
      tr("Place %1 by hand").arg(QString::fromStdString(marker)), [set, before] { set(before); },
      [set, after] { set(after); });
}

void StudioDocument::clearHandMarkers(markers::Expression expression) {
  if (hand_.count(expression) == 0) return;
  const markers::HandMarkers before = hand_;
  markers::HandMarkers after = hand_;
  after.erase(expression);
  auto set = [this](const markers::HandMarkers& value) {
    hand_ = value;
    emit handMarkersChanged();
  };
  pushEdit(
      tr("Clear the markers placed by hand"), [set, before] { set(before); },
      [set, after] { set(after); });
}

void StudioDocument::setDetectorOptions(const markers::DetectorOptions& options) {
  throwIfInvalid(options.validate(), "threshold");
  const markers::DetectorOptions before = detector_;
  auto set = [this](const markers::DetectorOptions& value) {
    detector_ = value;
    emit detectorOptionsChanged();
  };
  pushEdit(
      tr("Change the threshold"), [set, before] { set(before); }, [set, options] { set(options); },
      kMergeThreshold);
}

void StudioDocument::setCalibration(const markers::Calibration& calibration) {
  pipeline::requireInsideProjectFolder(project_, project_.calibration, "calibration");
  pipeline::requireInsideProjectFolder(project_, tracksPath(), "tracks file");
  // Tracks made with the previous calibration go (on disk too, or they would come back on the
  // next open); undo brings back both, files included.
  const std::optional<markers::Calibration> before = calibration_;
  const std::array<std::int64_t, 3> times_before = expression_times_ms_;
  const Clip tracks_before = tracks_;
  const std::optional<markers::TrackSummary> summary_before = track_summary_;
  const markers::Corrections corrections_before = corrections_;
  // A calibration file that could not be read comes back as it was.
  std::optional<std::string> unread_before;
  if (!before && fs::exists(project_.calibration)) {
    std::ifstream in(project_.calibration, std::ios::binary);
    unread_before = std::string(std::istreambuf_iterator<char>(in), {});
  }
  pushEdit(
      tr("Calibrate"),
      [=, this] {
        applyCalibration(before);
        if (unread_before) {
          std::ofstream out(project_.calibration, std::ios::binary | std::ios::trunc);
          out << *unread_before;
        }
        expression_times_ms_ = times_before;
        corrections_ = corrections_before;
        applyTracks(tracks_before, summary_before);
        emit expressionTimesChanged();
        emit correctionsChanged();
      },
      [=, this] {
        applyCalibration(calibration);
        applyTracks(Clip(), std::nullopt);
      });
}

// Writes (or, without one, removes) the calibration file and keeps the expression times it has.
void StudioDocument::applyCalibration(const std::optional<markers::Calibration>& calibration) {
  std::error_code ignored;
  if (calibration) {
    markers::writeCalibration(*calibration, project_.calibration);
    for (markers::Expression e : markers::kExpressions) {
      expression_times_ms_[static_cast<std::size_t>(e)] = calibration->at(e).time_ms;
    }
  } else {
    fs::remove(project_.calibration, ignored);
  }
  calibration_ = calibration;
  candidates_.reset();
  kept_.reset();
  ++inputs_version_;
  invalidateDerived();
  emit calibrationChanged();
}

// The tracks and their file (removed when empty).
void StudioDocument::applyTracks(const Clip& tracks,
                                 const std::optional<markers::TrackSummary>& summary) {
  if (tracks.empty()) {
    std::error_code ignored;
    fs::remove(tracksPath(), ignored);
  } else {
    writeTracksCsv(tracks, tracksPath());
  }
  tracks_ = tracks;
  track_summary_ = summary;
  ++inputs_version_;
  invalidateDerived();
  emit tracksChanged();
}

fs::path StudioDocument::tracksPath() const {
  const fs::path folder =
      project_.calibration.empty() ? besideFolder(project_) : project_.calibration.parent_path();
  return folder / "tracks.csv";
}

void StudioDocument::setTracks(const Clip& tracks, const markers::TrackSummary& summary) {
  pipeline::requireInsideProjectFolder(project_, tracksPath(), "tracks file");
  const Clip before = tracks_;
  const std::optional<markers::TrackSummary> summary_before = track_summary_;
  pushEdit(
      tr("Track"), [=, this] { applyTracks(before, summary_before); },
      [=, this] { applyTracks(tracks, summary); });
}

void StudioDocument::setTrackingSettings(const pipeline::TrackingSettings& settings) {
  markers::TrackerOptions check;
  throwIfInvalid(pipeline::applyTrackingSettings(settings, check), "tracking");
  const pipeline::TrackingSettings before = project_.tracking;
  pushEdit(
      tr("Change the tracker settings"), [=, this] { applyTrackingSettings(before); },
      [=, this] { applyTrackingSettings(settings); }, kMergeTracking);
}

void StudioDocument::applyTrackingSettings(const pipeline::TrackingSettings& settings) {
  project_.tracking = settings;
  ++inputs_version_;
  emit trackingSettingsChanged();
}

fs::path StudioDocument::correctionsPath() const {
  if (project_.sources.corrections) return *project_.sources.corrections;
  return besideFolder(project_) / "corrections.csv";
}

namespace {

// The candidates a tracking pass kept, shared with the document (no copy per re-track).
class KeptCandidates : public markers::CandidateSource {
 public:
  explicit KeptCandidates(std::shared_ptr<const std::vector<markers::FrameCandidates>> frames)
      : frames_(std::move(frames)) {}
  std::int64_t frameCount() const override { return static_cast<std::int64_t>(frames_->size()); }
  std::optional<markers::FrameCandidates> at(std::int64_t frame) override {
    if (frame < 0 || frame >= frameCount()) return std::nullopt;
    return (*frames_)[static_cast<std::size_t>(frame)];
  }

 private:
  std::shared_ptr<const std::vector<markers::FrameCandidates>> frames_;
};

}  // namespace

void StudioDocument::keepCandidates(std::vector<markers::FrameCandidates> frames) {
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].frame != static_cast<std::int64_t>(i)) return;  // not one per frame: decode
  }
  if (frames.empty() || frames.size() != frame_times_ms_.size()) return;
  kept_ = std::make_shared<const std::vector<markers::FrameCandidates>>(std::move(frames));
  candidates_ = std::make_unique<KeptCandidates>(kept_);
}

const std::vector<markers::FrameCandidates>* StudioDocument::keptCandidates() const {
  return kept_.get();
}

std::vector<markers::Candidate> StudioDocument::candidatesAt(std::int64_t frame) {
  if (!calibration_ || !has_project_) return {};
  std::vector<markers::Candidate> found;
  guarded([&] {
    if (!candidates_) candidates_ = markers::videoCandidates(project_.sources.video, *calibration_);
    if (auto frame_candidates = candidates_->at(frame)) found = frame_candidates->candidates;
  });
  return found;
}

Clip StudioDocument::retracked(const markers::Corrections& corrections,
                               const std::vector<std::string>& markers) {
  markers::Corrections subset;
  for (const markers::Correction& c : corrections.items()) {
    if (std::find(markers.begin(), markers.end(), c.marker) != markers.end()) subset.set(c);
  }
  Clip tracks = tracks_;
  if (!candidates_) candidates_ = markers::videoCandidates(project_.sources.video, *calibration_);
  const markers::TrackVideoOptions options = trackVideoOptions();
  markers::RetrackOptions retrack;
  retrack.tracker = options.tracker;
  const markers::RetrackSummary summary =
      markers::applyCorrections(tracks, *calibration_, subset, *candidates_, retrack);
  if (!summary.unfit.empty()) throw InputError(summary.unfit.front());
  if (options.fill_gaps) markers::fillGaps(tracks, options.gaps);
  return tracks;
}

void StudioDocument::correct(const std::vector<markers::Correction>& fixes, const QString& what) {
  if (fixes.empty()) return;
  if (!calibration_ || tracks_.empty()) {
    throw InputError("there are no tracks to correct yet; calibrate and track first");
  }
  markers::Corrections after = corrections_;
  std::vector<std::string> touched;
  for (const markers::Correction& fix : fixes) {
    if (!calibration_->layout.find(fix.marker)) {
      throw InputError("the layout has no marker '" + fix.marker + "'");
    }
    if (fix.frame < 0 || fix.frame >= static_cast<std::int64_t>(tracks_.size())) {
      throw InputError("frame " + std::to_string(fix.frame) + " is beyond the tracks");
    }
    after.set(fix);
    if (std::find(touched.begin(), touched.end(), fix.marker) == touched.end()) {
      touched.push_back(fix.marker);
    }
  }
  const std::shared_ptr<const TracksPatch> patch = patchBetween(tracks_, retracked(after, touched));
  const markers::Corrections before = corrections_;
  QString text = what;
  if (text.isEmpty()) {
    text = tr("Correct %1 on frame %2")
               .arg(QString::fromStdString(fixes.front().marker))
               .arg(fixes.front().frame);
  }
  pushEdit(
      text, [=, this] { applyCorrectionState(before, patch->first, patch->before); },
      [=, this] { applyCorrectionState(after, patch->first, patch->after); });
}

bool StudioDocument::removeCorrection(std::int64_t frame, const std::string& marker) {
  if (corrections_.find(frame, marker) == nullptr) return false;
  markers::Corrections after = corrections_;
  after.remove(frame, marker);
  // The tracker's own result comes back by re-tracking from the frame before, as it stands.
  markers::Corrections with_start = after;
  const std::vector<std::string> ids = trackMarkers(tracks_.channels());
  const auto m = static_cast<std::size_t>(std::find(ids.begin(), ids.end(), marker) - ids.begin());
  if (frame > 0 && m < ids.size() && after.find(frame - 1, marker) == nullptr) {
    const Frame& previous = tracks_[static_cast<std::size_t>(frame - 1)];
    if (markerState(previous, m) != ValueState::lost) {
      with_start.set(
          {frame - 1, marker, false, previous.values[m * 3], previous.values[m * 3 + 1]});
    }
  }
  const std::shared_ptr<const TracksPatch> patch =
      patchBetween(tracks_, retracked(with_start, {marker}));
  const markers::Corrections before = corrections_;
  pushEdit(
      tr("Delete the correction of %1 on frame %2").arg(QString::fromStdString(marker)).arg(frame),
      [=, this] { applyCorrectionState(before, patch->first, patch->before); },
      [=, this] { applyCorrectionState(after, patch->first, patch->after); });
  return true;
}

// Corrections change the tracks in memory; Save writes both (the corrections file and the
// tracks).
void StudioDocument::applyCorrectionState(const markers::Corrections& corrections,
                                          std::size_t first, const std::vector<Frame>& frames) {
  corrections_ = corrections;
  corrections_edited_ = true;
  for (std::size_t k = 0; k < frames.size(); ++k) tracks_.frameAt(first + k) = frames[k];
  ++inputs_version_;
  invalidateDerived();
  emit correctionsChanged();
  emit tracksChanged();
}

markers::TrackVideoOptions StudioDocument::trackVideoOptions() const {
  markers::TrackVideoOptions options;
  throwIfInvalid(pipeline::applyTrackingSettings(project_.tracking, options.tracker), "tracking");
  return options;
}

void StudioDocument::setFilterSettings(const pipeline::MarkerFilterSettings& settings) {
  const pipeline::MarkerFilterSettings before = project_.filters;
  pushEdit(
      tr("Change the smoothing"), [=, this] { applyFilterSettings(before); },
      [=, this] { applyFilterSettings(settings); }, kMergeSmoothing);
}

void StudioDocument::applyFilterSettings(const pipeline::MarkerFilterSettings& settings) {
  project_.filters = settings;
  invalidateDerived();
  ++inputs_version_;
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
  const glm::dvec2 before = found->scale;
  pushEdit(
      tr("Scale %1").arg(QString::fromStdString(bone)), [=, this] { applyBoneScale(bone, before); },
      [=, this] { applyBoneScale(bone, scale); }, kMergeBoneScale);
}

void StudioDocument::applyBoneScale(const std::string& bone, glm::dvec2 scale) {
  rig::RigBone* found = rig_.find(bone);
  if (found == nullptr) return;
  found->scale = scale;
  rig_modified_ = true;
  animated_.reset();
  animation_.reset();
  ++inputs_version_;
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
      ++animation_builds_;
    });
  }
  return animation_ ? &*animation_ : nullptr;
}

std::vector<rig::CharacterTarget> StudioDocument::bindTo(const character::LoadedCharacter& c) {
  const std::string rig_where = project_.rig.empty() ? "the default rig" : project_.rig.string();
  try {
    return rig::bindCharacter(rig_, c.boneNames(), c.morphNames(), c.humanoid, rig_where,
                              c.path.string());
  } catch (const InputError& error) {
    if (rig_.targets.empty()) throw;  // nothing binds at all
    rig::RigProfile automatic = rig_;
    automatic.targets.clear();
    std::vector<rig::CharacterTarget> targets = rig::bindCharacter(
        automatic, c.boneNames(), c.morphNames(), c.humanoid, rig_where, c.path.string());
    problem_ = QString::fromStdString(std::string(error.what()) +
                                      "; the character is bound automatically instead");
    emit problem(problem_);
    return targets;
  }
}

void StudioDocument::setCharacter(const fs::path& file) {
  if (file.empty() && !character_) return;
  std::shared_ptr<const character::LoadedCharacter> loaded;
  std::vector<rig::CharacterTarget> targets;
  fs::path stored;
  if (!file.empty()) {
    stored = file == "default" ? fs::path("default") : fs::absolute(file).lexically_normal();
    loaded =
        std::make_shared<const character::LoadedCharacter>(preview::loadCharacterOrDefault(stored));
    targets = bindTo(*loaded);
  }
  const auto before = character_;
  const fs::path file_before = project_.character;
  const auto targets_before = character_targets_;
  pushEdit(
      file.empty() ? tr("Unload the character")
                   : tr("Load character %1")
                         .arg(QString::fromStdString(file == "default" ? std::string("default")
                                                                       : file.filename().string())),
      [=, this] { applyCharacter(before, file_before, targets_before); },
      [=, this] { applyCharacter(loaded, stored, targets); });
}

void StudioDocument::applyCharacter(std::shared_ptr<const character::LoadedCharacter> character,
                                    const fs::path& file,
                                    const std::vector<rig::CharacterTarget>& targets) {
  character_ = std::move(character);
  project_.character = file;
  character_targets_ = targets;
  ++targets_version_;
  emit characterChanged();
}

void StudioDocument::setCharacterTargets(const std::vector<rig::CharacterTarget>& targets,
                                         const QString& what) {
  if (!character_) throw InputError("load a character first (File > Load character)");
  rig::RigProfile check = rig_;
  check.targets = targets;
  for (rig::CharacterTarget& t : check.targets) t.automatic = false;
  throwIfInvalid(check.validate(), "the bindings");
  rig::bindCharacter(check, character_->boneNames(), character_->morphNames(), character_->humanoid,
                     "the bindings", character_->path.string());
  const auto before = character_targets_;
  const auto rig_before = rig_.targets;
  const bool modified_before = rig_modified_;
  pushEdit(
      what,
      [=, this] {
        rig_.targets = rig_before;
        rig_modified_ = modified_before;
        applyCharacterTargets(before);
      },
      [=, this] {
        rig_.targets = check.targets;  // every binding is the rig's own now
        rig_modified_ = true;
        applyCharacterTargets(targets);
      });
}

void StudioDocument::applyCharacterTargets(const std::vector<rig::CharacterTarget>& targets) {
  character_targets_ = targets;
  ++targets_version_;
  emit characterChanged();
}

const exporter::CharacterTake* StudioDocument::characterTake() {
  if (!character_) return nullptr;
  const runtime::Animation* a = animation();
  if (a == nullptr || a->takes.empty()) return nullptr;
  const std::pair<std::uint64_t, std::uint64_t> at{animation_builds_, targets_version_};
  if (!character_take_ || character_take_at_ != at) {
    character_take_.reset();
    character_take_at_ = at;
    guarded([&] {
      character_take_ = exporter::evaluateTake(*character_, character_targets_, rig_,
                                               exporter::tracksFromAnimation(*a, a->takes.front()));
    });
  }
  return character_take_ ? &*character_take_ : nullptr;
}

void StudioDocument::setTakes(const pipeline::CutList& cuts) {
  const std::string source = "the timeline's takes";
  if (!cuts.takes.empty()) cuts.validate(source);  // none: processing makes one take again
  cuts.checkWithin(std::max<std::int64_t>(video_info_.duration_ms, durationMs() + 1), source);
  const pipeline::CutList before = project_.inline_cuts;
  const std::optional<fs::path> file_before = project_.cut_list_file;
  if (file_before && !cuts.takes.empty()) {
    // The project's cut list file (CSV or EDL) gets the takes, atomically, and stays named;
    // undo puts its bytes back.
    const fs::path file = *file_before;
    std::optional<std::string> text_before;
    std::error_code ec;
    if (fs::exists(file, ec)) {
      std::ifstream in(file, std::ios::binary);
      text_before = std::string(std::istreambuf_iterator<char>(in), {});
    }
    const double fps = video_info_.nominal_fps;
    pipeline::writeCutList(cuts, file, fps);  // throws for a take the file cannot hold
    pushEdit(
        tr("Edit the takes"),
        [=, this] {
          if (text_before) {
            writeFileAtomically(file, [&](std::ostream& out) { out << *text_before; });
          }
          applyTakes(before, file_before);
        },
        [=, this] {
          pipeline::writeCutList(cuts, file, fps);
          applyTakes({}, file_before);
        });
    return;
  }
  pushEdit(
      tr("Edit the takes"), [=, this] { applyTakes(before, file_before); },
      [=, this] { applyTakes(cuts, std::nullopt); });
}

void StudioDocument::applyTakes(const pipeline::CutList& inline_cuts,
                                const std::optional<fs::path>& cut_list_file) {
  project_.inline_cuts = inline_cuts;
  project_.cut_list_file = cut_list_file;
  ++inputs_version_;
  emit takesChanged();
}

void StudioDocument::setOutputFolder(const fs::path& folder) {
  if (project_.output_dir == folder) return;
  project_.output_dir = folder;
  setModified(true);
}

const std::vector<SuspectSpan>& StudioDocument::suspects() {
  if (!suspects_) {
    suspects_ = std::vector<SuspectSpan>{};
    guarded([&] {
      suspects_ = findSuspects(tracks_, calibration_ ? &*calibration_ : nullptr, {}, kept_.get());
    });
  }
  return *suspects_;
}

void StudioDocument::invalidateDerived() {
  problem_.clear();
  suspects_.reset();
  smoothed_.reset();
  animated_.reset();
  animation_.reset();
}

// Unsaved apart from the stack (a new project; a rig path saved) or, else, the stack's clean state.
void StudioDocument::setModified(bool modified) {
  unsaved_ = modified;
  if (!modified) undo_->setClean();
  updateModified();
}

void StudioDocument::updateModified() {
  const bool modified = unsaved_ || !undo_->isClean();
  if (modified_ == modified) return;
  modified_ = modified;
  emit modifiedChanged(modified_);
}

}  // namespace ilme::studio
