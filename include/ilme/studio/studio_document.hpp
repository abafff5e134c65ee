// StudioDocument: the one in-process document every studio pane observes (thesis §9: the panes
// share one Clip/Frame model).
//
// It holds the project (pipeline/project.hpp), the video it points at (frames for display), the
// calibration, the expression times the user picked, the tracks Clip, the rig profile and the
// current-time cursor. The derived clips (smoothed tracks, normalized face, bone channels and the
// preview's animation) are computed from those by the same pipeline functions `ilme process`
// runs, lazily and again whenever their inputs change. Panes read through the getters and listen
// to the signals; they change the document only through its setters, which emit the signals and
// set the modified mark. UI thread only: workers get copies.
//
// Files beside the project (or beside the video while the project is unsaved): the calibration
// (the project's `calibration` path, default calibration.json), the tracks the studio made
// (tracks.csv beside the calibration, reloaded on open) and the rig when it was edited
// (rig.json, unless the project names one), and the corrections (corrections.csv, listed in the
// project as `sources.corrections`).
//
// Undo: every edit goes through the document's QUndoStack (undoStack()) as one command: the
// expression times, hand-placed markers, threshold, calibration and tracks, tracker settings,
// smoothing, bone scales, takes and corrections. isModified() follows the stack's clean state
// (set clean on save), or is true for a project not yet saved at all.
#pragma once

#include <QImage>
#include <QObject>
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "ilme/character/import.hpp"
#include "ilme/export/character_export.hpp"
#include "ilme/markers/calibrate_video.hpp"
#include "ilme/markers/calibration.hpp"
#include "ilme/markers/corrections.hpp"
#include "ilme/markers/detector.hpp"
#include "ilme/markers/tracker.hpp"
#include "ilme/media/video_source.hpp"
#include "ilme/model/clip.hpp"
#include "ilme/pipeline/animate.hpp"
#include "ilme/pipeline/project.hpp"
#include "ilme/rig/rig_profile.hpp"
#include "ilme/runtime/animation.hpp"
#include "ilme/studio/suspects.hpp"

class QUndoStack;

namespace ilme::studio {

// How long an actor holds a calibration expression around the time picked for it (ms), and the
// shortest stretch after the poses worth a take of its own.
inline constexpr std::int64_t kCalibrationHoldMs = 400;
inline constexpr std::int64_t kShortestTakeMs = 1000;

// The take Process all takes makes when the project gives none: "full" from just after the last
// calibration pose (its time + kCalibrationHoldMs) to `duration_ms`, so the poses are not
// animated; the whole recording (start 0) when less than kShortestTakeMs would be left.
pipeline::Take takeAfterCalibration(const std::array<std::int64_t, 3>& pose_times_ms,
                                    std::int64_t duration_ms);

class StudioDocument : public QObject {
  Q_OBJECT
 public:
  explicit StudioDocument(QObject* parent = nullptr);
  ~StudioDocument() override;

  // --- project files; each throws InputError naming the file and what to do ---
  // A new, unsaved project on this video (its calibration and tracks are looked for beside it).
  void newFromVideo(const std::filesystem::path& video);
  void open(const std::filesystem::path& project_file);
  // Writes the project atomically (and the rig, if it was edited) to `path`; the document's file
  // becomes `path`. Paths in the file are relative to its folder where they lie beneath it.
  void saveAs(const std::filesystem::path& path);
  void save();   // saveAs(file()); precondition: hasFile()
  void close();  // back to no project

  bool hasProject() const { return has_project_; }
  bool hasFile() const { return !project_.file.empty(); }
  const std::filesystem::path& file() const { return project_.file; }
  const pipeline::Project& project() const { return project_; }
  bool isModified() const { return modified_; }
  // "shoot one" or the video's name; for the window title.
  QString displayName() const;
  // Every edit, undoable; cleared when a project is opened, made or closed.
  QUndoStack* undoStack() const { return undo_; }

  // --- recovery (nothing lost) ---
  // While a saved project has unsaved edits, the document writes them every 30 s and after every
  // edit (undo and redo included) to a recovery project beside it (.NAME.recovery.json, with its
  // corrections in .NAME.recovery-corrections.csv and an edited rig in .NAME.recovery-rig.json;
  // each written atomically). Save and close remove them. After a crash or kill, open() finds
  // them: hasNewerRecovery(file) says whether one is newer than the project file, and
  // restoreRecovery() loads it over the opened project (modified, with the corrections re-applied
  // to the tracks). The expression times, hand markers and threshold are kept with the
  // calibration, not the project, and are not recovered.
  // A project never saved (newFromVideo) is recovered too, once it has an edit: its recovery
  // files are .unsaved-VIDEOSTEM.recovery.json (and -corrections.csv, -rig.json) in
  // unsavedRecoveryFolder() (ILME_RECOVERY_DIR, else the user's data folder, "recovery"); the
  // next start without a project finds the newest (newestUnsavedRecovery) and restoreUnsaved()
  // loads it as a new, modified project again. Saving or closing removes the files.
  static std::filesystem::path recoveryPath(const std::filesystem::path& project_file);
  static std::filesystem::path unsavedRecoveryFolder();
  static std::optional<std::filesystem::path> newestUnsavedRecovery();
  static void discardUnsavedRecovery(const std::filesystem::path& recovery_file);
  void restoreUnsaved(const std::filesystem::path& recovery_file);  // throws InputError
  static bool hasNewerRecovery(const std::filesystem::path& project_file);
  void writeRecovery();    // now; nothing without a file or without unsaved edits
  void restoreRecovery();  // precondition: hasFile(); throws InputError for a damaged one
  void discardRecovery();  // removes the recovery files of the current project

  // --- the video ---
  const media::VideoInfo& videoInfo() const { return video_info_; }
  const std::vector<std::int64_t>& frameTimesMs() const { return frame_times_ms_; }
  // The frame shown at the cursor (colour and luma; decoded once per cursor move).
  const media::VideoFrame& currentFrame();
  QImage currentImage();  // the same as an RGB image

  // --- the cursor (ms on the video's time base, snapped to the frame shown then) ---
  std::int64_t timeMs() const { return time_ms_; }
  void setTimeMs(std::int64_t time_ms);
  std::int64_t durationMs() const;
  std::size_t frameIndexAt(std::int64_t time_ms) const;

  // --- calibration ---
  // The times chosen for neutral, min and max (ms), by markers::Expression. They are stored with
  // the calibration (Calibrate), not in the project file.
  const std::array<std::int64_t, 3>& expressionTimesMs() const { return expression_times_ms_; }
  void setExpressionTimeMs(markers::Expression expression, std::int64_t time_ms);
  const markers::DetectorOptions& detectorOptions() const { return detector_; }
  void setDetectorOptions(const markers::DetectorOptions& options);
  // Marker positions the user gave by hand per expression (displayed-image pixels), used by the
  // next Calibrate for markers the detector misses there.
  const markers::HandMarkers& handMarkers() const { return hand_; }
  void setHandMarker(markers::Expression expression, const std::string& marker, double x_px,
                     double y_px);
  void clearHandMarkers(markers::Expression expression);
  const std::optional<markers::Calibration>& calibration() const { return calibration_; }
  // Stores a calibration made from this video: writes it to the project's calibration path
  // (atomically; the project file is unchanged), forgets tracks made with another calibration.
  void setCalibration(const markers::Calibration& calibration);
  std::filesystem::path calibrationPath() const { return project_.calibration; }

  // --- tracks ---
  const Clip& tracks() const { return tracks_; }
  bool hasTracks() const { return !tracks_.empty(); }
  const std::optional<markers::TrackSummary>& trackSummary() const { return track_summary_; }
  void setTracks(const Clip& tracks, const markers::TrackSummary& summary);
  std::filesystem::path tracksPath() const;
  // The project's tracker settings (its `tracking`, docs/tracking.md "Tuning"): what Track and
  // `ilme process` both use. Throws InputError for an unknown name or a value out of range.
  const pipeline::TrackingSettings& trackingSettings() const { return project_.tracking; }
  void setTrackingSettings(const pipeline::TrackingSettings& settings);
  markers::TrackVideoOptions trackVideoOptions() const;

  // --- corrections (markers/corrections.hpp) ---
  const markers::Corrections& corrections() const { return corrections_; }
  // Sets these marker-frames (a position, or hidden) as one undoable step named `what` and
  // re-tracks each corrected marker from them at once (applyCorrections, then gap filling as the
  // tracker settings say), so tracks, plots and preview follow. Throws InputError without tracks
  // or calibration, or for a marker the layout lacks or a frame beyond the tracks.
  void correct(const std::vector<markers::Correction>& fixes, const QString& what = {});
  // Removes the correction of that marker-frame (undoable) and re-tracks the marker from the frame
  // before it, so the tracker's own result comes back there; false when there was none.
  bool removeCorrection(std::int64_t frame, const std::string& marker);
  // Where Save writes the corrections: the project's `sources.corrections`, else corrections.csv
  // beside the project.
  std::filesystem::path correctionsPath() const;
  // Why the project's corrections file could not be read (file and line), empty when it could;
  // such a file is left as it is (Save does not overwrite it until a correction is made).
  const QString& correctionsProblem() const { return corrections_problem_; }
  // The detected blobs of a video frame (display order), for snapping a dragged marker and the
  // Track pane's hover; empty when the frame cannot be decoded.
  std::vector<markers::Candidate> candidatesAt(std::int64_t frame);
  // Keeps the clip's candidates as the tracking pass saw them (TrackVideoOptions::keep_candidates;
  // frame i at [i]), so every later re-track (a drag) and candidatesAt read memory instead of
  // decoding the video. Forgotten with the calibration and the project.
  void keepCandidates(std::vector<markers::FrameCandidates> frames);
  // The kept candidates, or nullptr when the clip was not tracked in this session.
  const std::vector<markers::FrameCandidates>* keptCandidates() const;

  // The review list (suspects.hpp) of the current tracks, sorted by time; recomputed when they
  // change.
  const std::vector<SuspectSpan>& suspects();

  // --- filters (the project's marker smoothing) ---
  const pipeline::MarkerFilterSettings& filterSettings() const { return project_.filters; }
  void setFilterSettings(const pipeline::MarkerFilterSettings& settings);
  // The tracks after the project's smoothing (pixels); empty without tracks.
  const Clip& smoothedTracks();
  // Smoothed and normalized to the calibration (filters/face_normalize.hpp); empty without
  // tracks and calibration.
  const Clip& face();

  // --- head (from the sensor logs, HeadLoader) ---
  // yaw_deg, pitch_deg, roll_deg on the video's time base; empty without sensor logs.
  const Clip& head() const { return head_; }
  void setHead(const Clip& head);

  // --- rig ---
  const rig::RigProfile& rig() const { return rig_; }
  std::filesystem::path rigPath() const;  // the file the rig is saved to
  void setBoneScale(const std::string& bone, glm::dvec2 scale);
  void saveRig();  // writes the rig to rigPath() (atomically)
  // The rig mapping's bone channels (rig/mapping.hpp) on the tracks' times, head bones from head()
  // (at rest without it); empty without face.
  const Clip& bones();
  // One take "studio" of the bones as the runtime plays it; nullptr without bones.
  const runtime::Animation* animation();

  // --- the animator's character (File > Load character; the project's `character`) ---
  // The loaded character, or nullptr: the default head as the rig drives it.
  const character::LoadedCharacter* character() const { return character_.get(); }
  // Loads a character file (character/import.hpp) or "default" (the default head with its ARKit
  // morphs) and makes it the project's, as one undoable edit; an empty path goes back to no
  // character. Throws InputError naming the file, the document unchanged. What the importer left
  // out is in character()->notes. A rig whose own targets do not fit it is bound automatically
  // instead (problemText says why).
  void setCharacter(const std::filesystem::path& file);
  // The bindings onto the character: the rig's own targets, else the automatic ones (marked
  // `automatic`); empty without a character.
  const std::vector<rig::CharacterTarget>& characterTargets() const { return character_targets_; }
  // Replaces the bindings as one undoable edit named `what`; they become the rig's own targets
  // (Save writes the rig as version 2). Throws InputError for a target the character lacks or a
  // source the rig does not have, the bindings unchanged.
  void setCharacterTargets(const std::vector<rig::CharacterTarget>& targets, const QString& what);
  // The studio's take on the character (exporter::evaluateTake of animation()); nullptr without
  // a character or an animation, or when it cannot be evaluated (problemText says why).
  const exporter::CharacterTake* characterTake();

  // Why a frame or a derived clip could not be made (a damaged frame, a calibration whose min and
  // max show no motion for a marker, a rig naming a marker the layout lacks), with what to do;
  // empty when all is well. The clip is then empty and `problem` is emitted once.
  const QString& problemText() const { return problem_; }

  // --- takes and output (what Process all takes makes) ---
  // Replaces the project's takes with `cuts`: kept in the project file, or, when the project
  // names a cut list file (CSV or EDL), written into that file at once (atomically, in its own
  // format; undo puts its bytes back). Throws InputError naming the take when two overlap, a name
  // repeats or is empty, a take is empty or ends after the video, or the file's format cannot
  // hold a name. No takes at all is the project without a cut list (the file is left alone).
  void setTakes(const pipeline::CutList& cuts);
  // The folder Process all takes writes to, remembered in the project (`output`).
  void setOutputFolder(const std::filesystem::path& folder);
  // Goes up by one with every edit of what processing reads: the calibration, the tracks, the
  // tracker and smoothing settings, the rig and the takes. Results made at another version are
  // out of date.
  std::uint64_t inputsVersion() const { return inputs_version_; }

 signals:
  void projectChanged();  // a new project or video: everything changed
  void trackingSettingsChanged();
  void timeChanged(qint64 time_ms);
  void modifiedChanged(bool modified);
  void expressionTimesChanged();
  void detectorOptionsChanged();
  void handMarkersChanged();
  void calibrationChanged();
  void tracksChanged();
  void filtersChanged();  // smoothing settings: smoothed tracks, face, bones changed
  void rigChanged();      // bone scales: bones changed
  void headChanged();     // head rotation: bones changed
  void problem(const QString& text);
  void takesChanged();  // the cut list
  void correctionsChanged();
  void characterChanged();  // the character or its bindings

 private:
  void setModified(bool modified);
  void updateModified();
  void autosave();
  std::filesystem::path recoveryFile(const std::string& suffix) const;
  void reapplyCorrections();  // the corrections onto the tracks (after a restore)
  // Pushes one undoable edit: `redo` runs now and on redo, `undo` on undo. Consecutive edits with
  // the same merge_id (>= 0) within a second become one step (a dragged slider).
  void pushEdit(const QString& text, std::function<void()> undo, std::function<void()> redo,
                int merge_id = -1);
  void applyTracks(const Clip& tracks, const std::optional<markers::TrackSummary>& summary);
  void applyCalibration(const std::optional<markers::Calibration>& calibration);
  void applyTrackingSettings(const pipeline::TrackingSettings& settings);
  void applyFilterSettings(const pipeline::MarkerFilterSettings& settings);
  void applyBoneScale(const std::string& bone, glm::dvec2 scale);
  void applyTakes(const pipeline::CutList& inline_cuts,
                  const std::optional<std::filesystem::path>& cut_list_file);
  // The corrections, and the tracks' frames from `first` on replaced by `frames` (an undo step
  // keeps only the frames its re-track changed).
  void applyCorrectionState(const markers::Corrections& corrections, std::size_t first,
                            const std::vector<Frame>& frames);
  // The tracks with `corrections` (those of `markers` only) applied to the current tracks.
  Clip retracked(const markers::Corrections& corrections, const std::vector<std::string>& markers);
  void load(pipeline::Project project, bool modified);
  std::string loadBesideFiles();  // the problem with them, empty when none
  void loadRig();
  void invalidateDerived();
  // Runs `make`; an error becomes problemText() (emitted when new) and `make` leaves `out` empty.
  template <typename Make>
  void guarded(Make make);
  void applyCharacter(std::shared_ptr<const character::LoadedCharacter> character,
                      const std::filesystem::path& file,
                      const std::vector<rig::CharacterTarget>& targets);
  void applyCharacterTargets(const std::vector<rig::CharacterTarget>& targets);
  // The bindings of the current rig onto `character` (the rig's, else automatic ones).
  std::vector<rig::CharacterTarget> bindTo(const character::LoadedCharacter& character);

  pipeline::Project project_;
  bool has_project_ = false;
  bool modified_ = false;
  bool unsaved_ = false;  // modified apart from the undo stack (a new project, a saved rig path)
  QUndoStack* undo_ = nullptr;
  QObject* autosave_timer_ = nullptr;  // a QTimer: the 30 s autosave
  markers::Corrections corrections_;
  bool corrections_edited_ = false;  // since open: Save writes them
  QString corrections_problem_;
  std::unique_ptr<markers::CandidateSource> candidates_;               // kept, or decoded on demand
  std::shared_ptr<const std::vector<markers::FrameCandidates>> kept_;  // from the tracking pass
  bool rig_modified_ = false;

  std::unique_ptr<media::VideoSource> video_;
  media::VideoInfo video_info_;
  std::vector<std::int64_t> frame_times_ms_;
  std::optional<media::VideoFrame> frame_;  // the frame at the cursor, decoded lazily
  QImage image_;                            // the same as an image, converted lazily

  std::int64_t time_ms_ = 0;
  std::array<std::int64_t, 3> expression_times_ms_{};
  markers::DetectorOptions detector_;
  std::optional<markers::Calibration> calibration_;
  markers::HandMarkers hand_;
  Clip tracks_;
  std::optional<markers::TrackSummary> track_summary_;
  rig::RigProfile rig_;
  Clip head_;

  // Derived, computed on demand.
  const pipeline::FaceAnimation& animated();  // empty clips without tracks and calibration
  std::optional<Clip> smoothed_;              // without a calibration
  std::optional<std::vector<SuspectSpan>> suspects_;
  std::optional<pipeline::FaceAnimation> animated_;
  std::optional<runtime::Animation> animation_;
  QString problem_;
  std::uint64_t inputs_version_ = 0;
  std::shared_ptr<const character::LoadedCharacter> character_;
  std::vector<rig::CharacterTarget> character_targets_;
  std::uint64_t animation_builds_ = 0;  // animation() made anew
  std::uint64_t targets_version_ = 0;   // the character or its bindings changed
  std::optional<exporter::CharacterTake> character_take_;
  std::pair<std::uint64_t, std::uint64_t> character_take_at_{0, 0};
};

}  // namespace ilme::studio
