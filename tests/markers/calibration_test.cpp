#include "ilme/markers/calibration.hpp"

#include <catch2/catch.hpp>

#include "marker_fixtures.hpp"

using namespace ilme;
using namespace ilme::markers;
using ilme::test::placeFace;
using ilme::test::placement;

namespace {

// Candidates for the three expressions of a face placed by `t`: min pulls the markers toward the
// control marker, max pushes them out and opens the mouth.
CalibrationInput inputFor(const MarkerLayout& layout, const Similarity2d& t) {
  CalibrationInput input;
  input.layout = layout;
  input.video_width = 1280;
  input.video_height = 720;
  input.video_file = "capture.mp4";
  input.threshold_parameters = {{"block_size", 41}, {"offset", -40}};
  const auto neutral = placeFace(layout, t, 0.03, 31);
  for (Expression e : kExpressions) {
    auto& frame = input.frames[static_cast<std::size_t>(e)];
    frame.time_ms = 500 + 1000 * static_cast<int>(e);
    frame.candidates = neutral;
    const Point2d c{neutral[0].x, neutral[0].y};
    const Point2d control{t.tx, t.ty};
    for (std::size_t i = 0; i < layout.size(); ++i) {
      Candidate& cand = frame.candidates[i];
      const Point2d v = Point2d{cand.x, cand.y} - control;
      const double k = e == Expression::min ? 0.9 : e == Expression::max ? 1.12 : 1.0;
      Point2d p = control + k * v;
      if (e == Expression::max &&
          (layout.markers[i].id == "lip_lower" || layout.markers[i].id == "chin")) {
        p = p + t.applyVector({0.0, 0.18});
        cand.area_px2 = 35;
      }
      cand.x = p.x;
      cand.y = p.y;
    }
    (void)c;
  }
  return input;
}

}  // namespace

TEST_CASE("calibration identifies the three expressions and writes a file that reads back") {
  const MarkerLayout layout = test::thesisLayout();
  const Similarity2d t = placement(290, 90, false, 700, 360);  // a face lying sideways
  const CalibrationInput input = inputFor(layout, t);
  const Calibration c = calibrate(input);
  for (Expression e : kExpressions) {
    const auto& expected = input.frames[static_cast<std::size_t>(e)].candidates;
    for (std::size_t i = 0; i < layout.size(); ++i) {
      CHECK(c.marker(e, i).x == expected[i].x);
      CHECK(c.marker(e, i).y == expected[i].y);
      CHECK(c.marker(e, i).area_px2 == expected[i].area_px2);
    }
  }
  CHECK(c.image_from_face.rotationDeg() == Approx(90).margin(5));
  CHECK(c.faceScalePx() == Approx(290).epsilon(0.08));
  CHECK_FALSE(c.image_from_face.mirrored);

  test::TempDir dir;
  writeCalibration(c, dir / "calibration.json");
  const Calibration back = readCalibration(dir / "calibration.json");
  CHECK(back.layout.ids() == layout.ids());
  CHECK(back.video_width == 1280);
  CHECK(back.threshold_parameters.at("offset") == -40);
  CHECK(back.at(Expression::max).time_ms == 2500);
  CHECK(back.marker(Expression::max, 8).y == c.marker(Expression::max, 8).y);
  CHECK(back.image_from_face.rotationDeg() == Approx(c.image_from_face.rotationDeg()));
  CHECK(back.image_from_face.tx == Approx(c.image_from_face.tx));
}

TEST_CASE(
    "an expression showing too few markers is refused with the count, where they are and "
    "what to do") {
  const MarkerLayout layout = test::thesisLayout();
  CalibrationInput input = inputFor(layout, placement(290, 0, false, 640, 250));
  auto& max = input.frames[static_cast<std::size_t>(Expression::max)];
  max.time_ms = 3200;
  const std::size_t lip = layout.indexOf("lip_lower");
  max.candidates.erase(max.candidates.begin() + static_cast<std::ptrdiff_t>(lip));
  CHECK_THROWS_WITH(calibrate(input),
                    Catch::Contains("expression 'max' at 3.20 s shows 11 bright regions") &&
                        Catch::Contains("'thesis-12' needs 12") &&
                        Catch::Contains("regions at (") && Catch::Contains("lip_lower") &&
                        Catch::Contains("--max") && Catch::Contains("--markers"));

  SECTION("a marker given by hand completes the expression") {
    const CalibrationInput complete = inputFor(layout, placement(290, 0, false, 640, 250));
    const auto& full = complete.frames[static_cast<std::size_t>(Expression::max)].candidates;
    input.hand[Expression::max]["lip_lower"] = HandMarker{full[lip].x, full[lip].y, 33.0};
    const Calibration c = calibrate(input);
    CHECK(c.marker(Expression::max, lip).by_hand);
    CHECK(c.marker(Expression::max, lip).x == full[lip].x);
    CHECK(c.marker(Expression::max, lip).area_px2 == 33.0);
    CHECK_FALSE(c.marker(Expression::max, lip + 1).by_hand);
  }
}

TEST_CASE("hand-marker files name their expressions and markers") {
  const MarkerLayout layout = test::thesisLayout();
  const HandMarkers hand = parseHandMarkers(
      R"({"neutral": {"chin": [640.5, 530, 55]}, "max": {"lip_lower": [640, 500]}})", "hand.json",
      layout);
  CHECK(hand.at(Expression::neutral).at("chin").area_px2 == 55.0);
  CHECK_FALSE(hand.at(Expression::max).at("lip_lower").area_px2.has_value());
  CHECK_THROWS_WITH(parseHandMarkers(R"({"smile": {}})", "hand.json", layout),
                    Catch::Contains("hand.json") && Catch::Contains("smile"));
  CHECK_THROWS_WITH(parseHandMarkers(R"({"max": {"nose": [1, 2]}})", "hand.json", layout),
                    Catch::Contains("'nose' is not in the layout"));
}

TEST_CASE("a calibration file with a wrong marker count is refused with what is missing") {
  const MarkerLayout layout = test::thesisLayout();
  const Calibration c = calibrate(inputFor(layout, placement(290, 0, false, 640, 250)));
  std::string json = calibrationToJson(c);
  // Drop the chin from the neutral expression's list.
  Calibration broken = c;
  broken.at(Expression::neutral).markers.pop_back();
  // validate() refuses it before writing...
  test::TempDir dir;
  CHECK_THROWS_WITH(writeCalibration(broken, dir / "c.json"),
                    Catch::Contains("'neutral' has 11 markers"));
  // ...and the reader refuses a hand-edited file.
  const std::string chin = "\"id\": \"chin\"";
  const auto at = json.find(chin);
  REQUIRE(at != std::string::npos);
  const auto open = json.rfind('{', at), close = json.find('}', at);
  json.erase(open, close - open + 1);
  const auto comma = json.rfind(',', open);
  json.erase(comma, 1);
  CHECK_THROWS_WITH(parseCalibration(json, "calib.json"), Catch::Contains("calib.json") &&
                                                              Catch::Contains("lists 11 markers") &&
                                                              Catch::Contains("missing chin"));
}

TEST_CASE(
    "a calibration is refused for another layout, another video size or a time past the end") {
  const MarkerLayout layout = test::thesisLayout();
  const Calibration c = calibrate(inputFor(layout, placement(290, 0, false, 640, 250)));
  CHECK_NOTHROW(checkLayout(c, layout, "calib.json"));
  CHECK_THROWS_WITH(checkLayout(c, test::brows3Layout(), "calib.json"),
                    Catch::Contains("'thesis-12'") && Catch::Contains("'brows3-15'"));
  CHECK_NOTHROW(checkVideoSize(c, 1280, 720, "calib.json", "take.mp4"));
  CHECK_THROWS_WITH(checkVideoSize(c, 1920, 1080, "calib.json", "take.mp4"),
                    Catch::Contains("1280x720") && Catch::Contains("take.mp4 is 1920x1080"));
  CHECK_NOTHROW(checkExpressionTimes({0, 1000, 2000}, 2000, "take.mp4"));
  CHECK_THROWS_WITH(checkExpressionTimes({0, 1000, 9000}, 5000, "take.mp4"),
                    Catch::Contains("--max 9.00 s is beyond the end of take.mp4 (5.00 s)"));
  CHECK_THROWS_WITH(parseCalibration("{\"format\":\"ilme-marker-layout\"}", "x.json"),
                    Catch::Contains("not a calibration file"));
}

TEST_CASE("calibration works with the fifteen-marker layout and a mirrored camera") {
  const MarkerLayout layout = test::brows3Layout();
  CalibrateOptions options;
  options.identify.mirror = MirrorMode::yes;
  const Similarity2d t = placement(260, -20, true, 640, 300);
  const CalibrationInput input = inputFor(layout, t);
  const Calibration c = calibrate(input, options);
  CHECK(c.image_from_face.mirrored);
  const auto& max = input.frames[static_cast<std::size_t>(Expression::max)].candidates;
  for (std::size_t i = 0; i < layout.size(); ++i) CHECK(c.marker(Expression::max, i).x == max[i].x);
}
