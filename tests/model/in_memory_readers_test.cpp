// The tracks and wide CSV readers from memory (parseTracksCsv, parseWideCsv): the same clip as
// from the file, and messages that name the file as given.
#include <catch2/catch.hpp>
#include <fstream>

#include "ilme/model/clip_csv.hpp"
#include "ilme/model/status.hpp"
#include "test_support.hpp"

using namespace ilme;

namespace {

const char* kTracks =
    "frame,time_ms,marker,x,y,area,state,confidence\n"
    "0,0,chin,10.5,20.25,30,found,0.75\n"
    "0,0,brow,1,2,3,lost,0\n"
    "1,33,chin,11,21,31,interpolated,\n"
    "1,33,brow,1.5,2.5,3.5,found,1\n";

}  // namespace

TEST_CASE("tracks and wide CSVs read from memory give the clip the file gives") {
  test::TempDir dir;
  std::ofstream(dir / "tracks.csv") << kTracks;
  const Clip from_file = readTracksCsv(dir / "tracks.csv");
  const Clip from_text = parseTracksCsv(kTracks, "tracks.csv");
  REQUIRE(from_text.size() == 2);
  CHECK(from_text.channels() == from_file.channels());
  for (std::size_t f = 0; f < 2; ++f) {
    CHECK(from_text[f].time_ms == from_file[f].time_ms);
    CHECK(from_text[f].values == from_file[f].values);
    CHECK(from_text[f].states == from_file[f].states);
    CHECK(from_text[f].confidence == from_file[f].confidence);
  }
  CHECK(from_text[0].values[from_text.channels().index("chin.y")] == 20.25);
  CHECK(from_text[1].states[from_text.channels().index("chin.x")] == ValueState::interpolated);

  const std::string wide = "time_ms,a,b\n0,1,\n10,2,3\n";
  std::ofstream(dir / "wide.csv") << wide;
  const Clip w = parseWideCsv(wide, "wide.csv");
  const Clip wf = readWideCsv(dir / "wide.csv");
  REQUIRE(w.size() == 2);
  CHECK(w[1].values == wf[1].values);
  CHECK(w[0].states[1] == ValueState::missing);
}

TEST_CASE("a tracks CSV read from memory names the file it stands for in its errors") {
  CHECK_THROWS_WITH(parseTracksCsv("frame,time_ms,marker,x,y,area,state\n0,0,chin,1,x,3,found\n",
                                   "take7/tracks.csv"),
                    Catch::Contains("take7/tracks.csv:2"));
  CHECK_THROWS_WITH(parseTracksCsv("", "empty.csv"), Catch::Contains("empty.csv"));
  CHECK_THROWS_WITH(parseWideCsv("x,a\n0,1\n", "w.csv"),
                    Catch::Contains("w.csv") && Catch::Contains("time_ms"));
}
