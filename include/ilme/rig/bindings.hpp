// Binding a rig to the animator's own character (rig_profile.hpp, version 2 targets).
//
// Auto-binding, for a character without written targets:
//  - morph targets with ARKit names in any common style get the ARKit curve of that name:
//    `jawOpen`, `JawOpen`, `jaw_open`, `eyeBlink_L` / `eyeBlinkLeft` / `EyeBlink.L`, a numbered
//    `AK_25_JawOpen`, a `blendShape1.jawOpen` or `Face_` style prefix; an unsided shape with a side
//    suffix (`jawOpen_L`) takes the unsided curve;
//  - bones by common conventions (VRM humanoid `head` / `neck` / `jaw`, Mixamo `mixamorig:Head`,
//    `Head`, `Neck`, `Jaw`, `J_Bip_C_Head`, the default rig's own names): the neck and head share
//    the take's head rotation (half each when both exist, all on the one that does), the jaw takes
//    the take's jaw unless a JawOpen morph target already opens the mouth; a character rigged
//    with the rig's own bone names (Ilme's default head) gets every bone by name, or with ARKit
//    morph targets only its head bones (the face moves by the morphs, not twice).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ilme/rig/rig_profile.hpp"

namespace ilme::rig {

// The 52 ARKit blendshape names in Live Link Face's column order ("EyeBlinkLeft", ...).
const std::vector<std::string>& arkitNames();

// The ARKit (Live Link) name a morph target's name stands for, or nullopt.
std::optional<std::string> arkitNameOf(std::string_view morph);

// The bone of `bones` a convention names for a role ("head", "neck", "jaw"), or nullopt.
// `humanoid` (VRM's bone map, role -> bone name) wins when it names one.
std::optional<std::string> conventionalBone(
    const std::vector<std::string>& bones, const std::string& role,
    const std::map<std::string, std::string>& humanoid = {});

struct AutoBinding {
  std::vector<CharacterTarget> targets;
  std::vector<std::string> unbound_morphs;  // morph targets no convention names
};

// Targets for a character with these bones and morph targets (see above). `rig` is the rig the
// takes were made with (its bones are what bone targets copy).
AutoBinding autoBind(const RigProfile& rig, const std::vector<std::string>& bones,
                     const std::vector<std::string>& morphs,
                     const std::map<std::string, std::string>& humanoid = {});

// The targets to use on a character: the rig's own (checked: each must name a bone or morph
// target the character has; InputError naming the target, the rig and what the character has)
// or, when it has none, autoBind's. InputError when nothing binds, saying what the character has.
std::vector<CharacterTarget> bindCharacter(const RigProfile& rig,
                                           const std::vector<std::string>& bones,
                                           const std::vector<std::string>& morphs,
                                           const std::map<std::string, std::string>& humanoid,
                                           const std::string& rig_where,
                                           const std::string& character_where);

}  // namespace ilme::rig
