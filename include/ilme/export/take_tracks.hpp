// What every exporter reads: one take's bone channels on its own sample times, in doubles, in the
// head frame of rotation.hpp (+X the actor's left, +Y up, +Z forward, right-handed, metres).
//
// It mirrors the animation runtime's Take (runtime/animation.hpp) without tying the exporters to
// the file: tracksFromAnimation() builds it from a loaded Animation. Rotations are parent_from_bone
// relative to the bone's rest rotation (bone = rest * rotation); translations are offsets from the
// rest position in the parent's frame (thesis §11: jaw and neck rotate, the other bones translate).
#pragma once

#include <cstdint>
#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

#include "ilme/character/character.hpp"
#include "ilme/model/status.hpp"

namespace ilme::runtime {
struct Animation;
struct Take;
}  // namespace ilme::runtime

namespace ilme::exporter {

struct BoneTrack {
  std::string bone;                        // the skeleton's bone name, e.g. "jaw"
  std::vector<glm::dquat> rotations;       // per sample, or empty when the bone does not rotate
  std::vector<glm::dvec3> translations_m;  // per sample, or empty when it does not translate
};

// A morph target's weight per sample (0..1 usually), for characters with morph targets.
struct MorphTrack {
  std::string morph;            // the morph target's name, e.g. "jawOpen"
  std::vector<double> weights;  // per sample
};

struct TakeTracks {
  std::string name;                    // unique within an export, e.g. "line_012"
  std::vector<std::int64_t> times_ms;  // from the take's start, strictly increasing, at least one
  std::vector<BoneTrack> bones;
  // world_from_head per sample from the head sensors, or empty. A rig usually drives the neck from
  // the head sensors already; only when no neck or head rotation channel exists do the bone
  // exporters fold it into the `head` bone (head = rest * head_rotation); see foldsHeadSensor().
  std::vector<glm::dquat> head_rotations;
  std::vector<MorphTrack> morphs;  // morph weights, or empty (the glTF export writes them)

  std::size_t sampleCount() const { return times_ms.size(); }
  // Times increasing, channel sizes equal to the sample count, values finite, names unique.
  Status validate() const;
};

// One take of a loaded animation file as tracks: its bones in the file's order, its head-sensor
// rotations and its morph weights (a version 2 file's).
TakeTracks tracksFromAnimation(const runtime::Animation& animation, const runtime::Take& take);

// The bone names of a take, in its order.
std::vector<std::string> boneNames(const TakeTracks& take);

// Throws InputError unless the take validates and the character has every bone it animates
// and morph target it animates (the message lists the missing ones). `what` names the export in
// messages ("glTF export").
void requireCompatible(const character::Character& character, const TakeTracks& take,
                       const std::string& what);

// True when the take has head-sensor rotations and no neck or head rotation channel, so the bone
// exporters carry the sensors' rotation on the `head` bone.
bool foldsHeadSensor(const TakeTracks& take);

// A bone's rotation (relative to rest) and offset at `time_ms`, interpolated between samples
// (slerp / lerp; the ends are held). Identity / zero for channels the track lacks.
glm::dquat rotationAt(const TakeTracks& take, const BoneTrack& track, double time_ms);
glm::dvec3 translationAt(const TakeTracks& take, const BoneTrack& track, double time_ms);
// The head sensors' rotation at `time_ms` (identity when the take has none).
glm::dquat headRotationAt(const TakeTracks& take, double time_ms);

}  // namespace ilme::exporter
