// The project reader from memory (parseProject): the same project as loadProject of the file,
// its paths resolved against the folder of the name it is given.
#include <catch2/catch.hpp>
#include <fstream>

#include "ilme/model/status.hpp"
#include "ilme/pipeline/project.hpp"
#include "test_support.hpp"

using namespace ilme;

TEST_CASE("a project read from memory is the project of the file") {
  test::TempDir dir;
  const std::string text =
      "{\"format\": \"ilme-project\", \"version\": 1, \"name\": \"shoot\", \"sources\": "
      "{\"video\": \"take.mp4\"}, \"calibration\": \"calibration.json\"}\n";
  std::ofstream(dir / "p.json") << text;
  const pipeline::Project from_file = pipeline::loadProject(dir / "p.json");
  const pipeline::Project from_text = pipeline::parseProject(text, dir / "p.json");
  CHECK(from_text.name == "shoot");
  CHECK(from_text.sources.video == from_file.sources.video);
  CHECK(from_text.sources.video.filename() == "take.mp4");
  CHECK(from_text.sources.video.parent_path() == from_file.file.parent_path());
  CHECK(from_text.calibration == from_file.calibration);
  CHECK_THROWS_WITH(pipeline::parseProject("{\"format\": 3", dir / "broken.json"),
                    Catch::Contains("broken.json") && Catch::Contains("not valid JSON"));
}
