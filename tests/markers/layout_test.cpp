#include "ilme/markers/layout.hpp"

#include <catch2/catch.hpp>

#include "test_support.hpp"

using namespace ilme;
using namespace ilme::markers;

TEST_CASE("the bundled thesis layout has the twelve markers of table 4.2") {
  const MarkerLayout layout = defaultMarkerLayout();
  CHECK(layout.name == "thesis-12");
  REQUIRE(layout.size() == 12);
  CHECK(layout.control_markers == std::vector<std::string>{"control"});
  CHECK(layout.markers[layout.indexOf("lip_lower")].region == FaceRegion::lower);
  CHECK(layout.markers[layout.indexOf("brow_left_a")].side == FaceSide::left);
  CHECK(layout.markers[layout.indexOf("brow_left_a")].neutral_x > 0);  // actor's left = +x
}

TEST_CASE("a layout written as JSON reads back the same") {
  const MarkerLayout layout = defaultMarkerLayout();
  const MarkerLayout back = parseMarkerLayout(markerLayoutToJson(layout), "round-trip");
  REQUIRE(back.ids() == layout.ids());
  CHECK(back.markers[3].neutral_x == layout.markers[3].neutral_x);
  CHECK(back.markers[7].region == layout.markers[7].region);
}

TEST_CASE("a layout whose control marker is not among its markers is refused by name") {
  MarkerLayout layout = defaultMarkerLayout();
  layout.control_markers = {"nose_tip"};
  const std::string json = markerLayoutToJson(layout);
  CHECK_THROWS_WITH(parseMarkerLayout(json, "mine.json"),
                    Catch::Contains("mine.json") && Catch::Contains("nose_tip"));
}

TEST_CASE("a layout with a duplicate marker id or a bad region is refused") {
  MarkerLayout layout = defaultMarkerLayout();
  layout.markers[1].id = layout.markers[0].id;
  CHECK_FALSE(layout.validate().isOk());
  CHECK_THROWS_WITH(parseMarkerLayout(R"({"format":"ilme-marker-layout","version":1,
      "control_markers":["a"],"markers":[{"id":"a","region":"middle","neutral":[0,0]}]})",
                                      "x.json"),
                    Catch::Contains("region"));
}

TEST_CASE("a file that is not a layout is refused with what was expected") {
  CHECK_THROWS_WITH(parseMarkerLayout("{\"format\":\"something-else\"}", "other.json"),
                    Catch::Contains("not a marker layout"));
  CHECK_THROWS_WITH(parseMarkerLayout("{not json", "broken.json"),
                    Catch::Contains("broken.json") && Catch::Contains("not valid JSON"));
  CHECK_THROWS_WITH(loadMarkerLayout("/nonexistent/layout.json"), Catch::Contains("no such"));
}

TEST_CASE("the bundled fifteen-marker layout has three markers per brow and two control markers") {
  const MarkerLayout layout = loadMarkerLayout(ilme::test::assets() / "layouts/brows3-15.json");
  CHECK(layout.name == "brows3-15");
  REQUIRE(layout.size() == 15);
  CHECK(layout.control_markers == std::vector<std::string>{"nose_bridge", "nose_tip"});
  int right_brow = 0;
  for (const auto& m : layout.markers) {
    if (m.id.rfind("brow_right", 0) == 0 && m.side == FaceSide::right) ++right_brow;
  }
  CHECK(right_brow == 3);
}
