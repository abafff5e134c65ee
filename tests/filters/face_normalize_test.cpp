#include "ilme/filters/face_normalize.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <glm/geometric.hpp>

#include "ilme/model/clip_csv.hpp"

using namespace ilme;
using namespace ilme::filters;

namespace {

using Positions = std::map<std::string, glm::dvec2>;

// Calibration (image px, y down): control fixed at (100, 100); the chin 100 px below it at
// neutral, 10 px higher at min and (30, 40) px off at max (length 50); the left mouth corner
// 50 px right / 80 px down at neutral, moving -10 px and +20 px sideways.
FaceNormalizeOptions handOptions() {
  FaceNormalizeOptions options;
  options.calibration["control"] = {{100, 100}, {100, 100}, {100, 100}};
  options.calibration["chin"] = {{100, 200}, {100, 190}, {130, 240}};
  options.calibration["mouth_left"] = {{150, 180}, {140, 180}, {170, 180}};
  return options;
}

Clip tracks(const std::vector<Positions>& frames,
            const std::vector<std::string>& markers = {"control", "chin", "mouth_left"}) {
  Clip clip(tracksLayout(markers));
  std::int64_t t = 0;
  for (const auto& positions : frames) {
    Frame frame(t, clip.channelCount());
    t += 40;
    for (const auto& marker : markers) {
      const auto p = positions.at(marker);
      frame.set(clip.channels().index(marker + ".x"), p.x);
      frame.set(clip.channels().index(marker + ".y"), p.y);
      frame.set(clip.channels().index(marker + ".area"), 50.0);
    }
    clip.append(frame);
  }
  return clip;
}

glm::dvec2 at(const Clip& clip, std::size_t frame, const std::string& marker) {
  return {clip[frame].values[clip.channels().index(marker + ".x")],
          clip[frame].values[clip.channels().index(marker + ".y")]};
}

Clip normalized(Clip clip, FaceNormalizeOptions options) {
  clip.addFilter(std::make_shared<FaceNormalizeFilter>(std::move(options)));
  return clip.filter();
}

}  // namespace

TEST_CASE("face normalize matches hand-worked numbers with one length scale per marker") {
  // A shaken camera moved everything by (10, -5) px. Chin: d = (15, 120), minus neutral (0, 100)
  // = (15, 20), over 50 px, y flipped: (0.3, -0.4). Mouth corner: d = (60, 75), minus (50, 80) =
  // (10, -5), over 20 px: (0.5, 0.25).
  const Clip out = normalized(
      tracks({{{"control", {110, 95}}, {"chin", {125, 215}}, {"mouth_left", {170, 170}}}}),
      handOptions());
  CHECK(at(out, 0, "chin").x == Approx(0.3));
  CHECK(at(out, 0, "chin").y == Approx(-0.4));
  CHECK(at(out, 0, "mouth_left").x == Approx(0.5));
  CHECK(at(out, 0, "mouth_left").y == Approx(0.25));
  CHECK(at(out, 0, "control") == glm::dvec2(0.0));
  // Area is kept in px^2; states stay observed.
  CHECK(out[0].values[out.channels().index("chin.area")] == 50.0);
  CHECK(out[0].states[out.channels().index("chin.y")] == ValueState::observed);
}

TEST_CASE("face normalize per axis divides each axis by its own extent, floored") {
  // Chin scales: x max(0, 30, 0.25 * 50) = 30, y max(10, 40) = 40 -> (15/30, -20/40).
  // Mouth corner: x 20; y never moved, floored to 0.25 * 20 = 5 -> (10/20, 5/5).
  FaceNormalizeOptions options = handOptions();
  options.scale = FaceScale::per_axis;
  const Clip out = normalized(
      tracks({{{"control", {110, 95}}, {"chin", {125, 215}}, {"mouth_left", {170, 170}}}}),
      options);
  CHECK(at(out, 0, "chin").x == Approx(0.5));
  CHECK(at(out, 0, "chin").y == Approx(-0.5));
  CHECK(at(out, 0, "mouth_left").x == Approx(0.5));
  CHECK(at(out, 0, "mouth_left").y == Approx(1.0));
}

TEST_CASE("the neutral expression normalizes to zero and the extremes to length one") {
  const auto& c = handOptions().calibration;
  const Clip out = normalized(tracks({{{"control", c.at("control").neutral_px},
                                       {"chin", c.at("chin").neutral_px},
                                       {"mouth_left", c.at("mouth_left").neutral_px}},
                                      {{"control", c.at("control").max_px},
                                       {"chin", c.at("chin").max_px},
                                       {"mouth_left", c.at("mouth_left").max_px}}}),
                              handOptions());
  CHECK(at(out, 0, "chin").x == Approx(0.0).margin(1e-12));
  CHECK(at(out, 0, "chin").y == Approx(0.0).margin(1e-12));
  CHECK(glm::length(at(out, 1, "chin")) == Approx(1.0));
  CHECK(glm::length(at(out, 1, "mouth_left")) == Approx(1.0));
  CHECK(at(out, 1, "mouth_left").x == Approx(1.0));  // image right = actor's left = +x
}

TEST_CASE("two control markers cancel camera roll and distance that one control marker cannot") {
  FaceNormalizeOptions options = handOptions();
  options.calibration["forehead"] = {{100, 40}, {100, 40}, {100, 40}};
  const std::vector<std::string> markers = {"control", "forehead", "chin", "mouth_left"};
  const Positions face = {{"control", {100, 100}},
                          {"forehead", {100, 40}},
                          {"chin", {125, 215}},
                          {"mouth_left", {160, 175}}};
  // The same face seen with the camera rolled 90 degrees and twice as close, then shifted.
  Positions rolled;
  for (const auto& [id, p] : face) {
    const glm::dvec2 d = p - glm::dvec2(100, 100);
    rolled[id] = glm::dvec2(300, 50) + 2.0 * glm::dvec2(-d.y, d.x);
  }
  const Clip input = tracks({face, rolled}, markers);
  FaceNormalizeOptions two = options;
  two.control_markers = {"control", "forehead"};
  const Clip out_two = normalized(input, two);
  const Clip out_one = normalized(tracks({face, rolled}), handOptions());
  for (const char* marker : {"chin", "mouth_left"}) {
    INFO(marker);
    CHECK(at(out_two, 1, marker).x == Approx(at(out_two, 0, marker).x).margin(1e-9));
    CHECK(at(out_two, 1, marker).y == Approx(at(out_two, 0, marker).y).margin(1e-9));
    // With one control marker the rolled frame reads as a large, wrong expression.
    CHECK(glm::length(at(out_one, 1, marker) - at(out_one, 0, marker)) > 1.0);
  }
  // Unrolled frames agree between the two modes (the forehead did not move).
  CHECK(at(out_two, 0, "chin").x == Approx(at(out_one, 0, "chin").x));
  CHECK(at(out_two, 0, "chin").y == Approx(at(out_one, 0, "chin").y));
  // Chin: (25, 115) from the control, minus neutral (0, 100), over 50 px: (0.5, -0.3).
  CHECK(at(out_two, 0, "chin").x == Approx(0.5));
  CHECK(at(out_two, 0, "chin").y == Approx(-0.3));
}

TEST_CASE("a lost control marker makes every marker of that frame unreal") {
  Clip input = tracks({{{"control", {110, 95}}, {"chin", {125, 215}}, {"mouth_left", {170, 170}}},
                       {{"control", {110, 95}}, {"chin", {125, 215}}, {"mouth_left", {170, 170}}}});
  input.frameAt(0).states[input.channels().index("control.x")] = ValueState::lost;
  input.frameAt(0).states[input.channels().index("control.y")] = ValueState::lost;
  input.frameAt(1).states[input.channels().index("chin.x")] = ValueState::interpolated;
  input.frameAt(1).states[input.channels().index("chin.y")] = ValueState::interpolated;
  const Clip out = normalized(input, handOptions());
  const auto& layout = out.channels();
  CHECK(out[0].states[layout.index("chin.x")] == ValueState::lost);
  CHECK(out[0].states[layout.index("mouth_left.y")] == ValueState::lost);
  CHECK(at(out, 0, "chin").x == Approx(0.3));  // still computed: lost spans stay continuous
  CHECK(out[1].states[layout.index("chin.x")] == ValueState::interpolated);
  CHECK(out[1].states[layout.index("mouth_left.x")] == ValueState::observed);
}

TEST_CASE("face normalize refuses calibrations that do not fit the tracks, naming the marker") {
  SECTION("a tracked marker the calibration does not have") {
    FaceNormalizeOptions options = handOptions();
    options.calibration.erase("mouth_left");
    Clip input = tracks({{{"control", {110, 95}}, {"chin", {125, 215}}, {"mouth_left", {1, 1}}}});
    input.addFilter(std::make_shared<FaceNormalizeFilter>(options));
    CHECK_THROWS_WITH(input.filter(),
                      Catch::Contains("'mouth_left'") && Catch::Contains("same marker layout"));
  }
  SECTION("a marker that did not move in the calibration expressions") {
    FaceNormalizeOptions options = handOptions();
    options.calibration["chin"].min_px = options.calibration["chin"].neutral_px;
    options.calibration["chin"].max_px = options.calibration["chin"].neutral_px + glm::dvec2(1, 0);
    CHECK_THAT(options.validate().message(),
               Catch::Contains("'chin' moves only") && Catch::Contains("stronger expressions"));
    CHECK_THROWS_AS(FaceNormalizeFilter(options), InputError);
  }
  SECTION("no control marker in the calibration") {
    FaceNormalizeOptions options = handOptions();
    options.control_markers = {"nose"};
    CHECK_THAT(options.validate().message(), Catch::Contains("no control marker 'nose'"));
  }
  SECTION("a clip that is not a tracks clip") {
    Clip clip(ChannelLayout({"jaw.qw", "jaw.qx", "jaw.qy", "jaw.qz"}));
    clip.addFilter(std::make_shared<FaceNormalizeFilter>(handOptions()));
    CHECK_THROWS_AS(clip.filter(), InputError);
  }
}
