#include <QComboBox>
#include <QDoubleSpinBox>
#include <QSpinBox>
#include <QTabWidget>
#include <catch2/catch.hpp>
#include <cmath>

#include "ilme/rig/rig_profile.hpp"
#include "ilme/studio/control_stick_widget.hpp"
#include "ilme/studio/filter_pane.hpp"
#include "ilme/studio/frame_view.hpp"
#include "ilme/studio/map_pane.hpp"
#include "ilme/studio/plot_widget.hpp"
#include "ilme/studio/preview_pane.hpp"
#include "studio_fixture.hpp"

using namespace ilme;

namespace {

double maxDifference(const studio::PlotSeries& a, const studio::PlotSeries& b) {
  double most = 0.0;
  for (std::size_t i = 0; i < a.values.size(); ++i) {
    most = std::max(most, std::abs(a.values[i] - b.values[i]));
  }
  return most;
}

}  // namespace

TEST_CASE("the filter pane plots a marker channel raw against the project's smoothing") {
  test::TrackedStudio studio;
  studio::FilterPane& pane = *studio.window.filterPane();
  pane.setChannel("chin", "y");
  CHECK(pane.channel() == "chin.y");
  const auto& series = pane.plot()->series();
  REQUIRE(series.size() == 2);
  CHECK(series[0].values.size() == 90);
  const std::size_t c = studio.window.document()->tracks().channels().index("chin.y");
  CHECK(series[0].values[10] == studio.window.document()->tracks()[10].values[c]);
  CHECK(maxDifference(series[0], series[1]) > 0.0);  // One Euro by default
}

TEST_CASE("editing the smoothing in the filter pane changes the curve and the project") {
  test::TrackedStudio studio;
  studio::FilterPane& pane = *studio.window.filterPane();
  pane.setChannel("chin", "y");
  const studio::PlotSeries one_euro = pane.plot()->series()[1];
  pane.findChild<QComboBox*>("filterSmoothing")->setCurrentIndex(1);  // moving average
  pane.findChild<QSpinBox*>("filterWindow")->setValue(6);
  const pipeline::MarkerFilterSettings& settings = studio.window.document()->filterSettings();
  CHECK(settings.smoothing == pipeline::Smoothing::moving_average);
  CHECK(settings.moving_average_window == 6);
  CHECK(studio.window.document()->isModified());
  CHECK(maxDifference(one_euro, pane.plot()->series()[1]) > 0.1);
  pane.findChild<QComboBox*>("filterSmoothing")->setCurrentIndex(2);  // none
  CHECK(maxDifference(pane.plot()->series()[0], pane.plot()->series()[1]) == 0.0);
}

TEST_CASE("the map pane has one control stick per marker-driven bone, following the cursor") {
  test::TrackedStudio studio;
  studio::MapPane& pane = *studio.window.mapPane();
  std::size_t marker_bones = 0;
  for (const rig::RigBone& bone : studio.window.document()->rig().bones) {
    marker_bones += bone.isHead() ? 0 : 1;
  }
  CHECK(pane.sticks().size() == marker_bones);
  // The sticks live on the board the form promotes (ui/map_pane.ui), one per bone.
  auto* board = pane.findChild<studio::ControlStickBoard*>("sticks");
  REQUIRE(board != nullptr);
  CHECK(board->sticks().size() == marker_bones);
  for (studio::ControlStickWidget* stick : pane.sticks()) CHECK(stick->parentWidget() == board);
  studio::ControlStickWidget* jaw = pane.stick("jaw");
  REQUIRE(jaw != nullptr);
  studio.window.document()->setTimeMs(studio.capture.times_ms[0]);
  const glm::dvec2 at_neutral = jaw->stick().value();
  CHECK(std::abs(at_neutral.y) < 0.2);
  studio.window.document()->setTimeMs(studio.capture.times_ms[2]);
  CHECK(jaw->stick().value().y < at_neutral.y - 0.5);  // the chin goes down at the maximum
}

TEST_CASE("editing a bone scale in the map pane changes the mapped bone value") {
  test::TrackedStudio studio;
  studio::StudioDocument& doc = *studio.window.document();
  doc.setTimeMs(studio.capture.times_ms[2]);
  const std::size_t qx = doc.bones().channels().index("jaw.qx");
  const std::size_t frame = doc.frameIndexAt(doc.timeMs());
  const double before = doc.bones()[frame].values[qx];
  CHECK(before != 0.0);
  studio::ControlStickWidget* jaw = studio.window.mapPane()->stick("jaw");
  const double scale_y = jaw->scaleY()->value();
  jaw->scaleY()->setValue(scale_y / 2.0);
  CHECK(doc.rig().find("jaw")->scale.y == scale_y / 2.0);
  CHECK(doc.isModified());
  const double after = doc.bones()[frame].values[qx];
  CHECK(std::abs(after) < std::abs(before) * 0.6);
  CHECK(std::abs(after) > std::abs(before) * 0.4);
}

TEST_CASE("saving the rig writes a profile with the edited scale that the project names") {
  test::TrackedStudio studio;
  studio.window.mapPane()->stick("jaw")->scaleY()->setValue(9.5);
  REQUIRE(studio.window.saveProjectAs(studio.capture.project));
  const pipeline::Project saved = pipeline::loadProject(studio.capture.project);
  REQUIRE_FALSE(saved.rig.empty());
  CHECK(rig::readRigProfile(saved.rig).find("jaw")->scale.y == 9.5);
  studio::MainWindow reopened;
  REQUIRE(reopened.openProject(studio.capture.project));
  CHECK(reopened.mapPane()->stick("jaw")->scaleY()->value() == 9.5);
}

TEST_CASE("the filter plot zooms to the time around the cursor") {
  test::TrackedStudio studio;
  studio::FilterPane& pane = *studio.window.filterPane();
  pane.setChannel("chin", "y");
  studio.window.show();
  studio.window.panes()->setCurrentWidget(&pane);
  studio.window.document()->setTimeMs(2000);
  const QImage whole = pane.plot()->grab().toImage();
  pane.findChild<QComboBox*>("filterViewSpan")->setCurrentIndex(1);
  CHECK(pane.plot()->grab().toImage() != whole);
}

TEST_CASE("moving the cursor changes what every pane shows") {
  test::TrackedStudio studio;
  studio::MainWindow& window = studio.window;
  studio::StudioDocument& doc = *window.document();
  doc.setTimeMs(studio.capture.times_ms[0]);
  const QImage calibrate = window.calibratePane()->frameView()->image();
  const QImage track = window.trackPane()->frameView()->image();
  const glm::dvec2 jaw = window.mapPane()->stick("jaw")->stick().value();
  const QImage preview = window.previewPane()->image();
  doc.setTimeMs(studio.capture.times_ms[2]);
  CHECK(window.calibratePane()->frameView()->image() != calibrate);
  CHECK(window.trackPane()->frameView()->image() != track);
  CHECK(window.filterPane()->plot()->cursorMs() == doc.timeMs());
  CHECK(window.mapPane()->stick("jaw")->stick().value() != jaw);
  CHECK(window.previewPane()->image() != preview);
}
