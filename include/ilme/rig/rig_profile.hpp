// RigProfile: how one character's bones follow the face and the head (thesis §10 and §11). One per
// character (JSON, docs/formats.md "Rig profile"); the default head's is assets/rigs/default.json.
//
// Per bone: its skeleton name, its source (a marker id of the layout, or "head" for the head
// sensors), its mode (rotate or translate; the thesis rotates the jaw and the neck and translates
// the rest), where the ControlStick's x and y go (a bone axis and a sign), a 2D scale and limits.
// All axes are the head frame (+X the actor's left, +Y up, +Z forward, metres; model/rotation.hpp),
// which is every default-head bone's rest frame (their rest rotations are identity).
//
//  - translate: offset from rest = stick x * scale.x along `stick_x`'s axis + stick y * scale.y
//    along `stick_y`'s axis (metres per normalized unit); then each axis is clamped to its limit.
//  - rotate, marker source: angles about the bone axes, degrees per normalized unit, the same way;
//    clamped per axis; the rotation is Ry(angle y) Rx(angle x) Rz(angle z) (the thesis's yaw,
//    pitch, roll order, quatFromEuler). The jaw opens with a positive angle about +X, as the chin
//    moves down (negative stick y): stick_y = "-X".
//  - rotate, "head" source: the head's yaw, pitch and roll (head CSV) times `head_gain`, clamped
//    per axis (Y = yaw, X = pitch, Z = roll), as Ry Rx Rz.
//  - `parent`: a translate bone that is a child of a rotating bone in the skeleton (lower lip and
//    chin under the jaw) names that bone here with its rest offset from it. Its marker already
//    moved with the jaw, so the mapping removes the jaw's share: with the jaw's rotation R and the
//    rest offset r (from the jaw's origin to this bone, metres), the bone's translation in the
//    jaw's frame is R^-1 (r + d) - r, where d is the marker-driven offset in the head frame. On the
//    axis the stick does not drive (depth, which a camera in front cannot see) d is the jaw's own
//    motion there, (R r - r). The bone then lands where the marker says and moves only by what the
//    jaw does not explain (the chin bone, driven by the same marker as the jaw, stays nearly
//    still relative to the jaw). The offset must match the skeleton: it is the bone's rest
//    translation from the jaw (the pipeline may fill it from the character's rest pose).
#pragma once

#include <array>
#include <filesystem>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ilme/model/status.hpp"

namespace ilme::rig {

enum class BoneMode { rotate, translate };

// A bone axis with a sign: where a stick component goes ("+X", "-Y", ...).
struct AxisTarget {
  int axis = 0;       // 0 = X, 1 = Y, 2 = Z
  double sign = 1.0;  // +1 or -1
};

struct Range {
  double min = 0.0;
  double max = 0.0;
};

// The source name for the head sensors.
inline constexpr const char* kHeadSource = "head";

struct RigBone {
  std::string bone;    // the skeleton's bone name, e.g. "jaw"
  std::string source;  // a marker id of the layout, or "head"
  BoneMode mode = BoneMode::translate;
  AxisTarget stick_x{0, 1.0};  // marker sources: where the stick's x goes (default "+X")
  AxisTarget stick_y{1, 1.0};  // marker sources: where the stick's y goes (default "+Y")
  // Marker sources: per stick component, metres (translate) or degrees (rotate) per normalized
  // unit; the ControlStick's scale. Default 0.01 m. The studio tunes it per character.
  glm::dvec2 scale{0.01, 0.01};
  double head_gain = 1.0;  // head source: factor on the head's angles; default 1
  // Per bone axis X, Y, Z: metres (translate) or degrees (rotate); none = unlimited.
  std::array<std::optional<Range>, 3> limits;
  std::string parent;                    // optional: a rotate bone this one is a child of
  glm::dvec3 offset_from_parent_m{0.0};  // with `parent`: rest offset from the parent's origin

  bool isHead() const { return source == kHeadSource; }
};

// Version 2: what drives the animator's own character (export onto it, its preview). A target is
// one of the character's bones or morph targets; its source is what Ilme computed for a take:
//  - a bone target copies a bone of the take ("from": "neck", "jaw", ... the rig's bones above,
//    or "head" for the head sensors): its rotation relative to rest, about the head frame's axes,
//    turned `gain` of the way (slerp from rest), and for a translating bone its offset times gain;
//  - a morph target's weight is gain * (sum of its terms), each term a source times a weight:
//    "arkit:JawOpen" (an ARKit curve, 0..1, as the Live Link export estimates it, Live Link
//    names), or "MARKER.x" / "MARKER.y" (the marker's normalized axis, -1..1, as the rig bone
//    that follows that marker carries it); then |value| within `dead_zone` becomes 0 and the rest
//    starts from 0 there (v - dead_zone, same sign), then it is clamped to `clamp` (0..1).
enum class TargetKind { bone, morph };

struct SourceTerm {
  std::string source;  // "arkit:NAME", "MARKER.x" or "MARKER.y"
  double weight = 1.0;
};

struct CharacterTarget {
  TargetKind kind = TargetKind::morph;
  std::string target;             // the character's bone or morph target name
  std::string from;               // bone targets: the take's bone (or "head" for the head sensors)
  std::vector<SourceTerm> terms;  // morph targets
  double gain = 1.0;              // default 1
  double dead_zone = 0.0;         // morph targets, in the summed value's units; default 0
  Range clamp{0.0, 1.0};          // morph targets; default 0..1
  bool automatic = false;         // made by autoBind (not written to the file)
};

// The prefix of ARKit-curve sources.
inline constexpr const char* kArkitSource = "arkit:";

struct RigProfile {
  std::string name;    // e.g. "default-head"
  std::string layout;  // the marker layout it was made for, e.g. "thesis-12" (informative)
  std::vector<RigBone> bones;
  std::vector<CharacterTarget> targets;  // version 2; empty = bind automatically (bindings.hpp)

  // Internal rules: bone names non-empty and unique, sources non-empty, the head source only in
  // rotate mode, stick axes on two different bone axes, finite scales, limits with min <= max,
  // parents that are rotate bones of this rig (not themselves); targets with a name, a source
  // ("from" for bones, terms for morphs) that exists (an ARKit name, a marker of a rig bone, a rig
  // bone or "head"), finite gains, dead zone >= 0, clamp min <= max. Names the bone and the rule.
  Status validate() const;
  // Every marker source is one of `markers` (the layout's ids); else InputError naming the rig, the
  // bone and the marker, listing the available ones, and saying what to fix. `where` names the rig
  // file (or "rig") in the message.
  void requireMarkers(const std::vector<std::string>& markers, const std::string& where) const;
  // Names of bones of this rig that are not in `skeleton_bones` (empty when all are there).
  std::vector<std::string> missingBones(const std::vector<std::string>& skeleton_bones) const;
  // The bone with that name, or nullptr.
  const RigBone* find(const std::string& bone) const;
  RigBone* find(const std::string& bone);
};

// JSON text <-> RigProfile. Version 1 files (bones only) still load; writing writes version 2.
// Parsing throws InputError naming `source` (a file name) and, for a syntax error, its line; for a
// wrong field, the bone and the field.
RigProfile rigProfileFromJson(const std::string& text, const std::string& source = "rig");
std::string rigProfileToJson(const RigProfile& rig);

// Files. Reading validates (InputError naming the file); writing is atomic.
RigProfile readRigProfile(const std::filesystem::path& path);
void writeRigProfile(const RigProfile& rig, const std::filesystem::path& path);

}  // namespace ilme::rig
