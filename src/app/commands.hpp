// One function per headless command, each in its own cmd_NAME.cpp. Add a command by writing its
// file, declaring it here and adding a row to the table in main.cpp.
#pragma once

#include <QStringList>

namespace ilme::app {

int runVersion(const QStringList& args);
int runCalibrate(const QStringList& args);
int runTrack(const QStringList& args);
int runHead(const QStringList& args);
int runDetect(const QStringList& args);
int runSynth(const QStringList& args);
int runDemo(const QStringList& args);
int runExport(const QStringList& args);
int runRender(const QStringList& args);
int runProcess(const QStringList& args);

}  // namespace ilme::app
