#include <catch2/catch.hpp>

#include "ilme/model/clip_csv.hpp"
#include "ilme/pipeline/process.hpp"

using namespace ilme;

namespace {

// One marker jittering +-1 px around x = 100 with a constant area.
Clip jitteringTracks() {
  Clip tracks(tracksLayout({"chin"}));
  for (int i = 0; i < 40; ++i) {
    Frame frame(i * 40, 3);
    frame.set(0, 100.0 + (i % 2 == 0 ? 1.0 : -1.0));
    frame.set(1, 50.0);
    frame.set(2, 30.0 + (i % 2));
    tracks.append(frame);
  }
  return tracks;
}

}  // namespace

TEST_CASE("the project's marker smoothing smooths positions and leaves areas alone") {
  const Clip tracks = jitteringTracks();
  for (pipeline::Smoothing smoothing :
       {pipeline::Smoothing::one_euro, pipeline::Smoothing::moving_average}) {
    INFO(pipeline::toString(smoothing));
    pipeline::MarkerFilterSettings settings;
    settings.smoothing = smoothing;
    const auto filter = pipeline::markerSmoothingFilter(settings, tracks.channels());
    REQUIRE(filter != nullptr);
    Clip chain = tracks;
    chain.addFilter(filter);
    const Clip smoothed = chain.filter();
    CHECK(std::abs(smoothed[20].values[0] - 100.0) < 0.7);
    CHECK(smoothed[20].values[2] == tracks[20].values[2]);
  }
}

TEST_CASE("the project's smoothing 'none' is no filter") {
  pipeline::MarkerFilterSettings settings;
  settings.smoothing = pipeline::Smoothing::none;
  CHECK(pipeline::markerSmoothingFilter(settings, jitteringTracks().channels()) == nullptr);
}

TEST_CASE("a project without sensor logs has no head rotation") {
  pipeline::Project project;
  project.sources.video = "capture.mp4";
  CHECK_FALSE(pipeline::estimateProjectHead(project, markers::Calibration{}, nullptr).has_value());
}
