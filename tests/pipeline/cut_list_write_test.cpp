// The cut list writers (the studio writes takes edited on the timeline back into the project's
// cut list file): what is written reads back as the same takes.
#include <catch2/catch.hpp>
#include <fstream>

#include "ilme/pipeline/cut_list.hpp"
#include "test_support.hpp"

using namespace ilme;
using namespace ilme::pipeline;
namespace fs = std::filesystem;

TEST_CASE("a cut list written as CSV reads back as the same takes, to the millisecond") {
  test::TempDir dir;
  const CutList cuts{{{"intro", 1234, 5678}, {"second take", 6000, 9001}, {"b", 12, 800}}};
  const fs::path file = dir / "cuts.csv";
  writeCutList(cuts, file, 25.0);
  const CutList back = readCutList(file, 25.0);
  REQUIRE(back.takes.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(back.takes[i].name == cuts.takes[i].name);
    CHECK(back.takes[i].start_ms == cuts.takes[i].start_ms);
    CHECK(back.takes[i].end_ms == cuts.takes[i].end_ms);
  }
  CHECK(cutListToCsv(cuts, "x") ==
        "name,start,end\nintro,1.234,5.678\nsecond take,6,9.001\nb,0.012,0.8\n");
}

TEST_CASE("a cut list written into an EDL stays an EDL and reads back frame for frame") {
  test::TempDir dir;
  const fs::path file = dir / "edit.txt";  // an EDL by its content, not its name
  test::writeText(file,
                  "TITLE: shoot\nFCM: NON-DROP FRAME\n\n001  AX       V     C        00:00:01:00 "
                  "00:00:03:00 00:00:00:00 00:00:02:00\n* FROM CLIP NAME: old\n");
  REQUIRE(readCutList(file, 25.0).takes.front().name == "old");
  // Frame-aligned at 25 fps (40 ms a frame), and one time between frames (1010 ms: frame 25.25).
  const CutList cuts{{{"one", 2000, 4040}, {"two", 61000, 62520}, {"three", 70010, 71000}}};
  writeCutList(cuts, file, 25.0);
  const std::string text = test::readText(file);
  CHECK(text.rfind("TITLE: ", 0) == 0);
  CHECK(text.find("001  AX       V     C        00:00:02:00 00:00:04:01 00:00:00:00 00:00:02:01") !=
        std::string::npos);
  CHECK(text.find("00:01:01:00 00:01:02:13") != std::string::npos);  // 62.52 s = 62 s + 13 frames
  const CutList back = readCutList(file, 25.0);
  REQUIRE(back.takes.size() == 3);
  CHECK(back.takes[0].name == "one");
  CHECK(back.takes[0].start_ms == 2000);
  CHECK(back.takes[0].end_ms == 4040);
  CHECK(back.takes[1].name == "two");
  CHECK(back.takes[1].start_ms == 61000);
  CHECK(back.takes[1].end_ms == 62520);
  CHECK(back.takes[2].start_ms == 70000);  // the nearest frame
  CHECK(msToTimecode(3600000 + 59 * 60000 + 59000 + 960, 25.0) == "01:59:59:24");
}

TEST_CASE("a take a CSV cut list cannot hold is refused and the file stays as it was") {
  test::TempDir dir;
  const fs::path file = dir / "cuts.csv";
  test::writeText(file, "name,start,end\nkeep,0,1\n");
  CHECK_THROWS_WITH(writeCutList(CutList{{{"a, b", 0, 1000}}}, file, 25.0),
                    Catch::Contains("take 'a, b'") && Catch::Contains("rename"));
  CHECK_THROWS_WITH(writeCutList(CutList{{{"a", 0, 1000}, {"b", 500, 2000}}}, file, 25.0),
                    Catch::Contains("overlap"));
  CHECK(test::readText(file) == "name,start,end\nkeep,0,1\n");
  CHECK_THROWS_WITH(cutListToEdl(CutList{{{"a", 0, 1000}}}, 0.0, "t", "e.edl"),
                    Catch::Contains("frame rate"));
}
