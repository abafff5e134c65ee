// The studio: the Qt6 desktop application (calibration, tracking, filtering and preview panes
// over one in-process Clip/Frame model).
#pragma once

namespace ilme::studio {

// Creates the QApplication, shows the main window and runs the event loop; returns its exit code.
int runStudio(int argc, char** argv);

}  // namespace ilme::studio
