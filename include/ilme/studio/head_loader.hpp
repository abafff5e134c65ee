// HeadLoader: the project's head rotation from its sensor logs (pipeline::estimateProjectHead,
// the same step `ilme process` runs), estimated on a worker whenever a project with sensor logs
// has a calibration (the head is zeroed at its neutral time), and handed to the document, so the
// rig's head bones (the default rig's neck) move in the Map and Preview panes.
#pragma once

#include <QObject>
#include <QString>
#include <QStringList>

namespace ilme::studio {

class BackgroundJob;
class StudioDocument;

class HeadLoader : public QObject {
  Q_OBJECT
 public:
  explicit HeadLoader(StudioDocument* document, QObject* parent = nullptr);

  BackgroundJob* job() const { return job_; }
  // The head line of the last estimate ("Head from the sensors: ...") and, under it, the
  // summary's cautions (sensors::HeadSummary::cautions(): spans where the accelerometer or the
  // magnetometer was ignored), one plain sentence each; empty before an estimate.
  const QString& statusText() const { return status_; }
  const QStringList& cautions() const { return cautions_; }

 signals:
  void message(const QString& text);  // what was estimated, for the status bar
  void failed(const QString& text);   // why not, naming the file and what to do
  void cautionsChanged(const QStringList& cautions);

 private:
  void estimate();

  StudioDocument* document_;
  BackgroundJob* job_;
  QString status_;
  QStringList cautions_;
  bool again_ = false;  // the inputs changed while a job ran: estimate again when it ends
};

}  // namespace ilme::studio
