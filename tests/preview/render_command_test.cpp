// `ilme render` end to end: an animation whose jaw stays shut, then opens.
#include <catch2/catch.hpp>
#include <cstdlib>

#include "ilme/character/b3d.hpp"
#include "ilme/character/default_head.hpp"
#include "ilme/model/rotation.hpp"
#include "ilme/preview/head_renderer.hpp"
#include "ilme/runtime/animation.hpp"
#include "test_support.hpp"

using namespace ilme;

namespace {

// 25 samples at 40 ms: the jaw shut for samples 0..11, then opening to 20 degrees.
runtime::Animation jawTake() {
  runtime::Animation a;
  a.bones = {{"jaw", runtime::kRotation}, {"brow_left_outer", runtime::kTranslation}};
  runtime::Take t;
  t.name = "open";
  t.rotations.resize(2);
  t.translations.resize(2);
  for (int i = 0; i < 25; ++i) {
    t.times_ms.push_back(i * 40);
    const double jaw = i < 12 ? 0.0 : 20.0 * (i - 11) / 13.0;
    t.rotations[0].push_back(glm::quat(quatFromEuler({0, jaw, 0})));
    t.translations[1].push_back(glm::vec3(0.0f));
  }
  a.takes.push_back(t);
  return a;
}

int run(const std::string& command, const test::TempDir&, std::string& out) {
  const test::CommandRun result = test::runCommand(command);
  out = result.output;
  return result.exit_code;
}

double meanDifference(const std::string& video, int frame_a, int frame_b, int cx, int cy, int r,
                      int width) {
  const std::size_t frame_bytes = static_cast<std::size_t>(width) * 240 * 3;
  double sum = 0.0;
  int n = 0;
  for (int y = cy - r; y <= cy + r; ++y) {
    for (int x = cx - r; x <= cx + r; ++x) {
      for (int c = 0; c < 3; ++c) {
        const std::size_t at = (static_cast<std::size_t>(y) * width + x) * 3 + c;
        sum += std::abs(int(static_cast<unsigned char>(video[frame_a * frame_bytes + at])) -
                        int(static_cast<unsigned char>(video[frame_b * frame_bytes + at])));
        ++n;
      }
    }
  }
  return sum / n;
}

}  // namespace

TEST_CASE(
    "the rendered mp4's mouth changes where the jaw opens and stays still where it does not") {
  test::TempDir dir;
  REQUIRE(runtime::saveAnimation(jawTake(), (dir / "a.ilmeanim").string()).ok());
  std::string out;
  REQUIRE(run(std::string("'") + ILME_BINARY + "' render '" + (dir / "a.ilmeanim").string() +
                  "' --take open --size 320x240 -o '" + (dir / "p.mp4").string() + "'",
              dir, out) == 0);
  INFO(out);
  CHECK(out.find("25 frames") != std::string::npos);
  REQUIRE(run("ffmpeg -loglevel error -y -i '" + (dir / "p.mp4").string() +
                  "' -f rawvideo -pix_fmt rgb24 '" + (dir / "p.rgb").string() + "'",
              dir, out) == 0);
  const std::string video = test::readText(dir / "p.rgb");
  REQUIRE(video.size() == 25u * 320 * 240 * 3);
  // Where the mouth and the forehead are in these images.
  preview::RenderOptions view;
  view.width_px = 320;
  view.height_px = 240;
  preview::HeadRenderer renderer(view);
  renderer.render();
  const auto mouth = *renderer.pixelOf({0.0, 0.128, 0.10});
  const auto forehead = *renderer.pixelOf({0.0, 0.26, 0.09});
  CHECK(meanDifference(video, 0, 10, mouth[0], mouth[1], 4, 320) < 3.0);   // shut: still
  CHECK(meanDifference(video, 0, 24, mouth[0], mouth[1], 4, 320) > 20.0);  // open: changed
  CHECK(meanDifference(video, 0, 24, forehead[0], forehead[1], 4, 320) < 3.0);
}

TEST_CASE(
    "ilme render refuses a model lacking the animation's bones, naming them, with no output") {
  test::TempDir dir;
  REQUIRE(runtime::saveAnimation(jawTake(), (dir / "a.ilmeanim").string()).ok());
  character::Character head = character::makeDefaultHead();
  head.skeleton.bones[*head.skeleton.find("jaw")].name = "mandible";
  character::writeB3d(head, dir / "m.b3d");
  std::string out;
  CHECK(run(std::string("'") + ILME_BINARY + "' render '" + (dir / "a.ilmeanim").string() +
                "' --take open --model '" + (dir / "m.b3d").string() + "' -o '" +
                (dir / "p.mp4").string() + "'",
            dir, out) == 1);
  CHECK(out.find("jaw") != std::string::npos);
  CHECK(out.find("m.b3d") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "p.mp4"));
  CHECK(run(std::string("'") + ILME_BINARY + "' render '" + (dir / "a.ilmeanim").string() +
                "' --take shut -o '" + (dir / "p.mp4").string() + "'",
            dir, out) == 1);
  CHECK(out.find("'shut'") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "p.mp4"));
}

TEST_CASE("ilme render --character default opens the head's mouth by its JawOpen morph target") {
  test::TempDir dir;
  REQUIRE(runtime::saveAnimation(jawTake(), (dir / "a.ilmeanim").string()).ok());
  std::string out;
  REQUIRE(run(std::string("'") + ILME_BINARY + "' render '" + (dir / "a.ilmeanim").string() +
                  "' --take open --character default --size 320x240 -o '" +
                  (dir / "p.mp4").string() + "'",
              dir, out) == 0);
  INFO(out);
  CHECK(out.find("52 morph targets") != std::string::npos);
  REQUIRE(run("ffmpeg -loglevel error -y -i '" + (dir / "p.mp4").string() +
                  "' -f rawvideo -pix_fmt rgb24 '" + (dir / "p.rgb").string() + "'",
              dir, out) == 0);
  const std::string video = test::readText(dir / "p.rgb");
  REQUIRE(video.size() == 25u * 320 * 240 * 3);
  // The same view as the command's: the ARKit head framed on its head bone.
  preview::RenderOptions view;
  view.width_px = 320;
  view.height_px = 240;
  character::DefaultHeadOptions options;
  options.arkit_morphs = true;
  preview::HeadRenderer renderer(view, character::makeDefaultHead(options), "head");
  renderer.frame();
  renderer.render();
  const auto mouth = *renderer.pixelOf({0.0, 0.128, 0.10});
  const auto forehead = *renderer.pixelOf({0.0, 0.26, 0.09});
  CHECK(meanDifference(video, 0, 10, mouth[0], mouth[1], 3, 320) < 3.0);   // shut: still
  CHECK(meanDifference(video, 0, 24, mouth[0], mouth[1], 3, 320) > 15.0);  // open: changed
  CHECK(meanDifference(video, 0, 24, forehead[0], forehead[1], 3, 320) < 3.0);
}

TEST_CASE("ilme render refuses a character file that is not a model, with no output") {
  test::TempDir dir;
  REQUIRE(runtime::saveAnimation(jawTake(), (dir / "a.ilmeanim").string()).ok());
  test::writeText(dir / "notes.glb", "this is not a model\n");
  std::string out;
  CHECK(run(std::string("'") + ILME_BINARY + "' render '" + (dir / "a.ilmeanim").string() +
                "' --take open --character '" + (dir / "notes.glb").string() + "' -o '" +
                (dir / "p.mp4").string() + "'",
            dir, out) == 1);
  CHECK(out.find("notes.glb") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "p.mp4"));
  CHECK(run(std::string("'") + ILME_BINARY + "' render '" + (dir / "a.ilmeanim").string() +
                "' --take open --character default --model m.b3d -o '" + (dir / "p.mp4").string() +
                "'",
            dir, out) == 2);
  CHECK(out.find("not both") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "p.mp4"));
}
