// Speed of the synthetic capture generator (goal: a 60 s 720p30 capture in under a minute).
// Usage: synth_capture [DURATION_S [WIDTHxHEIGHT [PRESET [CRF [NOISE]]]]]
//        (default 60 s, 1280x720, the CaptureOptions defaults)
// Prints the wall time of the whole capture (render + encode + audio + sensors + truth), the
// time of rendering alone, and their ratios to real time.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "ilme/synth/capture.hpp"

int main(int argc, char** argv) {
  using Clock = std::chrono::steady_clock;
  ilme::synth::CaptureOptions options;
  options.seed = 7;
  options.duration_s = argc > 1 ? std::atof(argv[1]) : 60.0;
  if (argc > 2) std::sscanf(argv[2], "%dx%d", &options.width, &options.height);
  if (argc > 3) options.preset = argv[3];
  if (argc > 4) options.crf = std::atoi(argv[4]);
  if (argc > 5) options.face.noise_luma = std::atof(argv[5]);

  const auto folder = std::filesystem::temp_directory_path() / "ilme-bench-synth";
  std::filesystem::remove_all(folder);

  // Rendering alone (no encoding, no files).
  const ilme::synth::CaptureScript script(options.seed, options.duration_s);
  const auto layout = ilme::synth::captureLayout(options);
  ilme::synth::FaceRenderOptions face = options.face;
  face.width = options.width;
  face.height = options.height;
  face.seed = options.seed;
  const auto setup_start = Clock::now();
  ilme::synth::FaceRenderer renderer(face, layout, script);
  const double setup_s = std::chrono::duration<double>(Clock::now() - setup_start).count();
  const auto times = ilme::synth::captureFrameTimes(options);
  std::vector<std::uint8_t> luma(static_cast<std::size_t>(options.width) * options.height);
  std::vector<ilme::synth::MarkerTruth> truth;
  const auto render_start = Clock::now();
  for (std::size_t f = 0; f < times.size(); ++f) {
    renderer.render(times[f] / 1000.0, static_cast<std::int64_t>(f), luma.data(), truth);
  }
  const double render_s = std::chrono::duration<double>(Clock::now() - render_start).count();

  const auto start = Clock::now();
  const auto summary = ilme::synth::generateCapture(options, folder);
  const double total_s = std::chrono::duration<double>(Clock::now() - start).count();

  std::printf(
      "synthetic capture %dx%d, %.0f s at %.0f fps, x264 %s crf %d, noise %.1f: "
      "%lld frames, %.1f MB video\n",
      options.width, options.height, options.duration_s, options.fps, options.preset.c_str(),
      options.crf, options.face.noise_luma, static_cast<long long>(summary.frames),
      summary.video_bytes / 1e6);
  std::printf("  face setup            %.2f s\n", setup_s);
  std::printf("  render only           %.1f s  (%.0f fps, %.2f ms/frame)\n", render_s,
              summary.frames / render_s, 1000.0 * render_s / summary.frames);
  std::printf("  whole capture         %.1f s  (%.0f fps, %.2f of real time; goal < 1.0)\n",
              total_s, summary.frames / total_s, total_s / options.duration_s);
  std::printf("  render share          %.2f of the whole\n", render_s / total_s);
  if (std::getenv("ILME_BENCH_KEEP") == nullptr) std::filesystem::remove_all(folder);
  return 0;
}
