// The demo: the bundled default capture run through as much of the pipeline as exists.
//
// Today it renders the default synthetic capture (demoCaptureOptions: seed 2013, 20 s, 1280x720
// at 30 fps, sound and sensors) into DIR/capture and describes it. Later stages extend runDemo:
// each adds its step after the capture (detect, calibrate from the capture's calibration times,
// track, head, animation, export) and a line to the summary; the capture's truth lets each step
// report its own accuracy.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "ilme/model/progress.hpp"
#include "ilme/model/status.hpp"
#include "ilme/synth/capture.hpp"

namespace ilme::synth {

struct DemoOptions {
  std::filesystem::path folder = "ilme-demo";  // everything the demo writes goes here
  CaptureOptions capture = demoCaptureOptions();

  static CaptureOptions demoCaptureOptions();
  Status validate() const;
};

struct DemoSummary {
  std::filesystem::path folder;
  CaptureSummary capture;
  // One line per step for the command to print ("capture: ...", later "tracks: ...").
  std::vector<std::string> lines;
  // The files a user wants to open, relative paths under `folder`.
  std::vector<std::filesystem::path> results;
  std::string brief() const;
};

DemoSummary runDemo(const DemoOptions& options, const Progress& progress = {});

}  // namespace ilme::synth
