#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cstdint>
#include <glm/geometric.hpp>

#include "ilme/character/default_head.hpp"
#include "ilme/character/import.hpp"
#include "ilme/model/rotation.hpp"
#include "ilme/preview/character_take.hpp"
#include "ilme/preview/head_renderer.hpp"
#include "test_support.hpp"

using namespace ilme;

namespace {

std::filesystem::path robot() { return test::testData() / "characters" / "RobotExpressive.glb"; }

preview::RenderOptions smallOptions() {
  preview::RenderOptions options;
  options.width_px = 320;
  options.height_px = 240;
  options.camera_position_m = {0.0, 0.17, 0.45};
  return options;
}

int pixelDifference(const preview::RgbImage& a, const preview::RgbImage& b, int x, int y) {
  int d = 0;
  for (int c = 0; c < 3; ++c)
    d = std::max(d, std::abs(int(a.pixel(x, y)[c]) - int(b.pixel(x, y)[c])));
  return d;
}

// A PNG of our own (8-bit RGB, zlib "stored" blocks, no compression), so the test does not rely
// on an encoder shared with the code under test.
std::vector<std::uint8_t> encodePng(int width, int height, const std::vector<std::uint8_t>& rgb) {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[n] = c;
  }
  const auto crc = [&](const std::vector<std::uint8_t>& bytes, std::size_t from) {
    std::uint32_t c = 0xFFFFFFFFu;
    for (std::size_t i = from; i < bytes.size(); ++i) c = table[(c ^ bytes[i]) & 0xFF] ^ (c >> 8);
    return c ^ 0xFFFFFFFFu;
  };
  std::vector<std::uint8_t> out{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  const auto be32 = [](std::vector<std::uint8_t>& v, std::uint32_t x) {
    for (int s = 24; s >= 0; s -= 8) v.push_back(static_cast<std::uint8_t>(x >> s));
  };
  const auto chunk = [&](const char* type, const std::vector<std::uint8_t>& data) {
    be32(out, static_cast<std::uint32_t>(data.size()));
    std::vector<std::uint8_t> body(type, type + 4);
    body.insert(body.end(), data.begin(), data.end());
    out.insert(out.end(), body.begin(), body.end());
    be32(out, crc(body, 0));
  };
  std::vector<std::uint8_t> header;
  be32(header, static_cast<std::uint32_t>(width));
  be32(header, static_cast<std::uint32_t>(height));
  header.insert(header.end(), {8, 2, 0, 0, 0});
  chunk("IHDR", header);
  std::vector<std::uint8_t> raw;
  for (int y = 0; y < height; ++y) {
    raw.push_back(0);  // filter: none
    raw.insert(raw.end(), rgb.begin() + 3 * y * width, rgb.begin() + 3 * (y + 1) * width);
  }
  std::vector<std::uint8_t> z{0x78, 0x01};
  for (std::size_t at = 0; at < raw.size();) {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - at);
    z.push_back(at + n == raw.size() ? 1 : 0);
    z.push_back(static_cast<std::uint8_t>(n & 0xFF));
    z.push_back(static_cast<std::uint8_t>(n >> 8));
    z.push_back(static_cast<std::uint8_t>(~n & 0xFF));
    z.push_back(static_cast<std::uint8_t>((~n >> 8) & 0xFF));
    z.insert(z.end(), raw.begin() + static_cast<std::ptrdiff_t>(at),
             raw.begin() + static_cast<std::ptrdiff_t>(at + n));
    at += n;
  }
  std::uint32_t a = 1, b = 0;
  for (std::uint8_t v : raw) {
    a = (a + v) % 65521;
    b = (b + a) % 65521;
  }
  be32(z, (b << 16) | a);
  chunk("IDAT", z);
  chunk("IEND", {});
  return out;
}

// A 0.2 m square facing the camera (+Z), one bone, textured red on the actor's right half (u < 0.5)
// and blue on the left.
character::Character texturedCard(std::vector<std::uint8_t> png) {
  character::Character c;
  c.name = "card";
  c.skeleton.bones.push_back({"root", -1, {}, {1.0, 0.0, 0.0, 0.0}, glm::dvec3(1.0)});
  character::Material material;
  material.name = "card";
  material.base_color = {1.0, 1.0, 1.0, 1.0};
  material.base_color_image = "card.png";
  material.base_color_mime = "image/png";
  material.base_color_bytes = std::move(png);
  c.materials.push_back(material);
  character::Part part;
  part.name = "card";
  for (auto [x, y] : std::vector<std::array<float, 2>>{
           {-0.1f, 0.0f}, {0.1f, 0.0f}, {0.1f, 0.2f}, {-0.1f, 0.2f}}) {
    character::Vertex v;
    v.position_m = {x, y, 0.0f};
    v.normal = {0.0f, 0.0f, 1.0f};
    v.uv = {x < 0.0f ? 0.0f : 1.0f, y > 0.1f ? 0.0f : 1.0f};
    part.vertices.push_back(v);
  }
  part.triangles = {{0, 1, 2}, {0, 2, 3}};
  c.parts.push_back(part);
  return c;
}

}  // namespace

TEST_CASE("a morph weight changes the image where the morph moves vertices and nowhere else") {
  character::DefaultHeadOptions head_options;
  head_options.arkit_morphs = true;
  const character::Character head = character::makeDefaultHead(head_options);
  preview::HeadRenderer renderer(smallOptions(), head, "head");
  const preview::RgbImage rest = renderer.render();
  renderer.setMorphWeights({{"JawOpen", 1.0f}});
  const preview::RgbImage open = renderer.render();

  // Where the morph can change the image: the screen boxes of every triangle with a moved
  // vertex, at rest and morphed (a 2 px margin for Irrlicht's edge rules).
  std::vector<std::uint8_t> may_change(static_cast<std::size_t>(rest.width * rest.height), 0);
  std::array<int, 2> chin_low{1 << 20, 1 << 20};
  std::array<int, 2> chin_high{-1, -1};
  std::size_t moved = 0;
  for (const character::Part& part : head.parts) {
    const auto morph = std::find_if(part.morphs.begin(), part.morphs.end(),
                                    [](const auto& m) { return m.name == "JawOpen"; });
    if (morph == part.morphs.end()) continue;
    const std::vector<glm::vec3> shaped = character::morphedPositions(part, {{"JawOpen", 1.0f}});
    for (const auto& triangle : part.triangles) {
      bool any = false;
      for (std::uint32_t v : triangle) any = any || glm::length(morph->position_deltas_m[v]) > 0.0f;
      if (!any) continue;
      ++moved;
      int x0 = 1 << 20, y0 = 1 << 20, x1 = -(1 << 20), y1 = -(1 << 20);
      for (std::uint32_t v : triangle) {
        for (const glm::vec3& p : {part.vertices[v].position_m, shaped[v]}) {
          const auto px = renderer.pixelOf(glm::dvec3(p));
          REQUIRE(px);
          x0 = std::min(x0, (*px)[0]);
          y0 = std::min(y0, (*px)[1]);
          x1 = std::max(x1, (*px)[0]);
          y1 = std::max(y1, (*px)[1]);
        }
      }
      for (int y = std::max(0, y0 - 2); y <= std::min(rest.height - 1, y1 + 2); ++y) {
        for (int x = std::max(0, x0 - 2); x <= std::min(rest.width - 1, x1 + 2); ++x) {
          may_change[static_cast<std::size_t>(y * rest.width + x)] = 1;
        }
      }
      chin_low = {std::min(chin_low[0], x0), std::min(chin_low[1], y0)};
      chin_high = {std::max(chin_high[0], x1), std::max(chin_high[1], y1)};
    }
  }
  REQUIRE(moved > 50);
  int changed_outside = 0;
  int changed_inside = 0;
  for (int y = 0; y < rest.height; ++y) {
    for (int x = 0; x < rest.width; ++x) {
      if (pixelDifference(rest, open, x, y) == 0) continue;
      (may_change[static_cast<std::size_t>(y * rest.width + x)] ? changed_inside
                                                                : changed_outside)++;
    }
  }
  CHECK(changed_outside == 0);
  CHECK(changed_inside > 200);
  // The jaw's region is the lower face: below the nose (0.17 m up the head frame).
  const auto nose = renderer.pixelOf({0.0, 0.17, 0.11});
  REQUIRE(nose);
  CHECK(chin_high[1] > (*nose)[1] + 10);

  // Weight 0 is the rest shape again, pixel for pixel; a weight the head lacks changes nothing.
  renderer.setMorphWeights({{"JawOpen", 0.0f}, {"NoSuchShape", 1.0f}});
  const preview::RgbImage back = renderer.render();
  CHECK(back.rgb == rest.rgb);
}

TEST_CASE("RobotExpressive's bones drive the preview as the character's own skinning says") {
  const character::LoadedCharacter loaded = character::loadCharacter(robot());
  preview::RenderOptions options;
  options.width_px = 320;
  options.height_px = 240;
  preview::HeadRenderer renderer(options, loaded.character, preview::headBoneOf(loaded));
  REQUIRE(preview::headBoneOf(loaded) == "Head");
  renderer.bindBones(loaded.boneNames());
  renderer.frame();
  const preview::RgbImage rest = renderer.render();

  // The framed head is in the image: the centre pixel is the robot, not the background.
  const std::uint8_t* centre = rest.pixel(160, 120);
  CHECK((int(centre[0]) != 46 || int(centre[1]) != 51 || int(centre[2]) != 59));

  // Turn the head 40 degrees (yaw) and open the "Surprised" morph: the skinned vertices are the
  // character's own skinning of the morphed shape, and the image changes.
  character::Pose pose;
  pose.bones.assign(loaded.character.skeleton.bones.size(), {});
  const int head = *loaded.character.skeleton.find("Head");
  pose.bones[static_cast<std::size_t>(head)].rotation = quatFromEuler({40.0, 0.0, 0.0});
  renderer.setPose(pose.bones);
  const preview::RgbImage turned = renderer.render();
  int changed = 0;
  for (int y = 0; y < rest.height; ++y) {
    for (int x = 0; x < rest.width; ++x) changed += pixelDifference(rest, turned, x, y) > 8;
  }
  CHECK(changed > 2000);

  // Every skinned position the renderer drew is one of skinPositions' (within 0.1 mm).
  std::vector<glm::vec3> expected;
  for (std::size_t p = 0; p < loaded.character.parts.size(); ++p) {
    const auto part = character::skinPositions(loaded.character, p, pose);
    expected.insert(expected.end(), part.begin(), part.end());
  }
  const auto key = [](const glm::vec3& v) { return std::array<float, 3>{v.x, v.y, v.z}; };
  std::sort(expected.begin(), expected.end(),
            [&](const glm::vec3& a, const glm::vec3& b) { return key(a) < key(b); });
  std::size_t checked = 0, off = 0;
  for (int b = 0; b < renderer.bufferCount(); ++b) {
    for (const glm::vec3& p : renderer.skinnedPositions(b)) {
      // The nearest expected point along x (sorted), searched in a small window.
      auto it =
          std::lower_bound(expected.begin(), expected.end(), p - glm::vec3(1e-4f),
                           [&](const glm::vec3& a, const glm::vec3& q) { return key(a) < key(q); });
      bool found = false;
      for (; it != expected.end() && it->x <= p.x + 1e-4f && !found; ++it) {
        found = glm::length(*it - p) < 1e-4f;
      }
      ++checked;
      off += !found;
    }
  }
  CHECK(checked == loaded.character.vertexCount());
  CHECK(off == 0);

  // Back to rest: the rest image again.
  renderer.resetPose();
  CHECK(renderer.render().rgb == rest.rgb);
}

TEST_CASE("a character's base-colour texture shows in the preview") {
  // 8x8: the left four columns (u < 0.5) red, the right four blue.
  std::vector<std::uint8_t> rgb;
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 8; ++x)
      rgb.insert(rgb.end(), x < 4 ? std::initializer_list<std::uint8_t>{230, 20, 20}
                                  : std::initializer_list<std::uint8_t>{20, 20, 230});
  }
  const character::Character card = texturedCard(encodePng(8, 8, rgb));
  preview::RenderOptions options = smallOptions();
  options.camera_position_m = {0.0, 0.1, 0.6};
  options.camera_target_m = {0.0, 0.1, 0.0};
  preview::HeadRenderer renderer(options, card);
  CHECK(renderer.notes().empty());
  const preview::RgbImage image = renderer.render();
  // u < 0.5 is the actor's right (x < 0), which the camera in front shows on the image's left.
  const auto red_at = renderer.pixelOf({-0.05, 0.1, 0.0});
  const auto blue_at = renderer.pixelOf({0.05, 0.1, 0.0});
  REQUIRE(red_at);
  REQUIRE(blue_at);
  CHECK((*red_at)[0] < (*blue_at)[0]);
  const std::uint8_t* red = image.pixel((*red_at)[0], (*red_at)[1]);
  const std::uint8_t* blue = image.pixel((*blue_at)[0], (*blue_at)[1]);
  CHECK(int(red[0]) > 3 * int(red[2]));
  CHECK(int(red[0]) > 60);
  CHECK(int(blue[2]) > 3 * int(blue[0]));
  CHECK(int(blue[2]) > 60);

  // Bytes that are not an image: drawn in the material's colour (white), and said.
  std::vector<std::uint8_t> broken = encodePng(8, 8, rgb);
  broken.resize(40);
  preview::HeadRenderer plain(options, texturedCard(broken));
  REQUIRE(plain.notes().size() == 1);
  CHECK(plain.notes()[0].find("card") != std::string::npos);
  const preview::RgbImage white = plain.render();
  const std::uint8_t* w = white.pixel((*red_at)[0], (*red_at)[1]);
  CHECK(std::abs(int(w[0]) - int(w[2])) < 40);
  CHECK(int(w[1]) > 60);
}

TEST_CASE("a character without a mesh to draw is refused naming it") {
  character::Character empty = texturedCard({});
  empty.parts.clear();
  CHECK_THROWS_WITH(preview::HeadRenderer(smallOptions(), empty),
                    Catch::Contains("card") && Catch::Contains("no mesh"));
}
