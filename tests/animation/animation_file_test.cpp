#include "ilme/animation/animation_file.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "ilme/model/rotation.hpp"
#include "ilme/rig/mapping.hpp"
#include "test_support.hpp"

using namespace ilme;
using namespace ilme::animation;

namespace {

// A normalized face clip of the thesis-12 markers at 30 fps from `start_ms`: the chin opens and
// closes once a second, the left mouth corner moves sideways, the rest stays neutral.
Clip faceClip(std::int64_t start_ms, int frames) {
  const std::vector<std::string> markers = {
      "brow_right_a", "brow_right_b", "brow_left_a", "brow_left_b", "cheek_left",  "cheek_right",
      "control",      "lip_upper",    "lip_lower",   "mouth_left",  "mouth_right", "chin"};
  std::vector<std::string> names;
  for (const auto& m : markers) names.insert(names.end(), {m + ".x", m + ".y", m + ".area"});
  Clip clip{ChannelLayout(names)};
  for (int i = 0; i < frames; ++i) {
    const std::int64_t t = start_ms + std::llround(i * 1000.0 / 30.0);
    Frame f(t, names.size());
    for (std::size_t c = 0; c < names.size(); ++c) f.set(c, 0.0);
    const double phase = 2.0 * 3.14159265358979 * static_cast<double>(t - start_ms) / 1000.0;
    f.set(clip.channels().index("chin.y"), -0.5 + 0.5 * std::cos(phase));
    f.set(clip.channels().index("lip_lower.y"), -0.4 + 0.4 * std::cos(phase));
    f.set(clip.channels().index("mouth_left.x"), 0.8 * std::sin(phase));
    clip.append(f);
  }
  return clip;
}

Clip headClip(std::int64_t start_ms, std::int64_t end_ms) {
  Clip head{ChannelLayout({"yaw_deg", "pitch_deg", "roll_deg"})};
  for (std::int64_t t = start_ms; t <= end_ms; t += 10) {
    Frame f(t, 3);
    f.set(0, 20.0 * std::sin(static_cast<double>(t) / 700.0));
    f.set(1, 5.0);
    f.set(2, -3.0);
    head.append(f);
  }
  return head;
}

rig::RigProfile defaultRig() {
  return rig::readRigProfile(test::assets() / "rigs" / "default.json");
}

}  // namespace

TEST_CASE("bone channels from the rig become an animation that plays back the same curves") {
  test::TempDir dir;
  const Clip face_a = faceClip(2000, 90), face_b = faceClip(10000, 45);
  const Clip head = headClip(0, 20000);
  const auto mapped_a = rig::mapToBones(defaultRig(), face_a, &head);
  const auto mapped_b = rig::mapToBones(defaultRig(), face_b, &head);
  const AnimationBuild build = buildAnimation(
      {{"hello", 2000, &mapped_a.bones, &head}, {"bye", 10000, &mapped_b.bones, &head}});
  CHECK(build.summary.takes == 2);
  CHECK(build.summary.bones == 13);
  CHECK(build.summary.samples == 135);
  CHECK(build.summary.unreal_held == 0);
  writeAnimationFile(build.animation, dir / "out.ilmeanim");
  const runtime::Animation loaded = readAnimationFile(dir / "out.ilmeanim");
  REQUIRE(loaded.takes.size() == 2);
  CHECK(loaded.bones[0].name == "neck");
  CHECK(loaded.bones[0].channels == runtime::kRotation);
  CHECK(loaded.findBone("lip_lower") >= 0);
  const runtime::Take& take = *loaded.findTake("hello");
  CHECK(take.start_ms == 2000);
  CHECK(take.times_ms.front() == 0);
  CHECK(take.times_ms[3] == 100);

  // Sampling at a frame's time gives that frame's values (floats); between frames, in between.
  runtime::Pose pose = runtime::makePose(loaded);
  runtime::SampleCursor cursor;
  const auto& layout = mapped_a.bones.channels();
  const int jaw = loaded.findBone("jaw"), corner = loaded.findBone("mouth_left");
  double worst = 0.0;
  for (std::size_t i = 0; i < mapped_a.bones.size(); ++i) {
    const Frame& frame = mapped_a.bones[i];
    runtime::sample(take, static_cast<double>(frame.time_ms - 2000), pose, &cursor);
    worst = std::max(worst,
                     std::abs(pose.bones[jaw].rotation.x - frame.values[layout.index("jaw.qx")]));
    worst = std::max(worst, std::abs(pose.bones[corner].translation.x -
                                     frame.values[layout.index("mouth_left.tx")]));
    // The head rotation is the head clip's at that time.
    const auto h = head.valueAt(frame.time_ms);
    const glm::dquat expected = quatFromEuler({h->values[0], h->values[1], h->values[2]});
    CHECK(std::abs(glm::dot(glm::dquat(pose.head), expected)) == Approx(1.0).margin(1e-6));
  }
  CHECK(worst < 1e-6);
  // The jaw really opened (chin down by 1 -> 18 degrees) and the corner really moved.
  runtime::sample(take, 500.0, pose, &cursor);
  CHECK(2.0 * std::asin(pose.bones[jaw].rotation.x) * 180.0 / 3.14159265 ==
        Approx(18.0).margin(0.2));
  runtime::sample(take, 250.0, pose, &cursor);
  CHECK(pose.bones[corner].translation.x == Approx(0.8 * 0.012).margin(1e-4));

  // And back to a clip: the same values on the video's time base.
  const Clip back = takeToClip(loaded, take);
  CHECK(back.channels() == layout);
  CHECK(back[5].time_ms == mapped_a.bones[5].time_ms);
  CHECK(back[5].values[layout.index("chin.ty")] ==
        Approx(mapped_a.bones[5].values[layout.index("chin.ty")]).margin(1e-7));
}

TEST_CASE("gaps in bone channels hold the previous sample and lost values are kept") {
  Clip bones{ChannelLayout({"jaw.qw", "jaw.qx", "jaw.qy", "jaw.qz", "lip.tx", "lip.ty", "lip.tz"})};
  for (int i = 0; i < 4; ++i) {
    Frame f(i * 40, 7);
    const double half = 0.1 * i;
    // Alternating quaternion signs: the builder keeps them on one hemisphere.
    const double sign = i % 2 ? -1.0 : 1.0;
    for (auto [c, v] : {std::pair{0, sign * std::cos(half)},
                        {1, sign * std::sin(half)},
                        {2, 0.0},
                        {3, 0.0},
                        {4, 0.001 * i},
                        {5, 0.0},
                        {6, 0.0}}) {
      f.set(c, v);
    }
    bones.append(f);
  }
  for (int c = 4; c < 7; ++c) bones.frameAt(2).states[c] = ValueState::missing;
  for (int c = 0; c < 4; ++c) bones.frameAt(3).states[c] = ValueState::lost;
  const AnimationBuild build = buildAnimation({{"t", 0, &bones}});
  const runtime::Take& take = build.animation.takes[0];
  CHECK(take.translations[1][2].x == Approx(0.001f));  // held from frame 1
  CHECK(take.translations[1][3].x == Approx(0.003f));
  CHECK(take.rotations[0][3].x == Approx(std::sin(0.3f)));  // lost: value kept, sign aligned
  for (const auto& q : take.rotations[0]) CHECK(q.w > 0.0f);
  CHECK(build.summary.unreal_held == 1);
  CHECK(build.summary.unreal_kept == 1);
  CHECK_FALSE(take.hasHeadRotation());
}

TEST_CASE("takes that cannot be written are refused with the take named and nothing written") {
  test::TempDir dir;
  const Clip face = faceClip(0, 10);
  const auto mapped = rig::mapToBones(defaultRig(), face);
  SECTION("a frame before the take's start") {
    CHECK_THROWS_WITH(
        buildAnimation({{"early", 100, &mapped.bones}}),
        Catch::Contains("take 'early'") && Catch::Contains("before the take's start"));
  }
  SECTION("two takes with one name") {
    CHECK_THROWS_WITH(buildAnimation({{"a", 0, &mapped.bones}, {"a", 0, &mapped.bones}}),
                      Catch::Contains("appears twice"));
  }
  SECTION("an empty take") {
    const Clip empty{mapped.bones.channels()};
    CHECK_THROWS_WITH(buildAnimation({{"empty", 0, &empty}}), Catch::Contains("no frames"));
  }
  SECTION("takes mapped through different rigs") {
    rig::RigProfile other = defaultRig();
    other.bones.pop_back();
    const auto fewer = rig::mapToBones(other, face);
    CHECK_THROWS_WITH(buildAnimation({{"a", 0, &mapped.bones}, {"b", 0, &fewer.bones}}),
                      Catch::Contains("take 'b'") && Catch::Contains("same rig"));
  }
  SECTION("a clip that is not bone channels") {
    CHECK_THROWS_WITH(buildAnimation({{"raw", 0, &face}}),
                      Catch::Contains("'brow_right_a.x' is not a bone channel"));
  }
  SECTION("an animation that breaks a format rule is not written") {
    runtime::Animation bad = buildAnimation({{"a", 0, &mapped.bones}}).animation;
    bad.takes[0].times_ms[1] = bad.takes[0].times_ms[0];
    CHECK_THROWS_WITH(writeAnimationFile(bad, dir / "bad.ilmeanim"),
                      Catch::Contains("bad.ilmeanim") && Catch::Contains("must increase"));
    CHECK(std::filesystem::is_empty(dir.path()));
  }
}

TEST_CASE("reading a damaged or foreign animation file names it") {
  test::TempDir dir;
  test::writeText(dir / "notes.ilmeanim", "hello");
  CHECK_THROWS_WITH(readAnimationFile(dir / "notes.ilmeanim"),
                    Catch::Contains("notes.ilmeanim") && Catch::Contains("not an Ilme animation"));
  CHECK_THROWS_AS(readAnimationFile(dir / "none.ilmeanim"), InputError);
}
