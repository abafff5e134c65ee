// The streamed steps of `ilme process` (pipeline/take_stream.hpp) against their whole-clip
// counterparts: the same gap filling, bones, tracks CSV and animation file, in any chunking.
#include "ilme/pipeline/take_stream.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <random>

#include "ilme/animation/animation_file.hpp"
#include "ilme/markers/calibrate_video.hpp"
#include "ilme/markers/gap_fill.hpp"
#include "ilme/model/assets.hpp"
#include "ilme/model/clip_csv.hpp"
#include "ilme/pipeline/animate.hpp"
#include "ilme/rig/rig_profile.hpp"
#include "ilme/sensors/head_csv.hpp"
#include "ilme/synth/capture.hpp"
#include "test_support.hpp"

using namespace ilme;
namespace fs = std::filesystem;

namespace {

// Three markers, `frames` frames 33 or 34 ms apart, random lost spans (some at the start and the
// end, some long), one marker never observed when `with_dead` is set; some hidden frames too.
Clip randomTracks(unsigned seed, int frames, bool with_dead) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> pos(0.0, 640.0);
  std::uniform_int_distribution<int> die(0, 99);
  Clip tracks(tracksLayout({"a", "b", "c"}));
  std::vector<int> lost_left(3, 0);
  std::int64_t t = 0;
  for (int f = 0; f < frames; ++f) {
    Frame frame(t, 9);
    for (int k = 0; k < 3; ++k) {
      if (lost_left[k] == 0 && die(random) < 6) lost_left[k] = 1 + die(random) % (k == 1 ? 40 : 9);
      if (f == 0 && k == 2) lost_left[k] = 5;  // a span at the start
      ValueState state = ValueState::observed;
      if (lost_left[k] > 0) {
        state = ValueState::lost;
        --lost_left[k];
      } else if (die(random) < 2) {
        state = ValueState::hidden;
      }
      if (with_dead && k == 0) state = ValueState::lost;
      if (f >= frames - 3 && k == 1) state = ValueState::lost;  // a span at the end
      for (int d = 0; d < 3; ++d) frame.set(k * 3 + d, pos(random), state);
    }
    frame.confidence = {0.5f, 0.25f, 1.0f};
    tracks.append(frame);
    t += 33 + f % 2;
  }
  return tracks;
}

void checkSameFrames(const Clip& a, const Clip& b) {
  REQUIRE(a.size() == b.size());
  for (std::size_t f = 0; f < a.size(); ++f) {
    REQUIRE(a[f].time_ms == b[f].time_ms);
    REQUIRE(a[f].states == b[f].states);
    REQUIRE(a[f].values == b[f].values);  // bit for bit
    REQUIRE(a[f].confidence == b[f].confidence);
  }
}

// A synthetic capture, its calibration, its truth marker tracks (hidden made lost, as the tracker
// reports them) and its per-frame head truth.
struct Capture {
  test::TempDir dir;
  markers::Calibration calibration;
  Clip tracks;
  Clip head;
  double frame_interval_ms = 0;
};

const Capture& capture() {
  static const std::unique_ptr<Capture> cached = [] {
    auto c = std::make_unique<Capture>();
    synth::CaptureOptions options;
    options.seed = 23;
    options.duration_s = 8.0;
    options.width = 640;
    options.height = 360;
    options.fps = 30;
    const synth::CaptureSummary made = synth::generateCapture(options, c->dir / "capture");
    markers::CalibrateVideoOptions calibrate;
    calibrate.layout = synth::captureLayout(options);
    for (const auto& pose : made.calibration) {
      const auto ms = static_cast<std::int64_t>(std::llround(pose.time_s * 1000.0));
      const std::string name = pose.name;
      calibrate.times_ms[name == "neutral" ? 0 : name == "min" ? 1 : 2] = ms;
    }
    c->calibration = markers::calibrateVideo(c->dir / "capture" / "capture.mp4", calibrate);
    const Clip truth = readTracksCsv(c->dir / "capture" / "truth" / "markers.csv");
    c->tracks = Clip(truth.channels());
    for (Frame frame : truth.frames()) {
      for (ValueState& s : frame.states) {
        if (s == ValueState::hidden) s = ValueState::lost;
      }
      c->tracks.append(std::move(frame));
    }
    markers::fillGaps(c->tracks);
    c->head = sensors::readHeadCsv(c->dir / "capture" / "truth" / "head_frames.csv");
    c->frame_interval_ms = 1000.0 / options.fps;
    return c;
  }();
  return *cached;
}

struct Streamed {
  Clip tracks;  // as handed on in chunks
  Clip bones;
  rig::RigMappingSummary rig;
  animation::BuildSummary build;
  std::vector<std::int64_t> take_samples;
};

Streamed animateInChunks(const Capture& c, const pipeline::MarkerFilterSettings& smoothing,
                         const rig::RigProfile& rig, const std::vector<pipeline::Take>& takes,
                         std::size_t chunk, const fs::path& animation_file,
                         const fs::path& tracks_file,
                         const pipeline::AnimationFileStream::MorphBuilder& morphs = {}) {
  Streamed out;
  out.tracks = Clip(c.tracks.channels());
  pipeline::AnimationFileStream file(takes, &c.head, "capture", animation_file, morphs);
  pipeline::TracksCsvStream csv(c.tracks.channels(), tracks_file);
  bool first = true;
  pipeline::AnimateStream stream(
      c.tracks.channels(), c.calibration, smoothing, rig, &c.head, c.frame_interval_ms,
      [&](const pipeline::AnimatedChunk& ch) {
        REQUIRE(ch.tracks.size() == ch.bones.size());
        REQUIRE(ch.face.size() == ch.bones.size());
        if (first && !ch.bones.empty()) out.bones = Clip(ch.bones.channels());
        first = false;
        for (const Frame& f : ch.tracks.frames()) out.tracks.append(f);
        for (const Frame& f : ch.bones.frames()) out.bones.append(f);
        csv.add(ch.tracks);
        file.add(ch.bones);
      },
      chunk);
  for (const Frame& f : c.tracks.frames()) stream.push(f);
  stream.finish();
  file.finish();
  csv.commit();
  out.rig = stream.rigSummary();
  out.build = file.summary();
  for (std::size_t i = 0; i < takes.size(); ++i) out.take_samples.push_back(file.samples(i));
  return out;
}

}  // namespace

TEST_CASE("gap filling a stream of frames gives fillGaps's values, states and counts") {
  for (unsigned seed : {1u, 2u, 3u}) {
    for (std::int64_t max_gap_ms : {std::int64_t{0}, std::int64_t{300}}) {
      for (bool dead : {false, true}) {
        INFO("seed " << seed << ", max_gap_ms " << max_gap_ms << ", dead marker " << dead);
        const Clip raw = randomTracks(seed, 700, dead);
        Clip whole = raw;
        markers::GapFillOptions options;
        options.max_gap_ms = max_gap_ms;
        const markers::GapFillSummary expected = markers::fillGaps(whole, options);
        Clip streamed(raw.channels());
        pipeline::GapFillStream stream(raw.channels(), options,
                                       [&](Frame&& f) { streamed.append(std::move(f)); });
        for (const Frame& f : raw.frames()) stream.push(f);
        stream.finish();
        checkSameFrames(streamed, whole);
        CHECK(stream.summary().filled == expected.filled);
        CHECK(stream.summary().spans == expected.spans);
        CHECK(stream.summary().left_lost == expected.left_lost);
        CHECK(stream.summary().markers == expected.markers);
        // Only the frames of open spans are held: a dead marker holds every frame to the end.
        if (!dead) CHECK(stream.peakHeld() <= 45);
      }
    }
  }
}

TEST_CASE("gap filling a stream of one frame, or of none, hands on what fillGaps gives") {
  Clip one = randomTracks(9, 1, false);
  Clip whole = one;
  markers::fillGaps(whole);
  Clip streamed(one.channels());
  pipeline::GapFillStream stream(one.channels(), {},
                                 [&](Frame&& f) { streamed.append(std::move(f)); });
  stream.push(one[0]);
  stream.finish();
  checkSameFrames(streamed, whole);
  pipeline::GapFillStream empty(one.channels(), {}, [&](Frame&&) { FAIL("no frame expected"); });
  empty.finish();
  CHECK(empty.summary().totalFilled() == 0);
}

TEST_CASE("a take animated in chunks gives the whole clip's bones and the same animation file") {
  const Capture& c = capture();
  const rig::RigProfile rig = rig::readRigProfile(assetPath("rigs/default.json"));
  const std::vector<pipeline::Take> takes = {
      {"first", 0, 2500}, {"second", 2500, 5003}, {"late", 6100, 7900}};
  test::TempDir out;
  for (pipeline::Smoothing smoothing : {pipeline::Smoothing::none, pipeline::Smoothing::one_euro,
                                        pipeline::Smoothing::moving_average}) {
    pipeline::MarkerFilterSettings settings;
    settings.smoothing = smoothing;
    settings.moving_average_window = 3;
    settings.one_euro_min_cutoff_hz = 0.8;
    const pipeline::FaceAnimation whole =
        pipeline::animateTracks(c.tracks, c.calibration, settings, rig, &c.head);
    const animation::AnimationBuild built =
        pipeline::buildTakes(whole.mapped.bones, takes, &c.head, "capture");
    const fs::path whole_file = out / "whole.ilmeanim";
    animation::writeAnimationFile(built.animation, whole_file);
    writeTracksCsv(c.tracks, out / "whole.csv");
    for (std::size_t chunk : {std::size_t{1}, std::size_t{37}, std::size_t{100000}}) {
      INFO(pipeline::toString(smoothing) << ", chunks of " << chunk << " frames");
      const fs::path file = out / ("streamed" + std::to_string(chunk) + ".ilmeanim");
      const fs::path csv = out / ("streamed" + std::to_string(chunk) + ".csv");
      // With buildTakes's morph weights (the 52 ARKit curves), as process writes them.
      const Streamed s =
          animateInChunks(c, settings, rig, takes, chunk, file, csv,
                          [](runtime::Animation& a) { pipeline::addArkitWeights(a); });
      checkSameFrames(s.tracks, c.tracks);
      CHECK(test::readText(csv) == test::readText(out / "whole.csv"));
      REQUIRE(s.bones.size() == whole.mapped.bones.size());
      CHECK(s.rig.frames == whole.mapped.summary.frames);
      CHECK(s.rig.unreal == whole.mapped.summary.unreal);
      CHECK(s.build.samples == built.summary.samples);
      CHECK(s.build.unreal_kept == built.summary.unreal_kept);
      CHECK(s.build.unreal_held == built.summary.unreal_held);
      for (std::size_t i = 0; i < takes.size(); ++i) {
        CHECK(s.take_samples[i] ==
              static_cast<std::int64_t>(built.animation.takes[i].sampleCount()));
      }
      if (smoothing == pipeline::Smoothing::none) {
        // Nothing looks beyond its frame: the same bones and the same bytes.
        checkSameFrames(s.bones, whole.mapped.bones);
        CHECK(test::readText(file) == test::readText(whole_file));
      } else {
        // The smoothing sees each chunk with its margins: the same to rounding.
        double worst = 0.0;
        for (std::size_t f = 0; f < s.bones.size(); ++f) {
          REQUIRE(s.bones[f].states == whole.mapped.bones[f].states);
          for (std::size_t v = 0; v < s.bones[f].size(); ++v) {
            worst =
                std::max(worst, std::abs(s.bones[f].values[v] - whole.mapped.bones[f].values[v]));
          }
        }
        CHECK(worst < 1e-9);
        const runtime::Animation a = animation::readAnimationFile(file);
        REQUIRE(a.takes.size() == takes.size());
        for (std::size_t i = 0; i < takes.size(); ++i) {
          const runtime::Take& got = a.takes[i];
          const runtime::Take& want = built.animation.takes[i];
          REQUIRE(got.times_ms == want.times_ms);
          REQUIRE(got.head_rotations.size() == want.head_rotations.size());
          for (std::size_t b = 0; b < want.rotations.size(); ++b) {
            REQUIRE(got.rotations[b].size() == want.rotations[b].size());
            for (std::size_t k = 0; k < want.rotations[b].size(); ++k) {
              CHECK(std::abs(glm::dot(got.rotations[b][k], want.rotations[b][k])) > 1.0f - 1e-6f);
            }
          }
        }
      }
    }
  }
}

TEST_CASE("a per-sample morph builder gives the streamed file the weights of the whole take") {
  const Capture& c = capture();
  const rig::RigProfile rig = rig::readRigProfile(assetPath("rigs/default.json"));
  const std::vector<pipeline::Take> takes = {{"first", 0, 2500}, {"late", 3100, 7900}};
  // Two weights from each sample alone: its first rotation's x and its time.
  const auto builder = [](runtime::Animation& a) {
    a.morphs = {"fromBone", "fromTime"};
    std::size_t rotating = 0;
    while (!(a.bones.at(rotating).channels & runtime::kRotation)) ++rotating;
    for (runtime::Take& take : a.takes) {
      take.morph_weights.assign(2, std::vector<float>(take.sampleCount()));
      for (std::size_t s = 0; s < take.sampleCount(); ++s) {
        take.morph_weights[0][s] = std::abs(take.rotations[rotating][s].x);
        take.morph_weights[1][s] = static_cast<float>(take.times_ms[s] % 7) / 7.0f;
      }
    }
  };
  pipeline::MarkerFilterSettings settings;
  settings.smoothing = pipeline::Smoothing::none;
  const pipeline::FaceAnimation whole =
      pipeline::animateTracks(c.tracks, c.calibration, settings, rig, &c.head);
  animation::AnimationBuild built =
      pipeline::buildTakes(whole.mapped.bones, takes, &c.head, "capture");
  built.animation.morphs.clear();
  for (runtime::Take& take : built.animation.takes) take.morph_weights.clear();
  builder(built.animation);
  test::TempDir out;
  animation::writeAnimationFile(built.animation, out / "whole.ilmeanim");
  animateInChunks(c, settings, rig, takes, 53, out / "streamed.ilmeanim", out / "t.csv", builder);
  CHECK(test::readText(out / "streamed.ilmeanim") == test::readText(out / "whole.ilmeanim"));
  const runtime::Animation a = animation::readAnimationFile(out / "streamed.ilmeanim");
  REQUIRE(a.morphs.size() == 2);
  CHECK(a.takes.at(1).morph_weights.at(1).at(3) ==
        static_cast<float>(a.takes[1].times_ms[3] % 7) / 7.0f);
}

TEST_CASE("a streamed take that holds no frame is refused by name, and nothing is left behind") {
  const Capture& c = capture();
  const rig::RigProfile rig = rig::readRigProfile(assetPath("rigs/default.json"));
  test::TempDir out;
  const std::vector<pipeline::Take> takes = {{"fine", 0, 1000}, {"beyond", 20000, 21000}};
  try {
    animateInChunks(c, {}, rig, takes, 50, out / "a.ilmeanim", out / "t.csv");
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Catch::Contains("capture: take 'beyond'") &&
                             Catch::Contains("holds no video frame; widen it"));
  }
  CHECK(fs::is_empty(out.path()));
  CHECK_THROWS_WITH(pipeline::AnimationFileStream({{"x", 0, 10}, {"x", 10, 20}}, nullptr, "capture",
                                                  out / "b.ilmeanim"),
                    Catch::Contains("take 'x' appears twice"));
  CHECK_THROWS_WITH(pipeline::AnimationFileStream({}, nullptr, "capture", out / "b.ilmeanim"),
                    Catch::Contains("no takes"));
}
