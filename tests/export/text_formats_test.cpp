#include "ilme/export/text_formats.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <sstream>

#include "export_support.hpp"
#include "ilme/character/default_head.hpp"
#include "ilme/model/csv.hpp"

using namespace ilme;

namespace {

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<double> numbers(const std::string& line) {
  std::vector<double> out;
  std::istringstream in(line);
  for (double v; in >> v;) out.push_back(v);
  return out;
}

std::size_t column(const std::string& name) {
  const auto& names = exporter::arkitBlendshapes();
  return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
}

exporter::TakeTracks faceTake(std::vector<std::pair<std::string, glm::dvec3>> offsets,
                              double jaw_deg = 0.0) {
  exporter::TakeTracks take;
  take.name = "face";
  take.times_ms = {0};
  for (const auto& [bone, offset] : offsets) take.bones.push_back({bone, {}, {offset}});
  take.bones.push_back({"jaw", {quatFromEuler({0.0, jaw_deg, 0.0})}, {}});
  return take;
}

}  // namespace

TEST_CASE("the bvh holds the animated bones in yaw-pitch-roll channels and one line per frame") {
  const exporter::TakeTracks take = test::syntheticTake("take_a", 26, 40, 20.0);
  exporter::TextSummary summary;
  const std::string bvh = exporter::encodeBvh(character::makeDefaultHead(), take, {}, &summary);
  const auto text = lines(bvh);
  CHECK(text[0] == "HIERARCHY");
  CHECK(text[1] == "ROOT neck");
  CHECK(bvh.find("JOINT jaw") != std::string::npos);
  CHECK(bvh.find("JOINT brow_left_inner") == std::string::npos);  // not animated
  CHECK(bvh.find("CHANNELS 3 Yrotation Xrotation Zrotation") != std::string::npos);
  const auto motion = std::find(text.begin(), text.end(), "MOTION");
  REQUIRE(motion != text.end());
  CHECK(*(motion + 1) == "Frames: 26");
  CHECK(*(motion + 2) == "Frame Time: 0.04");
  // neck 6, head 3, lip_upper 6, mouth_left 6, jaw 3 (declaration order).
  const std::vector<double> frame10 = numbers(*(motion + 3 + 10));
  REQUIRE(frame10.size() == 24);
  CHECK(summary.columns == 24);
  const double jaw_pitch = 20.0 * std::sin(3.14159265358979 * 10.0 / 25.0);
  CHECK(frame10[21] == Approx(0.0).margin(1e-6));        // jaw yaw
  CHECK(frame10[22] == Approx(jaw_pitch).margin(1e-5));  // jaw pitch
  // mouth_left's position: OFFSET + translation, in centimetres.
  const auto head = character::makeDefaultHead();
  const glm::dvec3 rest = head.skeleton.bones[*head.skeleton.find("mouth_left")].rest_translation_m;
  CHECK(frame10[16] == Approx((rest.y + 0.006 * 10.0 / 25.0) * 100.0).margin(1e-5));
}

TEST_CASE("the bvh resamples uneven sample times onto a constant frame time") {
  exporter::TakeTracks take;
  take.name = "uneven";
  take.times_ms = {0, 10, 100};
  take.bones.push_back(
      {"jaw", {quatFromEuler({0, 0, 0}), quatFromEuler({0, 1, 0}), quatFromEuler({0, 10, 0})}, {}});
  exporter::BvhOptions options;
  options.frame_time_ms = 25.0;
  const auto text = lines(exporter::encodeBvh(character::makeDefaultHead(), take, options));
  const auto motion = std::find(text.begin(), text.end(), "MOTION");
  CHECK(*(motion + 1) == "Frames: 5");
  // At 50 ms: 1 + (10 - 1) * 40 / 90 degrees.
  const std::vector<double> frame2 = numbers(*(motion + 3 + 2));
  CHECK(frame2.back() == Approx(0.0).margin(1e-6));
  CHECK(frame2[frame2.size() - 2] == Approx(1.0 + 9.0 * 40.0 / 90.0).margin(1e-4));
}

TEST_CASE("the channel csv has every channel of every take on the takes' own times") {
  test::TempDir dir;
  exporter::TakeTracks a = test::syntheticTake("take_a", 4, 40);
  exporter::TakeTracks b = test::syntheticTake("take_b", 3, 33);
  b.head_rotations.assign(3, quatFromEuler({12.0, 0.0, 0.0}));
  const auto summary =
      exporter::writeChannelCsv(character::makeDefaultHead(), {a, b}, dir / "channels.csv");
  CHECK(summary.rows == 7);
  CsvReader csv(dir / "channels.csv");
  CHECK(csv.header()[0] == "take");
  CHECK(csv.header()[1] == "time_ms");
  const std::size_t jaw_pitch = csv.requireColumn("jaw.pitch_deg");
  const std::size_t corner_y = csv.requireColumn("mouth_left.y_m");
  const std::size_t head_yaw = csv.requireColumn("head_sensor.yaw_deg");
  std::vector<std::string> takes;
  std::vector<double> times;
  while (csv.next()) {
    takes.emplace_back(csv.field(0));
    times.push_back(csv.number(1));
    if (takes.back() == "take_a" && times.back() == 40) {
      CHECK(csv.number(jaw_pitch) == Approx(20.0 * std::sin(3.14159265358979 / 3.0)));
      CHECK(csv.number(corner_y) == Approx(0.002));
      CHECK(csv.isEmpty(head_yaw));
    }
    if (takes.back() == "take_b") CHECK(csv.number(head_yaw) == Approx(12.0));
  }
  CHECK(times == std::vector<double>{0, 40, 80, 120, 0, 33, 66});
}

TEST_CASE("live link blendshapes follow the face bones, with the actor's own left and right") {
  const exporter::LiveLinkOptions options;
  // The left mouth corner up by the full smile offset: MouthSmileLeft high, the right side 0.
  auto values = exporter::liveLinkValues(faceTake({{"mouth_left", {0.0, 0.008, 0.0}}}), options);
  CHECK(values[0][column("MouthSmileLeft")] == Approx(0.7));
  CHECK(values[0][column("MouthSmileRight")] == 0.0);
  CHECK(values[0][column("MouthFrownLeft")] == 0.0);
  // The right corner down: MouthFrownRight.
  values = exporter::liveLinkValues(faceTake({{"mouth_right", {0.0, -0.003, 0.0}}}), options);
  CHECK(values[0][column("MouthFrownRight")] == Approx(0.5));
  CHECK(values[0][column("MouthFrownLeft")] == 0.0);
  // Both corners out (left +x, right -x): stretch on both sides; in: pucker.
  values = exporter::liveLinkValues(
      faceTake({{"mouth_left", {0.004, 0, 0}}, {"mouth_right", {-0.004, 0, 0}}}), options);
  CHECK(values[0][column("MouthStretchLeft")] == Approx(0.5));
  CHECK(values[0][column("MouthStretchRight")] == Approx(0.5));
  CHECK(values[0][column("MouthPucker")] == 0.0);
  values = exporter::liveLinkValues(
      faceTake({{"mouth_left", {-0.003, 0, 0}}, {"mouth_right", {0.003, 0, 0}}}), options);
  CHECK(values[0][column("MouthPucker")] == Approx(0.5));
  // Brows and cheeks.
  values = exporter::liveLinkValues(faceTake({{"brow_left_inner", {0, 0.008, 0}},
                                              {"brow_right_inner", {0, 0.008, 0}},
                                              {"brow_left_outer", {0, 0.004, 0}},
                                              {"cheek_left", {0.0025, 0.0, 0.0}},
                                              {"cheek_right", {-0.0025, 0.003, 0.0}}}),
                                    options);
  CHECK(values[0][column("BrowInnerUp")] == Approx(1.0));
  CHECK(values[0][column("BrowOuterUpLeft")] == Approx(0.5));
  CHECK(values[0][column("BrowOuterUpRight")] == 0.0);
  CHECK(values[0][column("CheekPuff")] == Approx(0.5));
  CHECK(values[0][column("CheekSquintRight")] == Approx(0.5));
  CHECK(values[0][column("CheekSquintLeft")] == 0.0);
  values = exporter::liveLinkValues(
      faceTake({{"brow_right_inner", {0, -0.006, 0}}, {"brow_right_outer", {0, -0.006, 0}}}),
      options);
  CHECK(values[0][column("BrowDownRight")] == Approx(1.0));
  CHECK(values[0][column("BrowDownLeft")] == 0.0);
}

TEST_CASE("live link JawOpen and MouthClose follow the jaw and the lips") {
  const exporter::LiveLinkOptions options;
  // Jaw open half way with the lips parted as the jaw moves them: JawOpen 0.5, MouthClose 0.
  auto values = exporter::liveLinkValues(faceTake({}, 12.5), options);
  CHECK(values[0][column("JawOpen")] == Approx(0.5));
  CHECK(values[0][column("MouthClose")] == 0.0);
  // Jaw open but the lower lip pulled back up to the upper one: MouthClose = JawOpen.
  const double drop = 12.5 * 3.14159265358979 / 180.0 * options.jaw_hinge_to_lips_m;
  values = exporter::liveLinkValues(faceTake({{"lip_lower", {0.0, drop, 0.0}}}, 12.5), options);
  CHECK(values[0][column("MouthClose")] == Approx(0.5).margin(1e-9));
  // Untracked shapes stay 0.
  CHECK(values[0][column("EyeBlinkLeft")] == 0.0);
  CHECK(values[0][column("TongueOut")] == 0.0);
}

TEST_CASE("the live link csv has Epic's columns, timecodes and head angles in radians") {
  test::TempDir dir;
  exporter::TakeTracks take = test::syntheticTake("take_a", 3, 500);
  take.head_rotations.assign(3, quatFromEuler({30.0, -10.0, 5.0}));
  // Neck yaw is 10 sin(2 pi u): 0 at the first sample.
  exporter::writeLiveLinkCsv(character::makeDefaultHead(), take, 3723400, {}, dir / "ll.csv");
  CsvReader csv(dir / "ll.csv");
  REQUIRE(csv.header().size() == 63);
  CHECK(csv.header()[0] == "Timecode");
  CHECK(csv.header()[1] == "BlendShapeCount");
  CHECK(csv.header()[2] == "EyeBlinkLeft");
  CHECK(csv.header()[53] == "TongueOut");
  CHECK(csv.header()[54] == "HeadYaw");
  CHECK(csv.header()[62] == "RightEyeRoll");
  REQUIRE(csv.next());
  CHECK(csv.field(0) == "01:02:03:24.000");  // 3723.4 s at 60 fps
  CHECK(csv.number(1) == 61);
  CHECK(csv.number(54) == Approx(30.0 * 3.14159265358979 / 180.0).margin(1e-6));
  CHECK(csv.number(55) == Approx(-10.0 * 3.14159265358979 / 180.0).margin(1e-6));
  CHECK(csv.number(56) == Approx(5.0 * 3.14159265358979 / 180.0).margin(1e-6));
  REQUIRE(csv.next());
  CHECK(csv.field(0) == "01:02:03:54.000");
  CHECK(exporter::liveLinkTimecode(1010, 30.0) == "00:00:01:00.300");
}

TEST_CASE("text exports of takes with unknown bones are refused naming them, leaving no file") {
  test::TempDir dir;
  exporter::TakeTracks take = test::syntheticTake("take_a");
  take.bones.push_back({"tongue_tip", {}, std::vector<glm::dvec3>(take.sampleCount())});
  const auto head = character::makeDefaultHead();
  CHECK_THROWS_WITH(exporter::writeBvh(head, take, {}, dir / "a.bvh"),
                    Catch::Contains("tongue_tip"));
  CHECK_THROWS_WITH(exporter::writeChannelCsv(head, {take}, dir / "a.csv"),
                    Catch::Contains("tongue_tip"));
  CHECK_THROWS_WITH(exporter::writeLiveLinkCsv(head, take, 0, {}, dir / "a.csv"),
                    Catch::Contains("tongue_tip"));
  CHECK(std::filesystem::is_empty(dir.path()));
}
