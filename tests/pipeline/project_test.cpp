#include "ilme/pipeline/project.hpp"

#include <catch2/catch.hpp>

#include "test_support.hpp"

using namespace ilme;
using namespace ilme::pipeline;

namespace {

const char* kProject = R"({
  "format": "ilme-project", "version": 1, "name": "shoot one",
  "sources": {"video": "media/capture.mp4", "sensors": ["media/sensors.csv"],
              "sensor_platform": "ios"},
  "calibration": "calibration.json",
  "takes": [{"name": "hello", "start": 1.0, "end": 3.5}],
  "head": {"mode": "imu9", "offset_ms": 480, "gyro_delay_ms": 4.5},
  "filters": {"smoothing": "moving-average", "moving_average_window": 3}
})";

}  // namespace

TEST_CASE("a project file resolves its paths against its own folder") {
  test::TempDir dir;
  test::writeText(dir / "shoot.json", kProject);
  const Project p = loadProject(dir / "shoot.json");
  CHECK(p.name == "shoot one");
  CHECK(p.sources.video == dir.path() / "media" / "capture.mp4");
  REQUIRE(p.sources.sensors.size() == 1);
  CHECK(p.calibration == dir.path() / "calibration.json");
  CHECK(p.head.mode == sensors::HeadMode::imu9);
  CHECK(p.head.offset_ms == 480);
  CHECK(p.head.sync == pipeline::SyncMode::automatic);
  CHECK(p.filters.smoothing == pipeline::Smoothing::moving_average);
  CHECK(p.filters.moving_average_window == 3);
  REQUIRE(p.inline_cuts.takes.size() == 1);
  CHECK(p.inline_cuts.takes[0].end_ms == 3500);
}

TEST_CASE("a saved project loads back the same") {
  test::TempDir dir;
  test::writeText(dir / "shoot.json", kProject);
  const Project p = loadProject(dir / "shoot.json");
  saveProject(p, dir / "copy.json");
  const Project back = loadProject(dir / "copy.json");
  CHECK(back.sources.video == p.sources.video);
  CHECK(back.calibration == p.calibration);
  CHECK(back.inline_cuts.takes[0].name == "hello");
  CHECK(back.head.offset_ms == 480);
  CHECK(back.head.gyro_delay_ms == 4.5);
  CHECK(back.sources.sensor_platform == sensors::PhonePlatform::ios);
  CHECK(back.filters.moving_average_window == 3);
  CHECK(test::readText(dir / "copy.json").find("\"media/capture.mp4\"") != std::string::npos);
}

TEST_CASE("without a cut list a project has one take spanning the whole video") {
  test::TempDir dir;
  test::writeText(dir / "p.json", R"({"format":"ilme-project","version":1,
    "sources":{"video":"v.mp4"},"calibration":"c.json"})");
  const CutList cuts = resolveCuts(loadProject(dir / "p.json"), 30, 12345);
  REQUIRE(cuts.takes.size() == 1);
  CHECK(cuts.takes[0].name == "full");
  CHECK(cuts.takes[0].end_ms == 12345);
}

TEST_CASE("a project's take beyond the end of the video is refused") {
  test::TempDir dir;
  test::writeText(dir / "shoot.json", kProject);
  CHECK_THROWS_WITH(resolveCuts(loadProject(dir / "shoot.json"), 30, 2000),
                    Catch::Contains("'hello' ends at 3.5 s"));
}

TEST_CASE("a project with a bad field is refused naming the field") {
  test::TempDir dir;
  test::writeText(dir / "a.json", R"({"format":"ilme-project","version":1,
    "sources":{"video":"v.mp4"},"calibration":"c.json","head":{"mode":"gyro"}})");
  CHECK_THROWS_WITH(loadProject(dir / "a.json"), Catch::Contains("a.json") &&
                                                     Catch::Contains("head.mode") &&
                                                     Catch::Contains("imu9"));
  test::writeText(dir / "b.json", R"({"format":"ilme-project","version":1,"calibration":"c"})");
  CHECK_THROWS_WITH(loadProject(dir / "b.json"), Catch::Contains("sources.video"));
  test::writeText(dir / "c.json", R"({"format":"ilme-project","version":7})");
  CHECK_THROWS_WITH(loadProject(dir / "c.json"), Catch::Contains("version 7"));
  test::writeText(dir / "e.json", R"({"format":"ilme-project","version":1,
    "sources":{"video":"v.mp4"},"calibration":"c.json","head":{"gyro_delay_ms":250}})");
  CHECK_THROWS_WITH(loadProject(dir / "e.json"), Catch::Contains("head.gyro_delay_ms"));
  test::writeText(dir / "f.json", R"({"format":"ilme-project","version":1,
    "sources":{"video":"v.mp4","sensor_platform":"windows"},"calibration":"c.json"})");
  CHECK_THROWS_WITH(loadProject(dir / "f.json"),
                    Catch::Contains("sources.sensor_platform") && Catch::Contains("ios"));
  test::writeText(dir / "d.json", "{ broken");
  CHECK_THROWS_WITH(loadProject(dir / "d.json"), Catch::Contains("not valid JSON"));
}

TEST_CASE(
    "a project's sensor format, head mode, sync and smoothing are read as words and saved back") {
  test::TempDir dir;
  test::writeText(dir / "a.json", R"({"format":"ilme-project","version":1,
    "sources":{"video":"v.mp4","sensor_format":"phyphox"},"calibration":"c.json",
    "head":{"mode":"tilt","sync":"offset"},"filters":{"smoothing":"none"}})");
  const Project p = loadProject(dir / "a.json");
  CHECK(p.sources.sensor_format == sensors::SensorFormat::phyphox);
  CHECK(p.head.mode == sensors::HeadMode::tilt);
  CHECK(p.head.sync == SyncMode::offset);
  CHECK(p.filters.smoothing == Smoothing::none);
  saveProject(p, dir / "b.json");
  const std::string saved = test::readText(dir / "b.json");
  CHECK(saved.find("\"sensor_format\": \"phyphox\"") != std::string::npos);
  CHECK(saved.find("\"mode\": \"tilt\"") != std::string::npos);
  CHECK(saved.find("\"sync\": \"offset\"") != std::string::npos);
  CHECK(saved.find("\"smoothing\": \"none\"") != std::string::npos);

  const Project back = loadProject(dir / "b.json");
  CHECK(back.sources.sensor_format == sensors::SensorFormat::phyphox);
  CHECK(back.head.mode == sensors::HeadMode::tilt);
  CHECK(back.head.sync == SyncMode::offset);
  CHECK(back.filters.smoothing == Smoothing::none);
  test::writeText(dir / "c.json", R"({"format":"ilme-project","version":1,
    "sources":{"video":"v.mp4"},"calibration":"c.json"})");
  const Project bare = loadProject(dir / "c.json");
  CHECK_FALSE(bare.head.mode.has_value());  // auto
  CHECK(bare.sources.sensor_format == sensors::SensorFormat::automatic);
  CHECK(bare.head.sync == SyncMode::automatic);
  CHECK(bare.filters.smoothing == Smoothing::one_euro);
  saveProject(bare, dir / "d.json");
  CHECK(test::readText(dir / "d.json").find("\"mode\": \"auto\"") != std::string::npos);
}

TEST_CASE("a project naming an unknown sensor format or smoothing is refused naming the field") {
  test::TempDir dir;
  test::writeText(dir / "a.json", R"({"format":"ilme-project","version":1,
    "sources":{"video":"v.mp4","sensor_format":"garmin"},"calibration":"c.json"})");
  CHECK_THROWS_WITH(loadProject(dir / "a.json"), Catch::Contains("sources.sensor_format") &&
                                                     Catch::Contains("'garmin'") &&
                                                     Catch::Contains("phyphox"));
  test::writeText(dir / "b.json", R"({"format":"ilme-project","version":1,
    "sources":{"video":"v.mp4"},"calibration":"c.json","filters":{"smoothing":"kalman"}})");
  CHECK_THROWS_WITH(loadProject(dir / "b.json"),
                    Catch::Contains("filters.smoothing") && Catch::Contains("one-euro"));
}

TEST_CASE("a project's further clips load with their own sources and takes, and save back") {
  test::TempDir dir;
  test::writeText(dir / "shoot.json", R"({"format":"ilme-project","version":1,
    "sources":{"video":"one.mp4"},"calibration":"c.json",
    "clips":[{"name":"line_two","video":"media/two.mp4","sensors":["media/two.csv"],
              "takes":[{"name":"hi","start":0.5,"end":2}]},
             {"video":"media/three.mov","cut_list":"three.edl"}]})");
  const Project p = loadProject(dir / "shoot.json");
  REQUIRE(p.clips.size() == 2);
  CHECK(p.clips[0].name == "line_two");
  CHECK(p.clips[0].sources.video == dir.path() / "media" / "two.mp4");
  CHECK(p.clips[0].sources.sensors.at(0) == dir.path() / "media" / "two.csv");
  CHECK(p.clips[0].inline_cuts.takes.at(0).start_ms == 500);
  CHECK(p.clips[1].name == "three");  // the video's stem
  CHECK(p.clips[1].cut_list_file == dir.path() / "three.edl");

  saveProject(p, dir / "copy.json");
  const Project back = loadProject(dir / "copy.json");
  REQUIRE(back.clips.size() == 2);
  CHECK(back.clips[0].name == "line_two");
  CHECK(back.clips[0].inline_cuts.takes.at(0).end_ms == 2000);
  CHECK(back.clips[1].cut_list_file == p.clips[1].cut_list_file);
  CHECK(test::readText(dir / "copy.json").find("\"media/three.mov\"") != std::string::npos);
}

TEST_CASE("two further clips of one name, or a clip without a video, are refused") {
  test::TempDir dir;
  test::writeText(dir / "a.json", R"({"format":"ilme-project","version":1,
    "sources":{"video":"one.mp4"},"calibration":"c.json",
    "clips":[{"video":"x/take.mp4"},{"video":"y/take.mp4"}]})");
  CHECK_THROWS_WITH(loadProject(dir / "a.json"),
                    Catch::Contains("clips[1].name") && Catch::Contains("'take'"));
  test::writeText(dir / "b.json", R"({"format":"ilme-project","version":1,
    "sources":{"video":"one.mp4"},"calibration":"c.json","clips":[{"name":"two"}]})");
  CHECK_THROWS_WITH(loadProject(dir / "b.json"), Catch::Contains("clips[0].video"));
}

TEST_CASE("a project's tracker settings load, save back, and an unknown one is refused") {
  test::TempDir dir;
  test::writeText(dir / "a.json", R"({"format":"ilme-project","version":1,
    "sources":{"video":"v.mp4"},"calibration":"c.json",
    "tracking":{"max_area_ratio":4,"min_luma_ratio":0.6}})");
  const Project p = loadProject(dir / "a.json");
  CHECK(p.tracking.at("max_area_ratio") == 4);
  CHECK(p.tracking.at("min_luma_ratio") == 0.6);
  saveProject(p, dir / "b.json");
  CHECK(loadProject(dir / "b.json").tracking == p.tracking);
  test::writeText(dir / "c.json", R"({"format":"ilme-project","version":1,
    "sources":{"video":"v.mp4"},"calibration":"c.json","tracking":{"luma":1}})");
  CHECK_THROWS_WITH(loadProject(dir / "c.json"), Catch::Contains("c.json") &&
                                                     Catch::Contains("tracking") &&
                                                     Catch::Contains("'luma'"));
  test::writeText(dir / "d.json", R"({"format":"ilme-project","version":1,
    "sources":{"video":"v.mp4"},"calibration":"c.json","tracking":{"lost_cost":-1}})");
  CHECK_THROWS_WITH(loadProject(dir / "d.json"), Catch::Contains("lost_cost must be > 0"));
}

TEST_CASE("a project's character is relative to its folder, or the default head, and saves back") {
  test::TempDir dir;
  std::string text = kProject;
  text.insert(text.rfind('}'), R"(, "character": "characters/robot.glb")");
  test::writeText(dir / "shoot.json", text);
  Project p = loadProject(dir / "shoot.json");
  CHECK(p.character == dir.path() / "characters" / "robot.glb");
  // Written relative to the project's folder when beneath it (as every path of the project),
  // absolute otherwise; read back to the same file either way.
  saveProject(p, dir / "copy.json");
  CHECK(test::readText(dir / "copy.json").find("\"characters/robot.glb\"") != std::string::npos);
  CHECK(loadProject(dir / "copy.json").character == p.character);
  std::filesystem::create_directories(dir / "elsewhere");
  saveProject(p, dir / "elsewhere" / "copy.json");
  CHECK(loadProject(dir / "elsewhere" / "copy.json").character == p.character);
  p.character = "default";
  saveProject(p, dir / "d.json");
  CHECK(loadProject(dir / "d.json").character == "default");
  p.character.clear();
  saveProject(p, dir / "none.json");
  CHECK(test::readText(dir / "none.json").find("character") == std::string::npos);
  CHECK(loadProject(dir / "none.json").character.empty());
  text = kProject;
  text.insert(text.rfind('}'), R"(, "character": 7)");
  test::writeText(dir / "bad.json", text);
  CHECK_THROWS_WITH(loadProject(dir / "bad.json"), Catch::Contains("\"character\""));
}
