#include "ilme/markers/identify.hpp"

#include <catch2/catch.hpp>

#include "ilme/markers/assignment.hpp"
#include "marker_fixtures.hpp"

using namespace ilme;
using namespace ilme::markers;
using ilme::test::placeFace;
using ilme::test::placement;

namespace {

// True when every marker i got candidate i (placeFace emits candidates in layout order), except
// the listed shifts: candidate index of marker i = i - (number of removed markers before i).
bool identityMapping(const Identification& id) {
  for (std::size_t i = 0; i < id.candidate_of_marker.size(); ++i) {
    if (id.candidate_of_marker[i] != i) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("minimum-cost assignment finds the optimum a greedy choice misses") {
  // Greedy row by row takes (0,0)=1 then (1,1)=10: total 11; the optimum is 2 + 3 = 5.
  const std::vector<double> cost = {1, 2,  9,  //
                                    3, 10, 9};
  const auto col = minCostAssignment(cost, 2, 3);
  CHECK(col[0] == 1);
  CHECK(col[1] == 0);
}

TEST_CASE("a similarity transform fitted to mirrored points maps them back exactly") {
  const Similarity2d truth = placement(250.0, 123.0, true, 400.0, 300.0);
  std::vector<Point2d> from = {{0, 0}, {1, 0.2}, {-0.3, 0.8}, {0.5, -0.4}};
  std::vector<Point2d> to;
  for (auto p : from) to.push_back(truth.apply(p));
  const Similarity2d fit = Similarity2d::fit(from, to, true);
  CHECK(fit.scale() == Approx(250.0));
  CHECK(fit.rotationDeg() == Approx(123.0));
  const Similarity2d back = fit.inverse();
  for (std::size_t i = 0; i < from.size(); ++i) {
    CHECK(back.apply(to[i]).x == Approx(from[i].x).margin(1e-9));
    CHECK(back.apply(to[i]).y == Approx(from[i].y).margin(1e-9));
  }
}

TEST_CASE("identification names every marker of an upright face") {
  const MarkerLayout layout = test::thesisLayout();
  const auto candidates = placeFace(layout, placement(300, 0, false, 640, 250), 0.04);
  const Identification id = identifyCandidates(layout, candidates);
  CHECK(id.complete());
  CHECK(identityMapping(id));
  CHECK(id.image_from_reference.scale() == Approx(300).epsilon(0.08));
}

TEST_CASE("identification works for a face lying sideways or upside down in the image") {
  const MarkerLayout layout = test::thesisLayout();
  for (double rotation : {90.0, -90.0, 180.0, 37.0, -143.0}) {
    INFO("rotation " << rotation);
    const auto candidates = placeFace(layout, placement(280, rotation, false, 640, 360), 0.04, 3);
    const Identification id = identifyCandidates(layout, candidates);
    CHECK(id.complete());
    CHECK(identityMapping(id));
    CHECK(id.image_from_reference.rotationDeg() == Approx(rotation).margin(6.0));
  }
}

TEST_CASE(
    "a mirrored face is identified when mirroring is allowed, and left and right swap when "
    "it is not") {
  const MarkerLayout layout = test::thesisLayout();
  const auto candidates = placeFace(layout, placement(300, 20, true, 640, 300), 0.03, 5);
  IdentifyOptions mirrored;
  mirrored.mirror = MirrorMode::yes;
  const Identification yes = identifyCandidates(layout, candidates, mirrored);
  CHECK(yes.complete());
  CHECK(identityMapping(yes));
  CHECK(yes.image_from_reference.mirrored);

  // A symmetric layout fits a mirrored face equally well unmirrored: then the actor's left and
  // right markers trade places (why the option exists).
  const Identification no = identifyCandidates(layout, candidates);
  CHECK(no.complete());
  CHECK(no.candidate_of_marker[layout.indexOf("brow_left_a")] == layout.indexOf("brow_right_a"));
  CHECK(no.candidate_of_marker[layout.indexOf("chin")] == layout.indexOf("chin"));
}

TEST_CASE("identification reports the one missing marker and names the rest") {
  const MarkerLayout layout = test::thesisLayout();
  auto candidates = placeFace(layout, placement(300, 75, false, 600, 400), 0.03, 11);
  const std::size_t lip = layout.indexOf("lip_lower");
  candidates.erase(candidates.begin() + static_cast<std::ptrdiff_t>(lip));
  const Identification id = identifyCandidates(layout, candidates);
  CHECK_FALSE(id.complete());
  REQUIRE(id.missingMarkers() == std::vector<std::size_t>{lip});
  for (std::size_t i = 0; i < layout.size(); ++i) {
    if (i == lip) continue;
    CHECK(id.candidate_of_marker[i] == (i < lip ? i : i - 1));
  }
}

TEST_CASE("teeth and a glint among the candidates are left over, not named") {
  const MarkerLayout layout = test::thesisLayout();
  const Similarity2d t = placement(300, 0, false, 640, 250);
  auto candidates = placeFace(layout, t, 0.03, 13);
  Candidate teeth;
  const Point2d between = t.apply({0.0, 0.69});
  teeth.x = between.x;
  teeth.y = between.y;
  teeth.area_px2 = 200;
  Candidate glint;
  glint.x = t.apply({0.35, -0.12}).x;
  glint.y = t.apply({0.35, -0.12}).y;
  glint.area_px2 = 30;
  candidates.push_back(teeth);
  candidates.push_back(glint);
  const Identification id = identifyCandidates(layout, candidates);
  CHECK(id.complete());
  CHECK(identityMapping(id));
  CHECK(id.extra_candidates == std::vector<std::size_t>{12, 13});
}

TEST_CASE("identification works for the fifteen-marker layout with three markers per brow") {
  const MarkerLayout layout = test::brows3Layout();
  REQUIRE(layout.size() == 15);
  auto candidates = placeFace(layout, placement(260, -35, false, 500, 380), 0.03, 17);
  SECTION("all markers") {
    const Identification id = identifyCandidates(layout, candidates);
    CHECK(id.complete());
    CHECK(identityMapping(id));
  }
  SECTION("one brow marker missing") {
    const std::size_t gone = layout.indexOf("brow_left_mid");
    candidates.erase(candidates.begin() + static_cast<std::ptrdiff_t>(gone));
    const Identification id = identifyCandidates(layout, candidates);
    CHECK(id.missingMarkers() == std::vector<std::size_t>{gone});
    CHECK(id.candidate_of_marker[layout.indexOf("brow_left_outer")] ==
          layout.indexOf("brow_left_outer") - 1);
  }
}

TEST_CASE("the thesis procedure names every marker given the face's up direction") {
  for (const MarkerLayout& layout : {test::thesisLayout(), test::brows3Layout()}) {
    for (double rotation : {0.0, 90.0, 200.0}) {
      INFO(layout.name << " rotation " << rotation);
      const Similarity2d t = placement(300, rotation, false, 640, 360);
      const auto candidates = placeFace(layout, t, 0.03, 19);
      IdentifyOptions options;
      options.method = IdentifyMethod::thesis;
      options.image_from_face = t;
      const Identification id = identifyCandidates(layout, candidates, options);
      CHECK(id.problem.empty());
      CHECK(id.complete());
      CHECK(identityMapping(id));
    }
  }
}

TEST_CASE(
    "the thesis procedure assumes an upright face unless told, and needs one point per "
    "marker") {
  const MarkerLayout layout = test::thesisLayout();
  IdentifyOptions options;
  options.method = IdentifyMethod::thesis;
  // Sideways face without its orientation: the upper/lower split goes wrong.
  const auto sideways = placeFace(layout, placement(300, 90, false, 640, 360), 0.0);
  CHECK_FALSE(identityMapping(identifyCandidates(layout, sideways, options)));
  auto upright = placeFace(layout, placement(300, 0, false, 640, 300), 0.02);
  upright.pop_back();
  const Identification id = identifyCandidates(layout, upright, options);
  CHECK_FALSE(id.complete());
  CHECK_THAT(id.problem, Catch::Contains("exactly 12 points, got 11"));
}

TEST_CASE("identification against a calibration's neutral follows a widely opened mouth") {
  const MarkerLayout layout = test::thesisLayout();
  const Similarity2d t = placement(300, 0, false, 640, 250);
  const auto neutral = centres(placeFace(layout, t, 0.02, 23));
  auto open = placeFace(layout, t, 0.02, 23);
  open[layout.indexOf("lip_lower")].y += 0.25 * 300;  // past the neutral chin's height
  open[layout.indexOf("chin")].y += 0.3 * 300;
  IdentifyOptions relative;
  relative.outlier_fraction = 0.9;
  relative.max_rotation_deg = 25;
  relative.min_scale = 0.75;
  relative.max_scale = 1.33;
  const Identification id = identifyPoints(layout, neutral, centres(open), relative);
  CHECK(id.complete());
  CHECK(identityMapping(id));
}
