#include "ilme/synth/demo.hpp"

#include <sstream>

#include "ilme/model/csv.hpp"

namespace ilme::synth {

CaptureOptions DemoOptions::demoCaptureOptions() {
  CaptureOptions capture;
  capture.seed = 2013;  // the thesis's year: a fixed, bundled performance
  capture.duration_s = 20.0;
  capture.width = 1280;
  capture.height = 720;
  capture.fps = 30.0;
  return capture;
}

Status DemoOptions::validate() const {
  if (folder.empty()) return Status::invalid("the demo folder must not be empty");
  return capture.validate();
}

std::string DemoSummary::brief() const {
  std::ostringstream out;
  for (const std::string& line : lines) out << line << '\n';
  out << "results in " << folder.string();
  return out.str();
}

DemoSummary runDemo(const DemoOptions& options, const Progress& progress) {
  throwIfInvalid(options.validate(), "demo");
  DemoSummary summary;
  summary.folder = options.folder;

  // Step 1: the capture (video with sound, sensor log, truth).
  summary.capture = generateCapture(options.capture, options.folder / "capture", progress);
  summary.lines.push_back("capture: " + summary.capture.brief());
  std::ostringstream calibration;
  calibration << "calibration expressions at";
  for (const CalibrationPose& pose : summary.capture.calibration) {
    calibration << ' ' << pose.name << ' ' << formatFixed(pose.time_s, 2) << " s";
  }
  calibration << "; sync taps at";
  for (double tap : summary.capture.tap_times_s) calibration << ' ' << formatFixed(tap, 2);
  calibration << " s";
  summary.lines.push_back(calibration.str());
  summary.results = {"capture/capture.mp4", "capture/sensors.csv", "capture/truth/markers.csv",
                     "capture/truth/capture.json"};

  // Later steps (detect, calibrate, track, head, animation, export) go here.
  return summary;
}

}  // namespace ilme::synth
