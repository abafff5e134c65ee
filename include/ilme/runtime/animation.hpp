// Ilme's animation runtime: what a game links to play the facial animation Ilme writes (thesis
// §11). C++17, the standard library and GLM only (no Qt, OpenCV or FFmpeg, nothing else of Ilme).
//
// An Animation holds the character's animated bones and one or more takes. Every take stores, on
// one list of sample times (integer milliseconds from the take's start, strictly increasing):
//  - per bone with a rotation channel: a unit quaternion `parent_from_bone` relative to the bone's
//    rest rotation (the bone's rotation is rest * this);
//  - per bone with a translation channel: an offset in metres from the bone's rest position, in the
//    bone's parent frame;
//  - optionally the head rotation (world_from_head, unit quaternion, from the head sensors).
// Axes are the head frame of include/ilme/model/rotation.hpp: +X the actor's left, +Y up, +Z
// forward (out of the face), right-handed, metres. An engine with other axes (Irrlicht is
// left-handed) converts in its adapter.
//
// Sampling (sample()) interpolates every bone at a time in ms: nlerp (default) or slerp on the
// shortest path for rotations, lerp for translations; before the first sample it holds the first,
// after the last it holds the last. It never allocates: the caller owns the output buffer, and a
// SampleCursor remembers where the last lookup ended so playback moving forward costs O(1); any
// jump (seek, loop, backwards) falls back to a binary search.
//
// Drive sample() from the audio clock (the audio's playback position), never from a free-running
// timer, or lips drift away from the sound under load; AudioClock below smooths a coarse audio
// position into a per-frame time without drifting.
//
// Files: encodeAnimation / decodeAnimation and saveAnimation / loadAnimation (docs/formats.md,
// "Animation file"). Errors are reported as a Result (never thrown) or, by the *OrThrow variants,
// as AnimationError; both carry an ErrorCode and a message that names the file and what to do next.
#pragma once

#include <cstddef>
#include <cstdint>
#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace ilme::runtime {

// The file format's newest version: 2 adds morph target weights (Animation::morphs). An animation
// without morph weights is written as version 1, byte for byte as before; both are read.
constexpr std::uint32_t kAnimationFormatVersion = 2;
constexpr std::uint32_t kAnimationFormatVersionBonesOnly = 1;
// The file's first eight bytes.
constexpr char kAnimationMagic[8] = {'I', 'L', 'M', 'E', 'A', 'N', 'I', 'M'};

enum class ErrorCode {
  ok = 0,
  cannot_open,          // the file does not exist or cannot be read
  cannot_write,         // the file cannot be written (permissions, disk full)
  not_an_animation,     // the magic is wrong: some other kind of file
  unsupported_version,  // written by another version of Ilme's format
  corrupt,              // truncated, checksum mismatch, or inconsistent sizes
  invalid_data,         // (writing) the Animation breaks a rule: names, times, sizes, NaN
};

// "ok", "cannot_open", ... for messages.
const char* toString(ErrorCode code);

// The outcome of a load / save / check: ok, or a code and a message naming the file.
struct Result {
  ErrorCode code = ErrorCode::ok;
  std::string message;

  bool ok() const { return code == ErrorCode::ok; }
  explicit operator bool() const { return ok(); }
  static Result success() { return {}; }
  static Result failure(ErrorCode code, std::string message) { return {code, std::move(message)}; }
};

// Thrown by the *OrThrow functions.
class AnimationError : public std::runtime_error {
 public:
  AnimationError(ErrorCode code, const std::string& message)
      : std::runtime_error(message), code_(code) {}
  ErrorCode code() const { return code_; }

 private:
  ErrorCode code_;
};

// Which channels a bone has (bit flags).
enum BoneChannels : std::uint8_t {
  kRotation = 1,     // BoneTransform::rotation is animated
  kTranslation = 2,  // BoneTransform::translation is animated
};

struct BoneInfo {
  std::string name;           // the character skeleton's bone name, e.g. "jaw"
  std::uint8_t channels = 0;  // BoneChannels flags, at least one
};

// One bone's transform relative to its rest pose. Identity rotation and zero translation = rest.
struct BoneTransform {
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  // (w, x, y, z), parent_from_bone relative to rest
  glm::vec3 translation{0.0f};                 // metres, in the parent's frame
};

struct Take {
  std::string name;           // unique within the file, e.g. "line_012"
  std::int64_t start_ms = 0;  // where the take starts in the source video's time base
  // Sample times in ms from the take's start, strictly increasing, at least one.
  std::vector<std::int32_t> times_ms;
  // Per bone (Animation::bones order), times_ms.size() values if the bone has that channel, else
  // empty.
  std::vector<std::vector<glm::quat>> rotations;
  std::vector<std::vector<glm::vec3>> translations;
  // world_from_head per sample, or empty when the take has no head rotation.
  std::vector<glm::quat> head_rotations;
  // Per morph target (Animation::morphs order), times_ms.size() weights (0..1 usually); empty
  // when the animation has no morph targets.
  std::vector<std::vector<float>> morph_weights;

  std::size_t sampleCount() const { return times_ms.size(); }
  bool hasHeadRotation() const { return !head_rotations.empty(); }
  // The take's length in ms (last sample time); 0 for a single sample.
  std::int32_t durationMs() const { return times_ms.empty() ? 0 : times_ms.back(); }
};

struct Animation {
  std::vector<BoneInfo> bones;
  // Morph target names (format version 2), e.g. the ARKit "JawOpen"; empty for bones only.
  std::vector<std::string> morphs;
  std::vector<Take> takes;

  // The morph target's index, or -1.
  int findMorph(const std::string& name) const;

  // The bone's index, or -1 when the animation has no such bone.
  int findBone(const std::string& name) const;
  // The take with that name, or nullptr.
  const Take* findTake(const std::string& name) const;
  // Checks every rule the file format needs (names non-empty and unique, times strictly
  // increasing, channel sizes matching, values finite); code invalid_data with the first rule
  // broken, naming the take and bone.
  Result check() const;
};

// Where the last lookup of a take ended; one per playing take (not shared between threads).
struct SampleCursor {
  std::size_t segment = 0;  // index i with times_ms[i] <= t < times_ms[i + 1] last time
};

enum class RotationInterpolation {
  nlerp,  // normalized lerp on the shortest path: fast, visually equal to slerp at capture rates
  slerp,  // spherical lerp on the shortest path: constant angular speed
};

// Each bone's transform at `time_ms` (ms from the take's start; fractions allowed) into
// `out[0 .. bone_count)`, where bone_count must be take.rotations.size() (== Animation::bones
// size). Bones without a rotation (translation) channel get identity (zero). Before the first
// sample the first sample is held, after the last the last. `cursor` may be null (binary search
// each call). No allocation.
void sample(const Take& take, double time_ms, BoneTransform* out, std::size_t bone_count,
            SampleCursor* cursor = nullptr,
            RotationInterpolation interpolation = RotationInterpolation::nlerp);
// The head rotation at `time_ms` (identity when the take has none).
glm::quat sampleHead(const Take& take, double time_ms, SampleCursor* cursor = nullptr,
                     RotationInterpolation interpolation = RotationInterpolation::nlerp);

// Morph target `morph`'s weight at `time_ms` (linear between samples, ends held); 0 when the
// take has no weights for it.
float sampleMorph(const Take& take, std::size_t morph, double time_ms,
                  SampleCursor* cursor = nullptr);

// A whole pose, for callers who prefer a ready buffer: make it once (allocates), sample into it
// every frame (does not).
struct Pose {
  std::vector<BoneTransform> bones;
  glm::quat head{1.0f, 0.0f, 0.0f, 0.0f};
};
Pose makePose(const Animation& animation);
void sample(const Take& take, double time_ms, Pose& pose, SampleCursor* cursor = nullptr,
            RotationInterpolation interpolation = RotationInterpolation::nlerp);

// The file in memory. encode checks the Animation first (invalid_data).
Result encodeAnimation(const Animation& animation, std::vector<std::uint8_t>& bytes);
// `source` names the data in messages (a file name). Leaves `animation` unchanged on failure.
Result decodeAnimation(const std::uint8_t* data, std::size_t size, Animation& animation,
                       const std::string& source = "animation");

// Files. saveAnimation writes in place (a studio should write to a temporary file and rename, as
// Ilme's animation layer does).
Result loadAnimation(const std::string& path, Animation& animation);
Result saveAnimation(const Animation& animation, const std::string& path);
// Throwing variants (AnimationError).
Animation loadAnimationOrThrow(const std::string& path);
void saveAnimationOrThrow(const Animation& animation, const std::string& path);

}  // namespace ilme::runtime
