#include "ilme/preview/head_renderer.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <csignal>

#include "ilme/character/b3d.hpp"
#include "ilme/character/default_head.hpp"
#include "ilme/model/rotation.hpp"
#include "test_support.hpp"

using namespace ilme;
using ilme::character::BonePose;

namespace {

constexpr int kJaw = 11;  // in defaultRigBones() order
constexpr int kBrowLeftOuter = 5;

preview::RenderOptions smallOptions() {
  preview::RenderOptions options;
  options.width_px = 320;
  options.height_px = 240;
  options.camera_position_m = {0.0, 0.17, 0.45};
  return options;
}

// Mean absolute difference of the RGB values in a square of half-size `r` around a pixel.
double regionDifference(const preview::RgbImage& a, const preview::RgbImage& b,
                        std::array<int, 2> centre, int r) {
  double sum = 0.0;
  int n = 0;
  for (int y = std::max(0, centre[1] - r); y <= std::min(a.height - 1, centre[1] + r); ++y) {
    for (int x = std::max(0, centre[0] - r); x <= std::min(a.width - 1, centre[0] + r); ++x) {
      for (int c = 0; c < 3; ++c) sum += std::abs(int(a.pixel(x, y)[c]) - int(b.pixel(x, y)[c]));
      ++n;
    }
  }
  return sum / (3.0 * n);
}

std::vector<BonePose> jawOpen(double pitch_deg) {
  std::vector<BonePose> pose(character::defaultRigBones().size());
  pose[kJaw].rotation = quatFromEuler({0.0, pitch_deg, 0.0});
  return pose;
}

}  // namespace

TEST_CASE("the renderer draws the head in front of the background, centred in the image") {
  preview::HeadRenderer renderer(smallOptions());
  const preview::RgbImage image = renderer.render();
  REQUIRE(image.width == 320);
  REQUIRE(image.height == 240);
  const auto nose = renderer.pixelOf({0.0, 0.17, 0.11});
  REQUIRE(nose);
  CHECK(std::abs((*nose)[0] - 160) <= 2);
  // Skin at the nose, background in the corner (0.18, 0.20, 0.23 -> 46, 51, 59).
  const std::uint8_t* skin = image.pixel((*nose)[0], (*nose)[1]);
  CHECK(skin[0] > 120);
  CHECK(skin[0] > skin[2]);
  const std::uint8_t* corner = image.pixel(2, 2);
  CHECK(int(corner[0]) == 46);
  CHECK(int(corner[2]) == 59);
}

TEST_CASE("the mouth region changes where the jaw opens and stays still where it does not") {
  preview::HeadRenderer renderer(smallOptions());
  renderer.bindBones(character::defaultRigBones());
  const preview::RgbImage rest = renderer.render();
  const auto mouth = renderer.pixelOf({0.0, 0.128, 0.10});
  const auto forehead = renderer.pixelOf({0.0, 0.26, 0.09});
  REQUIRE(mouth);
  REQUIRE(forehead);

  renderer.setPose(jawOpen(0.0));
  const preview::RgbImage closed = renderer.render();
  CHECK(regionDifference(rest, closed, *mouth, 6) == 0.0);

  renderer.setPose(jawOpen(15.0));
  const preview::RgbImage open = renderer.render();
  CHECK(regionDifference(rest, open, *mouth, 6) > 20.0);
  CHECK(regionDifference(rest, open, *forehead, 6) == 0.0);
  // The open mouth shows the dark cavity where the lips met.
  const std::uint8_t* gap = open.pixel((*mouth)[0], (*mouth)[1]);
  CHECK(int(gap[0]) + gap[1] + gap[2] < int(rest.pixel((*mouth)[0], (*mouth)[1])[0]) * 2);

  // A brow moved up changes the brow, not the mouth.
  std::vector<BonePose> brow(character::defaultRigBones().size());
  brow[kBrowLeftOuter].translation_m = {0.0, 0.01, 0.0};
  renderer.setPose(brow);
  const preview::RgbImage raised = renderer.render();
  CHECK(regionDifference(rest, raised, *mouth, 6) == 0.0);
  const auto brow_pixel = renderer.pixelOf({0.045, 0.226, 0.085});
  REQUIRE(brow_pixel);
  CHECK(regionDifference(rest, raised, *brow_pixel, 4) > 2.0);
}

TEST_CASE("rendering is deterministic and a reset pose gives the rest image back") {
  preview::HeadRenderer renderer(smallOptions());
  renderer.bindBones(character::defaultRigBones());
  const preview::RgbImage first = renderer.render();
  renderer.setPose(jawOpen(10.0));
  renderer.render();
  renderer.resetPose();
  CHECK(renderer.render().rgb == first.rgb);
}

TEST_CASE("Irrlicht skins the written b3d exactly as the character's own skinning does") {
  ilme::test::TempDir dir;
  const character::Character head = character::makeDefaultHead();
  character::writeB3d(head, dir / "head.b3d");
  preview::HeadRenderer renderer(smallOptions(), dir / "head.b3d");
  std::vector<std::string> joints = renderer.jointNames();
  for (const std::string& bone : character::defaultRigBones()) {
    CHECK(std::count(joints.begin(), joints.end(), bone) == 1);
  }
  renderer.bindBones(character::defaultRigBones());
  std::vector<BonePose> pose = jawOpen(12.0);
  pose[0].rotation = quatFromEuler({20.0, -5.0, 8.0});  // neck
  pose[9].translation_m = {0.006, 0.004, -0.002};       // mouth_left
  pose[12].translation_m = {0.0, -0.003, 0.002};        // lip_lower
  renderer.setPose(pose);
  renderer.render();
  character::Pose expected;
  expected.bones = pose;
  REQUIRE(renderer.bufferCount() == static_cast<int>(head.parts.size()));
  for (int b = 0; b < renderer.bufferCount(); ++b) {
    const auto irrlicht = renderer.skinnedPositions(b);
    const auto ours = character::skinPositions(head, static_cast<std::size_t>(b), expected);
    REQUIRE(irrlicht.size() == ours.size());
    // Irrlicht's triangle t is ours with its winding reversed: (a, c, b).
    const auto& triangles = head.parts[b].triangles;
    const auto irr_triangles = renderer.bufferTriangles(b);
    REQUIRE(irr_triangles.size() == triangles.size());
    std::vector<std::uint32_t> irr_of(ours.size());
    for (std::size_t t = 0; t < triangles.size(); ++t) {
      irr_of[triangles[t][0]] = irr_triangles[t][0];
      irr_of[triangles[t][2]] = irr_triangles[t][1];
      irr_of[triangles[t][1]] = irr_triangles[t][2];
    }
    double worst = 0.0;
    for (std::size_t i = 0; i < ours.size(); ++i) {
      worst = std::max<double>(worst, glm::length(irrlicht[irr_of[i]] - ours[i]));
    }
    CHECK(worst < 1e-5);  // metres
  }
}

TEST_CASE("a model lacking some of the rig's bones is refused with their names") {
  ilme::test::TempDir dir;
  character::Character head = character::makeDefaultHead();
  head.skeleton.bones[*head.skeleton.find("chin")].name = "chin_tip";
  head.skeleton.bones[*head.skeleton.find("cheek_left")].name = "cheekL";
  character::writeB3d(head, dir / "partial.b3d");
  preview::HeadRenderer renderer(smallOptions(), dir / "partial.b3d");
  try {
    renderer.bindBones(character::defaultRigBones());
    FAIL("bindBones accepted a model without chin and cheek_left");
  } catch (const InputError& error) {
    const std::string message = error.what();
    CHECK(message.find("partial.b3d") != std::string::npos);
    CHECK(message.find("chin") != std::string::npos);
    CHECK(message.find("cheek_left") != std::string::npos);
    CHECK(message.find("jaw") == std::string::npos);
  }
}

TEST_CASE("a missing or unreadable model file is refused naming it") {
  ilme::test::TempDir dir;
  CHECK_THROWS_WITH(preview::HeadRenderer(smallOptions(), dir / "none.b3d"),
                    Catch::Contains("none.b3d"));
  ilme::test::writeText(dir / "junk.b3d", "this is not a model");
  CHECK_THROWS_WITH(preview::HeadRenderer(smallOptions(), dir / "junk.b3d"),
                    Catch::Contains("junk.b3d"));
}

TEST_CASE("render options outside their range are refused") {
  preview::RenderOptions options;
  options.width_px = 8;
  CHECK_FALSE(options.validate().isOk());
  CHECK_THROWS_AS(preview::HeadRenderer(options), InputError);
}

TEST_CASE("creating the renderer leaves the process's SIGINT and SIGTERM handlers as they were") {
  struct sigaction before_int {
  }, before_term{}, after_int{}, after_term{};
  sigaction(SIGINT, nullptr, &before_int);
  sigaction(SIGTERM, nullptr, &before_term);
  {
    preview::HeadRenderer renderer(smallOptions());
    renderer.render();
    sigaction(SIGINT, nullptr, &after_int);
    sigaction(SIGTERM, nullptr, &after_term);
  }
  CHECK(after_int.sa_handler == before_int.sa_handler);
  CHECK(after_term.sa_handler == before_term.sa_handler);
}
