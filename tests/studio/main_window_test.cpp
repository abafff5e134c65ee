#include <QApplication>
#include <QTabWidget>
#include <catch2/catch.hpp>

#include "ilme/studio/main_window.hpp"

namespace {

QApplication& app() {
  static int argc = 1;
  static char name[] = "test_studio";
  static char* argv[] = {name, nullptr};
  static QApplication application(argc, argv);
  return application;
}

}  // namespace

TEST_CASE("the studio window shows the panes in the order an animator works through them") {
  app();
  ilme::studio::MainWindow window;
  window.show();
  QTabWidget* panes = window.panes();
  REQUIRE(panes != nullptr);
  REQUIRE(panes->count() == 4);
  CHECK(panes->tabText(0) == "Calibrate");
  CHECK(panes->tabText(1) == "Track");
  CHECK(panes->tabText(2) == "Filter");
  CHECK(panes->tabText(3) == "Map");
  CHECK(window.findChild<QWidget*>("previewPane") != nullptr);
  CHECK(window.findChild<QWidget*>("timeline") != nullptr);
  const QImage shot = window.grab().toImage();
  CHECK(shot.width() > 0);
}
