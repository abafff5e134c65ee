// Export and preview speed: builds the default head, writes a 10-minute take at 60 samples a
// second as glb, bvh, channel CSV and Live Link CSV, and renders frames of the head offscreen.
// Prints figures measured in this run; never fails on timing.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "ilme/character/b3d.hpp"
#include "ilme/character/default_head.hpp"
#include "ilme/export/gltf.hpp"
#include "ilme/export/text_formats.hpp"
#include "ilme/model/rotation.hpp"
#include "ilme/preview/head_renderer.hpp"

using namespace ilme;
using Clock = std::chrono::steady_clock;

namespace {

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

exporter::TakeTracks longTake(int samples) {
  exporter::TakeTracks take;
  take.name = "long";
  const auto& bones = character::defaultRigBones();
  for (const std::string& bone : bones) {
    exporter::BoneTrack track{bone, {}, {}};
    const bool rotates = bone == "neck" || bone == "jaw";
    for (int i = 0; i < samples; ++i) {
      const double u = std::sin(i * 0.05);
      if (rotates) {
        track.rotations.push_back(quatFromEuler({5.0 * u, 10.0 * u, 2.0 * u}));
      } else {
        track.translations_m.push_back({0.002 * u, 0.004 * u, 0.001 * u});
      }
    }
    take.bones.push_back(track);
  }
  for (int i = 0; i < samples; ++i) take.times_ms.push_back(std::llround(i * 1000.0 / 60.0));
  return take;
}

}  // namespace

int main() {
  auto start = Clock::now();
  const character::Character head = character::makeDefaultHead();
  const double make_s = secondsSince(start);
  start = Clock::now();
  const auto b3d = character::encodeB3d(head);
  const double b3d_s = secondsSince(start);
  std::printf(
      "default head: %zu triangles, %zu vertices; built in %.1f ms, b3d %zu bytes in %.1f ms\n",
      head.triangleCount(), head.vertexCount(), make_s * 1e3, b3d.size(), b3d_s * 1e3);

  const int samples = 10 * 60 * 60;  // 10 minutes at 60 Hz
  const exporter::TakeTracks take = longTake(samples);
  const auto dir = std::filesystem::temp_directory_path() / "ilme-export-bench";
  std::filesystem::create_directories(dir);
  const auto report = [&](const char* what, double seconds, const std::filesystem::path& file) {
    std::printf("%-9s 10 min at 60 Hz, 14 bones: %7.1f ms, %6.1f MB, %.0fx real time\n", what,
                seconds * 1e3, std::filesystem::file_size(file) / 1e6, 600.0 / seconds);
  };
  start = Clock::now();
  exporter::writeGlb(head, {take}, {}, dir / "a.glb");
  report("glb", secondsSince(start), dir / "a.glb");
  start = Clock::now();
  exporter::writeBvh(head, take, {}, dir / "a.bvh");
  report("bvh", secondsSince(start), dir / "a.bvh");
  start = Clock::now();
  exporter::writeChannelCsv(head, {take}, dir / "a.csv");
  report("csv", secondsSince(start), dir / "a.csv");
  start = Clock::now();
  exporter::writeLiveLinkCsv(head, take, 0, {}, dir / "l.csv");
  report("livelink", secondsSince(start), dir / "l.csv");

  preview::RenderOptions view;  // 640x480
  preview::HeadRenderer renderer(view);
  renderer.bindBones(character::defaultRigBones());
  std::vector<character::BonePose> pose(character::defaultRigBones().size());
  const int frames = 300;
  start = Clock::now();
  for (int f = 0; f < frames; ++f) {
    pose[11].rotation = quatFromEuler({0.0, 10.0 + 10.0 * std::sin(f * 0.2), 0.0});
    renderer.setPose(pose);
    renderer.render();
  }
  const double render_s = secondsSince(start);
  std::printf(
      "preview 640x480 (Burning's Video, read back): %.0f fps, %.2f ms a frame, %.1fx a 30 fps "
      "take\n",
      frames / render_s, render_s / frames * 1e3, frames / render_s / 30.0);
  // As the studio's preview plays with "Follow neck": one render per tick, then the skinned
  // bounds aim the camera at the head's centre for the next one.
  start = Clock::now();
  glm::dvec3 target = view.camera_target_m;
  for (int f = 0; f < frames; ++f) {
    pose[11].rotation = quatFromEuler({0.0, 10.0 + 10.0 * std::sin(f * 0.2), 0.0});
    renderer.setPose(pose);
    renderer.render();
    const auto bounds = renderer.bounds();
    target = 0.5 * (bounds[0] + bounds[1]);
    renderer.setCamera(target + glm::dvec3(0.0, 0.0, 0.6), target, view.vertical_fov_deg);
  }
  const double follow_s = secondsSince(start);
  std::printf(
      "preview 640x480 following the neck (render + bounds + camera): %.0f fps, %.2f ms a "
      "frame (the studio's goal: 60 fps)\n",
      frames / follow_s, follow_s / frames * 1e3);
  std::filesystem::remove_all(dir);
  return 0;
}
