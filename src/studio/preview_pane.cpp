#include "ilme/studio/preview_pane.hpp"

#include <QAudioOutput>
#include <QCheckBox>
#include <QLabel>
#include <QMediaPlayer>
#include <QMouseEvent>
#include <QPainter>
#include <QPushButton>
#include <QTemporaryDir>
#include <QTimer>
#include <QToolButton>
#include <QUrl>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "ilme/character/character.hpp"
#include "ilme/media/audio_track.hpp"
#include "ilme/model/track_states.hpp"
#include "ilme/preview/character_take.hpp"
#include "ilme/preview/head_renderer.hpp"
#include "ilme/studio/background_job.hpp"
#include "ilme/studio/frame_view.hpp"
#include "ilme/studio/studio_document.hpp"
#include "ui_preview_pane.h"

namespace ilme::studio {

namespace {

constexpr int kTickMs = 15;  // the preview's refresh while playing (~66 Hz)
// Playing longer than this without the player reporting a position near where it started means
// the audio is not playing: go on silently.
constexpr double kAudioStartLimitMs = 1500.0;
constexpr double kOrbitDegPerPx = 0.4;
constexpr double kPi = 3.14159265358979323846;
constexpr int kLargestSide = 1600;  // px; a larger view shows the image scaled up

double radians(double deg) { return deg * kPi / 180.0; }

}  // namespace

PreviewPane::PreviewPane(QWidget* parent)
    : QWidget(parent),
      ui_(std::make_unique<Ui::PreviewPane>()),
      timer_(new QTimer(this)),
      audio_job_(new BackgroundJob(this)) {
  ui_->setupUi(this);
  setObjectName("previewPane");
  view_ = ui_->previewImage;
  view_->setPlaceholder(tr("The animated head appears here."));
  view_->setToolTip(tr("Left drag orbits, middle drag pans, the wheel zooms; F frames the head"));
  view_->installEventFilter(this);
  play_ = ui_->playButton;
  play_->setShortcut(Qt::Key_Space);
  info_ = ui_->previewInfo;
  resize_timer_ = new QTimer(this);
  resize_timer_->setSingleShot(true);
  resize_timer_->setInterval(120);
  connect(resize_timer_, &QTimer::timeout, this, [this] {
    if (fixed_size_ || !renderer_) return;
    const int w = std::clamp(view_->width(), 16, kLargestSide);
    const int h = std::clamp(view_->height(), 16, kLargestSide);
    if (w == renderer_->options().width_px && h == renderer_->options().height_px) return;
    makeRenderer(w, h);
    render();
  });
  connect(ui_->cameraFront, &QToolButton::clicked, this, [this] { setView(View::front); });
  connect(ui_->cameraThreeQuarter, &QToolButton::clicked, this,
          [this] { setView(View::three_quarter); });
  connect(ui_->cameraSide, &QToolButton::clicked, this, [this] { setView(View::side); });
  connect(ui_->cameraFrame, &QToolButton::clicked, this, &PreviewPane::frameHead);
  connect(ui_->videoInset, &QCheckBox::toggled, this, &PreviewPane::render);
  connect(ui_->cameraFollow, &QCheckBox::toggled, this, [this](bool on) {
    if (on) frameHead();
  });
  timer_->setInterval(kTickMs);
  timer_->setTimerType(Qt::PreciseTimer);
  connect(timer_, &QTimer::timeout, this, &PreviewPane::tick);
  connect(play_, &QPushButton::clicked, this, [this] { playing_ ? pause() : play(); });
  makeRenderer(480, 480);
}

void PreviewPane::makeRenderer(int width_px, int height_px) {
  preview::RenderOptions view;
  view.width_px = width_px;
  view.height_px = height_px;
  try {
    const character::LoadedCharacter* character =
        document_ != nullptr ? document_->character() : nullptr;
    renderer_ = character != nullptr
                    ? std::make_unique<preview::HeadRenderer>(view, character->character,
                                                              preview::headBoneOf(*character))
                    : std::make_unique<preview::HeadRenderer>(view);
    bound_bones_.clear();
    if (!framed_) {
      frameHead();
    } else {
      applyCamera();
    }
  } catch (const std::exception& error) {
    renderer_.reset();
    view_->setPlaceholder(tr("The preview cannot render: %1").arg(error.what()));
  }
}

void PreviewPane::setRenderSize(int width_px, int height_px) {
  fixed_size_ = true;
  makeRenderer(width_px, height_px);
  render();
}

void PreviewPane::setDocument(StudioDocument* document) {
  document_ = document;
  connect(document_, &StudioDocument::timeChanged, this, &PreviewPane::render);
  // Another character: a renderer of its own, framed on its head.
  connect(document_, &StudioDocument::characterChanged, this, [this] {
    if (renderer_ == nullptr) return;
    const character::LoadedCharacter* character = document_->character();
    if (character != shown_character_) {
      shown_character_ = character;
      framed_ = false;
      makeRenderer(renderer_->options().width_px, renderer_->options().height_px);
      if (renderer_ == nullptr) return;
      // Framed on the head where the cursor's pose puts it, not where the rest pose has it.
      try {
        pose();
      } catch (const std::exception&) {
        renderer_->resetPose();
      }
      frameHead();  // renders
      return;
    }
    render();
  });
  for (auto signal : {&StudioDocument::projectChanged, &StudioDocument::tracksChanged,
                      &StudioDocument::calibrationChanged, &StudioDocument::filtersChanged,
                      &StudioDocument::rigChanged, &StudioDocument::headChanged}) {
    connect(document_, signal, this, &PreviewPane::render);
  }
  connect(document_, &StudioDocument::projectChanged, this, [this] {
    pause();
    if (player_ != nullptr) {
      delete player_;
      delete audio_output_;
      player_ = nullptr;
      audio_output_ = nullptr;
    }
    prepareAudio();
  });
  connect(audio_job_, &BackgroundJob::finished, this,
          [this](BackgroundJob::Outcome outcome, const QString& text) {
            if (prepare_again_) {
              prepare_again_ = false;
              prepareAudio();
            } else if (outcome == BackgroundJob::Outcome::failed) {
              audio_problem_ = text;
            }
          });
  render();
}

PreviewPane::~PreviewPane() = default;

// The camera on its orbit: yaw about the head's up axis, pitch above the face's level.
void PreviewPane::applyCamera() {
  if (!renderer_) return;
  const double yaw = radians(yaw_deg_);
  const double pitch = radians(pitch_deg_);
  const glm::dvec3 direction(std::sin(yaw) * std::cos(pitch), std::sin(pitch),
                             std::cos(yaw) * std::cos(pitch));
  renderer_->setCamera(target_m_ + distance_m_ * direction, target_m_, fov_deg_);
}

void PreviewPane::frameHead() {
  if (!renderer_) return;
  const auto [low, high] = renderer_->bounds();
  const double radius = std::max(0.02, 0.5 * glm::length(high - low));
  target_m_ = 0.5 * (low + high);
  // The sphere around the bounds fits the narrower of the two fields of view.
  const double aspect = static_cast<double>(renderer_->options().width_px) /
                        static_cast<double>(renderer_->options().height_px);
  const double half_v = radians(fov_deg_) / 2.0;
  const double half_h = std::atan(std::tan(half_v) * aspect);
  distance_m_ = radius / std::sin(std::min(half_v, half_h));
  framed_ = true;
  applyCamera();
  if (document_ != nullptr) render();
}

void PreviewPane::setView(View view) {
  switch (view) {
    case View::front:
      yaw_deg_ = 0.0;
      pitch_deg_ = 0.0;
      break;
    case View::three_quarter:
      yaw_deg_ = 40.0;
      pitch_deg_ = 8.0;
      break;
    case View::side:
      yaw_deg_ = 90.0;
      pitch_deg_ = 0.0;
      break;
  }
  frameHead();
}

void PreviewPane::orbit(double yaw_deg, double pitch_deg) {
  yaw_deg_ = std::remainder(yaw_deg_ + yaw_deg, 360.0);
  pitch_deg_ = std::clamp(pitch_deg_ + pitch_deg, -85.0, 85.0);
  applyCamera();
  render();
}

void PreviewPane::pan(double right_m, double up_m) {
  const double yaw = radians(yaw_deg_);
  const double pitch = radians(pitch_deg_);
  const glm::dvec3 right(std::cos(yaw), 0.0, -std::sin(yaw));
  const glm::dvec3 up(-std::sin(yaw) * std::sin(pitch), std::cos(pitch),
                      -std::cos(yaw) * std::sin(pitch));
  target_m_ += right_m * right + up_m * up;
  ui_->cameraFollow->setChecked(false);  // the user placed the head: hold it there
  applyCamera();
  render();
}

void PreviewPane::zoom(double factor) {
  if (!(factor > 0.0)) return;
  distance_m_ = std::clamp(distance_m_ / factor, 0.05, 10.0);
  applyCamera();
  render();
}

bool PreviewPane::eventFilter(QObject* watched, QEvent* event) {
  if (watched != view_) return QWidget::eventFilter(watched, event);
  switch (event->type()) {
    case QEvent::Resize:
      resize_timer_->start();
      break;
    case QEvent::MouseButtonPress: {
      auto* mouse = static_cast<QMouseEvent*>(event);
      drag_from_ = mouse->position();
      drag_button_ = mouse->button();
      return true;
    }
    case QEvent::MouseMove: {
      auto* mouse = static_cast<QMouseEvent*>(event);
      if (!drag_from_) return false;
      const QPointF delta = mouse->position() - *drag_from_;
      drag_from_ = mouse->position();
      if (drag_button_ == Qt::LeftButton) {
        orbit(-delta.x() * kOrbitDegPerPx, delta.y() * kOrbitDegPerPx);
      } else if (drag_button_ == Qt::MiddleButton) {
        // One pixel of the view at the target's distance.
        const double metres_per_px =
            2.0 * distance_m_ * std::tan(radians(fov_deg_) / 2.0) / std::max(1, view_->height());
        pan(-delta.x() * metres_per_px, delta.y() * metres_per_px);
      }
      return true;
    }
    case QEvent::MouseButtonRelease:
      drag_from_.reset();
      drag_button_ = Qt::NoButton;
      return true;
    case QEvent::Wheel: {
      auto* wheel = static_cast<QWheelEvent*>(event);
      zoom(std::pow(1.15, wheel->angleDelta().y() / 120.0));
      return true;
    }
    default:
      break;
  }
  return QWidget::eventFilter(watched, event);
}

// One render per call: pose at the cursor, draw, read back.
void PreviewPane::render() {
  if (!renderer_ || document_ == nullptr) return;
  try {
    pose();
  } catch (const std::exception& error) {
    renderer_->resetPose();
    const QString text = tr("The preview shows the rest pose: %1").arg(error.what());
    if (info_->text() != text) {
      info_->setText(text);
      emit message(text);
    }
  }
  const preview::RgbImage rgb = renderer_->render();
  ++renders_;
  image_ =
      QImage(rgb.rgb.data(), rgb.width, rgb.height, rgb.width * 3, QImage::Format_RGB888).copy();
  if (ui_->videoInset->isChecked()) drawVideoInset();
  view_->setImage(image_);
  // Follow the neck: the next frame aims at the head's centre as this one skinned it.
  if (ui_->cameraFollow->isChecked() && framed_) {
    const auto [low, high] = renderer_->bounds();
    const glm::dvec3 centre = 0.5 * (low + high);
    if (glm::length(centre - target_m_) > 1e-4) {
      target_m_ = centre;
      applyCamera();
    }
  }
}

// The video frame at the cursor with the tracked markers, in the preview's lower left corner (a
// third of its width).
void PreviewPane::drawVideoInset() {
  if (!document_->hasProject()) return;
  const QImage frame = document_->currentImage();
  if (frame.isNull()) return;
  const double width = image_.width() / 3.0;
  const double scale = width / frame.width();
  const QRectF target(6.0, image_.height() - frame.height() * scale - 6.0, width,
                      frame.height() * scale);
  QPainter painter(&image_);
  painter.setRenderHint(QPainter::SmoothPixmapTransform);
  painter.setRenderHint(QPainter::Antialiasing);
  painter.drawImage(target, frame);
  painter.setPen(QPen(QColor(200, 200, 200), 1.0));
  painter.drawRect(target);
  const Clip& tracks = document_->tracks();
  if (tracks.empty()) return;
  const auto index = tracks.indexAtOrBefore(document_->timeMs());
  if (!index) return;
  const Frame& f = tracks[*index];
  const std::size_t markers = tracks.channels().size() / 3;
  for (std::size_t m = 0; m < markers; ++m) {
    const ValueState state = markerState(f, m);
    painter.setPen(QPen(state == ValueState::observed       ? QColor(80, 230, 120)
                        : state == ValueState::interpolated ? QColor(240, 160, 40)
                                                            : QColor(230, 60, 60),
                        1.5));
    const QPointF at = target.topLeft() + QPointF(f.values[m * 3], f.values[m * 3 + 1]) * scale;
    painter.drawEllipse(at, 2.5, 2.5);
  }
}

void PreviewPane::pose() {
  if (document_->character() != nullptr) {
    poseCharacter();
    return;
  }
  const runtime::Animation* animation = document_->animation();
  if (animation == nullptr) {
    renderer_->resetPose();
    info_->setText(document_->hasProject()
                       ? tr("Rest pose: calibrate and track to animate the head.")
                       : QString());
    return;
  }
  std::vector<std::string> names;
  for (const runtime::BoneInfo& bone : animation->bones) names.push_back(bone.name);
  if (names != bound_bones_) {
    renderer_->bindBones(names);
    bound_bones_ = names;
  }
  const runtime::Take& take = animation->takes.front();
  runtime::Pose pose = runtime::makePose(*animation);
  runtime::sample(take, static_cast<double>(document_->timeMs() - take.start_ms), pose);
  std::vector<character::BonePose> bones(pose.bones.size());
  for (std::size_t b = 0; b < bones.size(); ++b) {
    bones[b].rotation = glm::dquat(pose.bones[b].rotation);
    bones[b].translation_m = glm::dvec3(pose.bones[b].translation);
  }
  renderer_->setPose(bones);
  if (!playing_) {
    info_->setText(tr("Pose at %1 s, %2 bones")
                       .arg(static_cast<double>(document_->timeMs()) / 1000.0, 0, 'f', 3)
                       .arg(bones.size()));
  }
}

// The character's bindings evaluated on the studio's take (StudioDocument::characterTake), at the
// cursor: its bones and morph weights.
void PreviewPane::poseCharacter() {
  const character::LoadedCharacter& character = *document_->character();
  const std::vector<std::string> names = character.boneNames();
  if (names != bound_bones_) {
    renderer_->bindBones(names);
    bound_bones_ = names;
  }
  const exporter::CharacterTake* take = document_->characterTake();
  if (take == nullptr) {
    renderer_->resetPose();
    renderer_->setMorphWeights({});
    info_->setText(document_->hasProject()
                       ? tr("Rest pose: calibrate and track to animate %1.")
                             .arg(QString::fromStdString(character.path.filename().string()))
                       : QString());
    return;
  }
  const std::int64_t start_ms = document_->animation()->takes.front().start_ms;
  const preview::CharacterFrame frame = preview::characterFrameAt(
      character.character.skeleton, *take, static_cast<double>(document_->timeMs() - start_ms));
  renderer_->setPose(frame.bones);
  renderer_->setMorphWeights(frame.weights);
  if (!playing_) {
    info_->setText(tr("Pose at %1 s, %2 bones and %3 morph targets driven")
                       .arg(static_cast<double>(document_->timeMs()) / 1000.0, 0, 'f', 3)
                       .arg(take->bones.size())
                       .arg(take->morphs.size()));
  }
}

// The recording's audio decoded by the media layer into a WAV of our own: every Qt Multimedia
// backend plays PCM WAV, while a phone's AAC needs a codec plugin that may be missing.
void PreviewPane::prepareAudio() {
  audio_wav_.clear();
  audio_problem_.clear();
  if (audio_job_->isRunning()) {
    prepare_again_ = true;
    audio_job_->cancel();
    return;
  }
  const pipeline::Project& project = document_->project();
  if (!document_->hasProject()) return;
  if (!project.sources.audio && !document_->videoInfo().has_audio) {
    audio_problem_ = "the recording has no audio track";
    return;
  }
  if (!audio_dir_ || !audio_dir_->isValid()) audio_dir_ = std::make_unique<QTemporaryDir>();
  const QString wav = audio_dir_->filePath(QString("preview-%1.wav").arg(++audio_files_));
  const auto source = project.sources.audio.value_or(project.sources.video);
  audio_job_->start(
      "audio",
      [source, wav](const Progress& progress) {
        media::AudioTrack::decode(source, {}, progress).writeWav(wav.toStdString());
      },
      [this, wav] { audio_wav_ = wav; });
}

void PreviewPane::startAudio() {
  silent_ = false;
  audio_synced_ = false;
  if (audio_wav_.isEmpty()) {
    silent_ = true;
    emit message(
        audio_problem_.isEmpty()
            ? tr("The audio is still being prepared: this play is silent")
            : tr("Audio cannot play (%1): the preview plays silently").arg(audio_problem_));
    return;
  }
  if (player_ == nullptr) {
    player_ = new QMediaPlayer(this);
    audio_output_ = new QAudioOutput(this);
    player_->setAudioOutput(audio_output_);
    connect(player_, &QMediaPlayer::errorOccurred, this,
            [this](QMediaPlayer::Error, const QString& text) {
              if (silent_) return;
              silent_ = true;
              silent_time_ms_ = clock_.timeMs();
              if (playing_) info_->setText(tr("Playing (silent: the sound output refused)"));
              emit message(tr("Audio cannot play (%1): the preview plays silently; check the "
                              "sound output and the file")
                               .arg(text));
            });
    player_->setSource(QUrl::fromLocalFile(audio_wav_));
  }
  player_->setPosition(static_cast<qint64>(std::llround(requested_ms_)));
  player_->play();
}

void PreviewPane::play() {
  if (playing_ || !document_->hasProject()) return;
  if (document_->timeMs() >= document_->durationMs()) document_->setTimeMs(0);
  requested_ms_ = static_cast<double>(document_->timeMs());
  silent_time_ms_ = requested_ms_;
  clock_.start(requested_ms_);
  playing_ = true;
  startAudio();
  play_->setText(tr("Pause"));
  info_->setText(silent_ ? tr("Playing (silent)") : tr("Playing"));
  if (stale_check_) {
    const QString stale = stale_check_();
    if (!stale.isEmpty()) {
      emit message(tr("Playing the current settings; the processed files are out of date (%1): "
                      "Process all takes before exporting")
                       .arg(stale));
    }
  }
  elapsed_.start();
  timer_->start();
}

void PreviewPane::pause() {
  if (!playing_) return;
  playing_ = false;
  timer_->stop();
  if (player_ != nullptr) player_->pause();
  play_->setText(tr("Play"));
  info_->setText(tr("Paused"));
}

void PreviewPane::tick() {
  const double elapsed_ms = static_cast<double>(elapsed_.nsecsElapsed()) / 1e6;
  elapsed_.restart();
  double time_ms = 0.0;
  if (silent_ || player_ == nullptr) {
    silent_time_ms_ += elapsed_ms;
    time_ms = silent_time_ms_;
  } else {
    const auto position_ms = static_cast<double>(player_->position());
    // Until the player reports positions from where it was asked to start, run on the clock.
    if (!audio_synced_ && std::abs(position_ms - requested_ms_) < 400.0 && position_ms > 0.0) {
      audio_synced_ = true;
    }
    time_ms = clock_.update(audio_synced_ ? position_ms : clock_.timeMs() + elapsed_ms, elapsed_ms);
  }
  document_->setTimeMs(std::llround(time_ms));
  if (time_ms >= static_cast<double>(document_->durationMs())) pause();
}

}  // namespace ilme::studio
