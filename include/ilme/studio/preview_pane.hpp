// PreviewPane (thesis §11): the default head animated by the project's bones at the cursor (or
// the project's own character, StudioDocument::character, through its bindings),
// rendered offscreen by preview::HeadRenderer and painted as an image (no native embedding, so it
// works under any Qt platform, tests included), once per cursor move or playback tick, at the
// size of the view (no letterbox). The pose is the runtime's sample of the studio's take
// (StudioDocument::animation), as a game would play it. The layout is ui/preview_pane.ui.
//
// The camera orbits a target: left drag orbits, middle drag pans, the wheel zooms; Front, ¾ and
// Side are presets; Frame head (F) fits the head's bounds in the view. With "Follow neck" the
// target follows the head's centre as the neck turns, so the head stays framed. "Video inset"
// draws the video frame with the tracked markers in a corner, to compare face and character.
//
// Play / Pause plays the recording's audio (decoded to a WAV in the background when the project
// opens) with Qt Multimedia and moves the cursor from a
// monotonic clock pulled gently toward the player's position (runtime::AudioClock): the player's
// position is coarse and jumps, the clock alone would drift. When the audio cannot play the
// preview plays silently on the monotonic clock and says so (`message`).
#pragma once

#include <QElapsedTimer>
#include <QImage>
#include <QPointF>
#include <QWidget>
#include <cstdint>
#include <functional>
#include <glm/vec3.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ilme/runtime/audio_clock.hpp"

class QAudioOutput;
class QLabel;
class QMediaPlayer;
class QPushButton;
class QTemporaryDir;
class QTimer;

namespace Ui {
class PreviewPane;
}

namespace ilme::preview {
class HeadRenderer;
}

namespace ilme::studio {

class BackgroundJob;
class FrameView;
class StudioDocument;

class PreviewPane : public QWidget {
  Q_OBJECT
 public:
  explicit PreviewPane(QWidget* parent = nullptr);
  ~PreviewPane() override;
  void setDocument(StudioDocument* document);  // once
  // Why the processed animation files are out of date (empty when they are not): Play says so.
  void setStaleCheck(std::function<QString()> check) { stale_check_ = std::move(check); }

  // The camera: orbit angles about the target (degrees; yaw 0 and pitch 0 look at the face from
  // the front), the distance (m) and the target (head frame, m).
  enum class View { front, three_quarter, side };
  void setView(View view);  // the preset's angles, then frameHead()
  void frameHead();         // the target at the head's centre, the distance fitting its bounds
  void orbit(double yaw_deg, double pitch_deg);  // by these angles
  void pan(double right_m, double up_m);         // the target in the view's plane
  void zoom(double factor);                      // the distance divided by `factor`
  double yawDeg() const { return yaw_deg_; }
  double pitchDeg() const { return pitch_deg_; }
  double distanceM() const { return distance_m_; }
  // Frames rendered since the pane was made (tests: one per cursor move).
  std::int64_t renderCount() const { return renders_; }
  // Renders at this size now instead of the view's (tests, screenshots).
  void setRenderSize(int width_px, int height_px);

  const QImage& image() const { return image_; }
  bool isPlaying() const { return playing_; }
  bool isSilent() const { return silent_; }               // playing without audio
  BackgroundJob* audioJob() const { return audio_job_; }  // decodes the audio for playback
  void play();
  void pause();

 signals:
  void message(const QString& text);  // for the status bar

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  void render();
  void pose();  // sets the renderer's pose at the cursor; throws for a model lacking a bone
  void poseCharacter();  // the same for the document's character
  void applyCamera();
  void drawVideoInset();
  void makeRenderer(int width_px, int height_px);
  void tick();
  void prepareAudio();
  void startAudio();

  StudioDocument* document_ = nullptr;
  std::unique_ptr<Ui::PreviewPane> ui_;
  FrameView* view_ = nullptr;
  QTimer* resize_timer_ = nullptr;
  std::function<QString()> stale_check_;
  double yaw_deg_ = 0.0;
  double pitch_deg_ = 0.0;
  double distance_m_ = 0.6;
  double fov_deg_ = 30.0;
  glm::dvec3 target_m_{0.0, 0.165, 0.0};
  bool framed_ = false;  // frameHead() ran on this renderer
  std::optional<QPointF> drag_from_;
  Qt::MouseButton drag_button_ = Qt::NoButton;
  std::int64_t renders_ = 0;
  bool fixed_size_ = false;
  QPushButton* play_ = nullptr;
  QLabel* info_ = nullptr;
  QTimer* timer_ = nullptr;
  std::unique_ptr<preview::HeadRenderer> renderer_;
  const void* shown_character_ = nullptr;  // the document's character the renderer draws
  std::vector<std::string> bound_bones_;   // the bones the renderer's pose slots are bound to
  QImage image_;

  BackgroundJob* audio_job_ = nullptr;
  std::unique_ptr<QTemporaryDir> audio_dir_;
  int audio_files_ = 0;
  QString audio_wav_;      // the project's audio as a WAV, once decoded
  QString audio_problem_;  // why there is none
  bool prepare_again_ = false;

  QMediaPlayer* player_ = nullptr;
  QAudioOutput* audio_output_ = nullptr;
  bool playing_ = false;
  bool silent_ = false;
  QElapsedTimer elapsed_;
  double silent_time_ms_ = 0.0;
  double requested_ms_ = 0.0;  // where playback started
  bool audio_synced_ = false;  // the player reports positions from where we asked it to start
  runtime::AudioClock clock_;
};

}  // namespace ilme::studio
