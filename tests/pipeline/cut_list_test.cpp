#include "ilme/pipeline/cut_list.hpp"

#include <catch2/catch.hpp>

#include "test_support.hpp"

using namespace ilme;
using namespace ilme::pipeline;

TEST_CASE("a CSV cut list gives takes in seconds as milliseconds, in file order") {
  const CutList list = parseCutListCsv("name,start,end\nhello,1.5,4.25\nbye,10,12.0005\n", "c.csv");
  REQUIRE(list.takes.size() == 2);
  CHECK(list.takes[0].name == "hello");
  CHECK(list.takes[0].start_ms == 1500);
  CHECK(list.takes[0].end_ms == 4250);
  CHECK(list.takes[1].end_ms == 12001);
}

TEST_CASE("overlapping takes are refused naming both") {
  CHECK_THROWS_WITH(parseCutListCsv("name,start,end\na,0,5\nb,4,8\n", "c.csv"),
                    Catch::Contains("'a' and 'b' overlap"));
}

TEST_CASE("a take that ends before it starts, a duplicate name or a bad time is refused") {
  CHECK_THROWS_WITH(parseCutListCsv("name,start,end\na,5,2\n", "c.csv"),
                    Catch::Contains("'a' ends"));
  CHECK_THROWS_WITH(parseCutListCsv("name,start,end\na,0,1\na,2,3\n", "c.csv"),
                    Catch::Contains("used twice"));
  CHECK_THROWS_WITH(parseCutListCsv("name,start,end\na,zero,1\n", "c.csv"),
                    Catch::Contains("c.csv:2:") && Catch::Contains("start 'zero'"));
  CHECK_THROWS_WITH(parseCutListCsv("take,from,to\na,0,1\n", "c.csv"),
                    Catch::Contains("name,start,end"));
}

TEST_CASE("a take beyond the end of the video is refused with both times") {
  const CutList list = parseCutListCsv("name,start,end\nlate,8,12\n", "c.csv");
  CHECK_NOTHROW(list.checkWithin(12000, "c.csv"));
  CHECK_THROWS_WITH(list.checkWithin(10000, "c.csv"),
                    Catch::Contains("'late' ends at 12 s") && Catch::Contains("10 s"));
}

TEST_CASE("non-drop timecodes convert at the video's frame rate") {
  CHECK(timecodeToMs("00:00:01:00", 30, "") == 1000);
  CHECK(timecodeToMs("00:00:01:15", 30, "") == 1500);
  CHECK(timecodeToMs("00:01:00:00", 25, "") == 60000);
  CHECK(timecodeToMs("01:00:00:00", 30, "") == 3600000);
  CHECK_THROWS_AS(timecodeToMs("00:00:01:30", 30, ""), InputError);
  CHECK_THROWS_AS(timecodeToMs("1:2:3", 30, ""), InputError);
}

TEST_CASE("drop-frame timecodes skip two frame numbers a minute except every tenth minute") {
  // At 29.97 fps, 00:01:00;02 is frame 1800 (frames 1800 and 1801 are dropped): 1800 / 29.97 s.
  CHECK(timecodeToMs("00:01:00;02", 30000.0 / 1001.0, "") == 60060);
  // Ten minutes hold 17982 frames: 00:10:00;00 is frame 17982, 17982 * 1001 / 30 = 599999.4 ms.
  CHECK(timecodeToMs("00:10:00;00", 30000.0 / 1001.0, "") == 599999);
}

TEST_CASE("a CMX 3600 EDL gives one take per video event named by its clip") {
  const std::string edl =
      "TITLE: SESSION ONE\n"
      "FCM: NON-DROP FRAME\n"
      "\n"
      "001  AX       V     C        00:00:02:00 00:00:05:15 01:00:00:00 01:00:03:15\n"
      "* FROM CLIP NAME: greeting\n"
      "002  AX       A     C        00:00:02:00 00:00:05:15 01:00:00:00 01:00:03:15\n"
      "003  AX       V     C        00:00:10:00 00:00:12:00 01:00:03:15 01:00:05:15\n"
      "* FROM CLIP NAME: capture.mp4\n"
      "004  AX       V     C        00:00:20:00 00:00:21:00 01:00:05:15 01:00:06:15\n"
      "* FROM CLIP NAME: capture.mp4\n";
  const CutList list = parseEdl(edl, 30, "cuts.edl");
  REQUIRE(list.takes.size() == 3);
  CHECK(list.takes[0].name == "greeting");
  CHECK(list.takes[0].start_ms == 2000);
  CHECK(list.takes[0].end_ms == 5500);
  CHECK(list.takes[1].name == "capture.mp4_003");
  CHECK(list.takes[2].name == "capture.mp4_004");
  CHECK(list.takes[2].start_ms == 20000);
}

TEST_CASE("readCutList tells an EDL from a CSV by its content and names a missing file") {
  test::TempDir dir;
  test::writeText(dir / "cuts.txt", "name,start,end\nx,0,1\n");
  CHECK(readCutList(dir / "cuts.txt", 30).takes.size() == 1);
  test::writeText(dir / "cuts.edl",
                  "TITLE: X\n001  AX V C 00:00:00:00 00:00:01:00 00:00:00:00 00:00:01:00\n");
  CHECK(readCutList(dir / "cuts.edl", 30).takes[0].name == "event_001");
  // No TITLE line: its drop-frame timecodes still make it an EDL; a CSV with times in seconds
  // and colons elsewhere stays a CSV.
  test::writeText(dir / "untitled.edl",
                  "001  AX V C 00:00:00;00 00:00:02;00 00:00:00;00 00:00:02;00\n");
  CHECK(readCutList(dir / "untitled.edl", 30).takes[0].end_ms == 2000);
  test::writeText(dir / "notes.csv", "name,start,end\n\"take 12:30:00\",0,1\n");
  CHECK(readCutList(dir / "notes.csv", 30).takes[0].name == "take 12:30:00");
  CHECK_THROWS_WITH(readCutList(dir / "none.csv", 30), Catch::Contains("none.csv: no such"));
}
