// A take on the animator's own character, for the preview (`ilme render --character`, the
// studio's Preview pane): the character loaded (or Ilme's default head with its 52 ARKit morph
// targets), bound through the rig profile's targets (rig/bindings.hpp: the rig's own, else the
// auto-binding), each take evaluated once into the character's channels (the same
// exporter::evaluateTake the export onto the character writes), then sampled per frame.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "ilme/character/import.hpp"
#include "ilme/export/character_export.hpp"
#include "ilme/rig/rig_profile.hpp"

namespace ilme::preview {

// "default" = the default head with its ARKit morphs (driven by morphs, like `ilme export
// --character default`); anything else goes to character::loadCharacter (InputError naming it).
character::LoadedCharacter loadCharacterOrDefault(const std::filesystem::path& character);

// The character's head bone by the naming conventions (rig::conventionalBone), or "" when none:
// what the preview frames.
std::string headBoneOf(const character::LoadedCharacter& character);

// A character's pose and morph weights at one time.
struct CharacterFrame {
  std::vector<character::BonePose> bones;              // per skeleton bone, rest when undriven
  std::vector<std::pair<std::string, float>> weights;  // per driven morph target
};

// The channels of `take` at `time_ms` from the take's start: rotations slerped and offsets and
// weights interpolated linearly between the two samples around it; the ends are held.
CharacterFrame characterFrameAt(const character::Skeleton& skeleton,
                                const exporter::CharacterTake& take, double time_ms);

}  // namespace ilme::preview
