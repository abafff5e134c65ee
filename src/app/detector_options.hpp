// The threshold options `ilme detect` and `ilme calibrate` share (thesis §6), declared and read in
// one place so both commands offer the same names, defaults and help.
#pragma once

#include <QCommandLineParser>

#include "ilme/markers/detector.hpp"

namespace ilme::app {

// --block-size, --offset, --threshold, --min-area, --max-area, --roi, --thesis-centre.
void addDetectorOptions(QCommandLineParser& parser);
// Reads them; throws UsageError naming the option for a bad value.
markers::DetectorOptions detectorOptions(const QCommandLineParser& parser);

}  // namespace ilme::app
