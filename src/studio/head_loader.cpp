#include "ilme/studio/head_loader.hpp"

#include <memory>

#include "ilme/media/audio_track.hpp"
#include "ilme/pipeline/process.hpp"
#include "ilme/studio/background_job.hpp"
#include "ilme/studio/studio_document.hpp"

namespace ilme::studio {

HeadLoader::HeadLoader(StudioDocument* document, QObject* parent)
    : QObject(parent), document_(document), job_(new BackgroundJob(this)) {
  connect(document_, &StudioDocument::projectChanged, this, &HeadLoader::estimate);
  connect(document_, &StudioDocument::calibrationChanged, this, &HeadLoader::estimate);
  connect(job_, &BackgroundJob::finished, this,
          [this](BackgroundJob::Outcome outcome, const QString& text) {
            if (again_) {
              again_ = false;
              estimate();
            } else if (outcome == BackgroundJob::Outcome::failed) {
              emit failed(text);
            }
          });
}

void HeadLoader::estimate() {
  if (job_->isRunning()) {
    again_ = true;
    job_->cancel();
    return;
  }
  const pipeline::Project project = document_->project();
  if (!document_->hasProject() || project.sources.sensors.empty() || !document_->calibration()) {
    return;
  }
  const markers::Calibration calibration = *document_->calibration();
  const bool has_audio = project.sources.audio || document_->videoInfo().has_audio;
  auto head = std::make_shared<std::optional<pipeline::ProjectHead>>();
  job_->start(
      "head",
      [project, calibration, has_audio, head](const Progress& progress) {
        std::optional<media::AudioTrack> audio;
        if (has_audio) {
          audio = media::AudioTrack::decode(project.sources.audio.value_or(project.sources.video),
                                            {}, progress);
        }
        *head = pipeline::estimateProjectHead(project, calibration, audio ? &*audio : nullptr,
                                              progress);
      },
      [this, head] {
        if (!*head) return;
        document_->setHead((*head)->head);
        // The summary's first clause; the rest is for `ilme head`'s log.
        const std::string brief = (*head)->summary.brief();
        QString text =
            "Head from the sensors: " + QString::fromStdString(brief.substr(0, brief.find(';')));
        if ((*head)->sync) {
          text += (*head)->sync->estimated ? ", synced by the taps" : ", synced by the offset";
        }
        // The device's own orientation, so a recording read wrongly shows at once.
        for (const sensors::ReferenceAgreement& r : (*head)->summary.references) {
          text += "; " + QString::fromStdString(r.headline());
        }
        status_ = text;
        cautions_.clear();
        for (const std::string& caution : (*head)->summary.cautions()) {
          QString sentence = QString::fromStdString(caution);
          if (!sentence.isEmpty()) sentence[0] = sentence[0].toUpper();
          cautions_ << sentence + ".";
        }
        emit message(text);
        emit cautionsChanged(cautions_);
      });
}

}  // namespace ilme::studio
