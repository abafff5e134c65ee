// The studio's preview pane at 640x480 as the user sees it while dragging the camera: one render
// per move with the read back, the image handed to the view and "Follow neck"'s bounds. Prints
// frames per second against the studio's goal of 60 (issue 15). Runs under the offscreen
// platform when QT_QPA_PLATFORM is not set.
#include <QApplication>
#include <chrono>
#include <cstdio>

#include "ilme/studio/preview_pane.hpp"
#include "ilme/studio/studio_document.hpp"

int main(int argc, char** argv) {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  ilme::studio::StudioDocument document;
  ilme::studio::PreviewPane pane;
  pane.setDocument(&document);
  pane.setRenderSize(640, 480);
  for (int f = 0; f < 10; ++f) pane.orbit(1.0, 0.0);  // warm up
  const int frames = 300;
  const std::int64_t before = pane.renderCount();
  const auto start = std::chrono::steady_clock::now();
  for (int f = 0; f < frames; ++f) pane.orbit(1.2, (f % 40 < 20) ? 0.5 : -0.5);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::int64_t rendered = pane.renderCount() - before;
  std::printf(
      "preview pane 640x480 orbiting (render, read back, image, follow-neck bounds): %.0f fps, "
      "%.2f ms a frame, %lld renders for %d moves (goal: 60 fps)\n",
      static_cast<double>(rendered) / seconds, seconds / static_cast<double>(rendered) * 1e3,
      static_cast<long long>(rendered), frames);
  return 0;
}
