#include <catch2/catch.hpp>
#include <cstring>
#include <fstream>

#include "ilme/runtime/animation.hpp"
#include "test_support.hpp"

using namespace ilme::runtime;

namespace {

Animation sampleAnimation() {
  Animation animation;
  animation.bones = {{"neck", kRotation},
                     {"jaw", kRotation},
                     {"lip_upper", kTranslation},
                     {"chin", kRotation | kTranslation}};
  for (int k = 0; k < 2; ++k) {
    Take take;
    take.name = k == 0 ? "hello" : "take \xc3\xa4";  // UTF-8 names survive
    take.start_ms = 1500 + 60000 * k;
    for (int i = 0; i < 50; ++i) {
      take.times_ms.push_back(i * 33 + (i % 3));
    }
    const std::size_t n = take.times_ms.size();
    take.rotations.resize(4);
    take.translations.resize(4);
    for (std::size_t i = 0; i < n; ++i) {
      const float a = 0.01f * static_cast<float>(i) + 0.3f * static_cast<float>(k);
      take.rotations[0].push_back(glm::normalize(glm::quat(1.0f, a, 0.0f, 0.1f)));
      take.rotations[1].push_back(glm::normalize(glm::quat(1.0f, -a, 0.2f, 0.0f)));
      take.translations[2].push_back(glm::vec3(a, -a, 0.001f * static_cast<float>(i)));
      take.rotations[3].push_back(glm::normalize(glm::quat(0.5f, 0.1f, a, -a)));
      take.translations[3].push_back(glm::vec3(0.0f, 1e-7f * static_cast<float>(i), 3.5f));
    }
    if (k == 1) {
      for (std::size_t i = 0; i < n; ++i) {
        take.head_rotations.push_back(glm::normalize(glm::quat(1.0f, 0.0f, 0.01f * i, 0.0f)));
      }
    }
    animation.takes.push_back(take);
  }
  return animation;
}

std::vector<std::uint8_t> encoded(const Animation& animation) {
  std::vector<std::uint8_t> bytes;
  REQUIRE(encodeAnimation(animation, bytes));
  return bytes;
}

void writeBytes(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

TEST_CASE("an animation saved and loaded again is the same bit for bit") {
  ilme::test::TempDir dir;
  const Animation original = sampleAnimation();
  const std::string path = (dir / "a.ilmeanim").string();
  REQUIRE(saveAnimation(original, path));
  Animation loaded;
  const Result result = loadAnimation(path, loaded);
  INFO(result.message);
  REQUIRE(result);
  REQUIRE(loaded.bones.size() == 4);
  CHECK(loaded.bones[3].name == "chin");
  CHECK(loaded.bones[3].channels == (kRotation | kTranslation));
  REQUIRE(loaded.takes.size() == 2);
  for (std::size_t k = 0; k < 2; ++k) {
    const Take& a = original.takes[k];
    const Take& b = loaded.takes[k];
    CHECK(a.name == b.name);
    CHECK(a.start_ms == b.start_ms);
    CHECK(a.times_ms == b.times_ms);
    CHECK(a.rotations == b.rotations);
    CHECK(a.translations == b.translations);
    CHECK(a.head_rotations == b.head_rotations);
  }
  CHECK_FALSE(loaded.takes[0].hasHeadRotation());
  CHECK(loaded.findTake("take \xc3\xa4") == &loaded.takes[1]);
  CHECK(loaded.findBone("lip_upper") == 2);
  CHECK(loaded.findBone("nose") == -1);
  // Re-encoding the loaded animation gives the same bytes.
  CHECK(encoded(loaded) == encoded(original));
}

TEST_CASE("the file starts with the magic, the version and its own size, little-endian") {
  const auto bytes = encoded(sampleAnimation());
  REQUIRE(bytes.size() > 36);
  CHECK(std::memcmp(bytes.data(), "ILMEANIM", 8) == 0);
  CHECK(bytes[8] == 1);
  CHECK(bytes[9] == 0);
  CHECK(bytes[12] == 32);  // header size
  std::uint64_t size = 0;
  for (int i = 0; i < 8; ++i) size |= std::uint64_t(bytes[16 + i]) << (8 * i);
  CHECK(size == bytes.size());
  CHECK(bytes[24] == 4);  // bones
  CHECK(bytes[28] == 2);  // takes
}

TEST_CASE("a file of another format version is refused with its version in the message") {
  auto bytes = encoded(sampleAnimation());
  bytes[8] = 3;
  Animation animation;
  const Result result = decodeAnimation(bytes.data(), bytes.size(), animation, "walk.ilmeanim");
  CHECK(result.code == ErrorCode::unsupported_version);
  CHECK_THAT(result.message, Catch::Contains("walk.ilmeanim") && Catch::Contains("version 3") &&
                                 Catch::Contains("reads versions 1 to 2"));
  CHECK(animation.takes.empty());
}

TEST_CASE("a damaged, cut short or foreign file is refused and names the file") {
  const auto good = encoded(sampleAnimation());
  Animation animation;
  SECTION("one flipped bit in the samples fails the checksum") {
    auto bytes = good;
    bytes[bytes.size() / 2] ^= 0x10;
    const Result result = decodeAnimation(bytes.data(), bytes.size(), animation, "x.ilmeanim");
    CHECK(result.code == ErrorCode::corrupt);
    CHECK_THAT(result.message, Catch::Contains("x.ilmeanim") && Catch::Contains("checksum"));
  }
  SECTION("a file cut short says so") {
    for (std::size_t cut : {good.size() - 1, good.size() / 2, std::size_t(20), std::size_t(9)}) {
      const Result result = decodeAnimation(good.data(), cut, animation, "x.ilmeanim");
      INFO("cut at " << cut << ": " << result.message);
      CHECK(result.code == ErrorCode::corrupt);
    }
  }
  SECTION("another kind of file is not an animation") {
    const std::string text = "time_ms,jaw\n0,1\n";
    const Result result = decodeAnimation(reinterpret_cast<const std::uint8_t*>(text.data()),
                                          text.size(), animation, "x.csv");
    CHECK(result.code == ErrorCode::not_an_animation);
    CHECK_THAT(result.message, Catch::Contains("x.csv"));
    CHECK(decodeAnimation(nullptr, 0, animation).code == ErrorCode::not_an_animation);
  }
  SECTION("consistent checksum but impossible contents are still refused") {
    // Times that do not increase, with a recomputed size and checksum: the content check catches
    // it.
    Animation bad = sampleAnimation();
    std::vector<std::uint8_t> bytes = good;
    // Locate the first take's first two times (after header and bones) and swap them.
    std::size_t pos = 32;
    for (const auto& bone : bad.bones) pos += 2 + bone.name.size() + 2;
    pos += 2 + bad.takes[0].name.size() + 8 + 4 + 4;
    std::swap_ranges(bytes.begin() + pos, bytes.begin() + pos + 4, bytes.begin() + pos + 4);
    // Recompute the CRC the way the format defines it (CRC-32, IEEE, like zlib).
    std::uint32_t crc = 0xffffffffu;
    for (std::size_t i = 0; i + 4 < bytes.size(); ++i) {
      crc ^= bytes[i];
      for (int k = 0; k < 8; ++k) crc = (crc & 1u) ? (crc >> 1) ^ 0xEDB88320u : crc >> 1;
    }
    crc ^= 0xffffffffu;
    for (int i = 0; i < 4; ++i) bytes[bytes.size() - 4 + i] = std::uint8_t(crc >> (8 * i));
    const Result result = decodeAnimation(bytes.data(), bytes.size(), animation, "x.ilmeanim");
    CHECK(result.code == ErrorCode::corrupt);
    CHECK_THAT(result.message, Catch::Contains("does not come after"));
  }
  CHECK(animation.takes.empty());  // nothing half-loaded
}

TEST_CASE("loading a missing file reports cannot_open and the throwing variant throws it") {
  ilme::test::TempDir dir;
  Animation animation;
  const std::string path = (dir / "none.ilmeanim").string();
  CHECK(loadAnimation(path, animation).code == ErrorCode::cannot_open);
  try {
    loadAnimationOrThrow(path);
    FAIL("no exception");
  } catch (const AnimationError& error) {
    CHECK(error.code() == ErrorCode::cannot_open);
    CHECK_THAT(error.what(), Catch::Contains("none.ilmeanim"));
  }
  writeBytes(dir / "empty.ilmeanim", {});
  CHECK(loadAnimation((dir / "empty.ilmeanim").string(), animation).code ==
        ErrorCode::not_an_animation);
}

TEST_CASE("an animation that breaks a rule is not written and the rule is named") {
  std::vector<std::uint8_t> bytes;
  Animation a = sampleAnimation();
  SECTION("times must increase") {
    a.takes[0].times_ms[3] = a.takes[0].times_ms[2];
    CHECK_THAT(encodeAnimation(a, bytes).message,
               Catch::Contains("take 'hello'") && Catch::Contains("must increase"));
  }
  SECTION("channel sizes must match the samples") {
    a.takes[1].translations[2].pop_back();
    CHECK_THAT(encodeAnimation(a, bytes).message, Catch::Contains("lip_upper"));
  }
  SECTION("take names must be unique") {
    a.takes[1].name = "hello";
    CHECK_THAT(encodeAnimation(a, bytes).message, Catch::Contains("unique"));
  }
  SECTION("rotations must be finite unit quaternions") {
    a.takes[0].rotations[1][4] = glm::quat(2.0f, 0.0f, 0.0f, 0.0f);
    CHECK_THAT(encodeAnimation(a, bytes).message, Catch::Contains("'jaw'"));
  }
  CHECK(encodeAnimation(a, bytes).code == ErrorCode::invalid_data);
  ilme::test::TempDir dir;
  CHECK(saveAnimation(a, (dir / "bad.ilmeanim").string()).code == ErrorCode::invalid_data);
  CHECK_FALSE(std::filesystem::exists(dir / "bad.ilmeanim"));
}

TEST_CASE("morph target weights round trip as format version 2; bones only stays version 1") {
  Animation animation = sampleAnimation();
  auto bones_only = encoded(animation);
  CHECK(bones_only[8] == 1);
  animation.morphs = {"JawOpen", "MouthSmileLeft"};
  for (auto& take : animation.takes) {
    take.morph_weights.assign(2, std::vector<float>(take.times_ms.size()));
    for (std::size_t i = 0; i < take.times_ms.size(); ++i) {
      take.morph_weights[0][i] = 0.1f * static_cast<float>(i);
      take.morph_weights[1][i] = 1.0f - 0.05f * static_cast<float>(i);
    }
  }
  const auto bytes = encoded(animation);
  CHECK(bytes[8] == 2);
  Animation loaded;
  REQUIRE(decodeAnimation(bytes.data(), bytes.size(), loaded, "m.ilmeanim").ok());
  CHECK(loaded.morphs == animation.morphs);
  CHECK(loaded.findMorph("MouthSmileLeft") == 1);
  REQUIRE(loaded.takes.size() == animation.takes.size());
  CHECK(loaded.takes[0].morph_weights == animation.takes[0].morph_weights);
  // Linear between samples, the ends held.
  const Take& take = loaded.takes[0];
  const double mid = 0.5 * (take.times_ms[0] + take.times_ms[1]);
  CHECK(sampleMorph(take, 0, mid) == Approx(0.05f));
  CHECK(sampleMorph(take, 0, -100.0) == Approx(0.0f));
  CHECK(sampleMorph(take, 7, mid) == 0.0f);
  // The bones-only file still loads, with no morph targets.
  Animation old;
  REQUIRE(decodeAnimation(bones_only.data(), bones_only.size(), old, "old.ilmeanim").ok());
  CHECK(old.morphs.empty());
  // A take with the wrong number of weights is refused naming the morph target.
  animation.takes[0].morph_weights[1].pop_back();
  std::vector<std::uint8_t> out;
  const Result bad = encodeAnimation(animation, out);
  CHECK(bad.code == ErrorCode::invalid_data);
  CHECK_THAT(bad.message, Catch::Contains("MouthSmileLeft"));
}
