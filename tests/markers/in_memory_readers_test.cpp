// The detections and corrections CSV readers from memory: the same data as from the file, and
// messages that name the file as given.
#include <catch2/catch.hpp>
#include <fstream>

#include "ilme/markers/corrections.hpp"
#include "ilme/markers/detections_csv.hpp"
#include "ilme/markers/layout.hpp"
#include "ilme/model/status.hpp"
#include "test_support.hpp"

using namespace ilme;

TEST_CASE("detections read from memory are the detections of the file") {
  const std::string text =
      "frame,time_ms,x,y,area,box_width,box_height,box_angle_deg,mean_luma,peak_luma,elongation\n"
      "0,0,561.324,143.071,185,15.123,14.87,45,201.37,247,1.017\n"
      "0,0,459.87,159.52,178,14.9,14.6,12.529,198.4,245,1.021\n"
      "1,33,,,,,,,,,\n";
  test::TempDir dir;
  std::ofstream(dir / "d.csv") << text;
  const auto from_file = markers::readDetectionsCsv(dir / "d.csv");
  const auto from_text = markers::parseDetectionsCsv(text, "d.csv");
  REQUIRE(from_text.size() == 2);
  REQUIRE(from_file.size() == 2);
  CHECK(from_text[0].candidates.size() == 2);
  CHECK(from_text[0].candidates[1].x == from_file[0].candidates[1].x);
  CHECK(from_text[0].candidates[1].x == 459.87);
  CHECK(from_text[1].time_ms == 33);
  CHECK(from_text[1].candidates.empty());
  CHECK_THROWS_WITH(markers::parseDetectionsCsv("frame,time_ms\n0,0\n", "shoot/d.csv"),
                    Catch::Contains("shoot/d.csv"));
}

TEST_CASE("corrections read from memory are the corrections of the file") {
  const markers::MarkerLayout layout = markers::defaultMarkerLayout();
  const std::string marker = layout.markers.at(0).id;
  const std::string text =
      "frame,marker,x,y,state\n3," + marker + ",,,hidden\n12," + marker + ",639.75,471,found\n";
  test::TempDir dir;
  std::ofstream(dir / "c.csv") << text;
  const markers::Corrections from_file = markers::readCorrectionsCsv(dir / "c.csv", layout, 100);
  const markers::Corrections from_text = markers::parseCorrectionsCsv(text, "c.csv", layout, 100);
  CHECK(from_text.size() == from_file.size());
  CHECK(from_text.size() == 2);
  CHECK_THROWS_WITH(markers::parseCorrectionsCsv(text, "mine/c.csv", layout, 5),
                    Catch::Contains("mine/c.csv:3"));
}
