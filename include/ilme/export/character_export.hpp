// Export onto the animator's own character: `ilme export ANIM --character FILE [--rig FILE]`.
//
// The takes (default-rig bone channels, runtime/animation.hpp) go through the rig profile's
// targets (rig_profile.hpp version 2; bindings.hpp's auto-binding when it has none) onto the
// character's bones and morph targets, and are added to the character as glTF animations named
// as the takes:
//  - a bone target: `rotation` (the node's own rest rotation times the take's rotation expressed
//    in the node's frame, so the bone turns about the head frame's axes as the take says) and, for
//    a translating source, `translation`; LINEAR on the take's own times;
//  - every mesh with a driven morph target: one `weights` channel per node showing it, all of the
//    mesh's targets in its order (undriven ones at the mesh's default weight).
// A .glb / .vrm input is copied as it is (every node, mesh, material, image, animation, extension
// and extra kept; the new data appended to its binary chunk); a .gltf has its buffers and images
// embedded; FBX, Collada and other assimp formats are written from the loaded Character
// (meshes, skin, morph targets, base-colour textures; not their own animations).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "ilme/character/import.hpp"
#include "ilme/export/take_tracks.hpp"
#include "ilme/export/text_formats.hpp"
#include "ilme/rig/rig_profile.hpp"

namespace ilme::runtime {
struct Animation;
}  // namespace ilme::runtime

namespace ilme::exporter {

// One take as the character's own channels.
struct CharacterTake {
  std::string name;
  std::vector<std::int64_t> times_ms;
  struct BoneChannel {
    int bone = -1;                         // index into the character's skeleton
    std::vector<glm::dquat> rotations;     // node-local (the file's frame), per sample
    std::vector<glm::dvec3> translations;  // node-local, per sample, or empty
    std::vector<glm::dquat> deltas;        // the rotation relative to rest in the node's frame
    std::vector<glm::dvec3> offsets;       // the translation offset from rest, or empty
  };
  std::vector<BoneChannel> bones;
  struct MorphChannel {
    std::string target;           // the morph target's name
    std::vector<double> weights;  // per sample, after gain, dead zone and clamp
  };
  std::vector<MorphChannel> morphs;
  const MorphChannel* findMorph(const std::string& target) const;
};

// The take on the character through `targets`. `rig` is the rig the take was made with (marker
// sources are read back from its bones). Throws InputError for a target the character lacks.
CharacterTake evaluateTake(const character::LoadedCharacter& character,
                           const std::vector<rig::CharacterTarget>& targets,
                           const rig::RigProfile& rig, const TakeTracks& take,
                           const LiveLinkOptions& arkit = {});

struct CharacterExportSummary {
  std::size_t takes = 0;
  std::size_t bone_targets = 0;
  std::size_t morph_targets = 0;
  std::size_t animations_kept = 0;  // the character's own
  std::uint64_t bytes = 0;
  bool glb = true;                 // false: one of the CSVs (no animations to keep)
  std::vector<std::string> notes;  // the importer's notes
  std::string brief() const;
};

// The character with the takes added, as .glb bytes (see above).
std::vector<std::uint8_t> encodeCharacterGlb(const character::LoadedCharacter& character,
                                             const std::vector<CharacterTake>& takes,
                                             CharacterExportSummary* summary = nullptr);

// What the export onto a character writes.
enum class CharacterOutput {
  glb,          // the character with the takes as animations (above)
  channel_csv,  // the channel CSV (text_formats.hpp) of the character's driven bones (rotation
                // relative to rest in the bone's frame, offsets) and `MORPH.weight` columns
  livelink,     // Live Link Face CSV of one take: each ARKit column that a morph target of that
                // ARKit name is bound to holds the morph's weight (the rig's gain, dead zone and
                // clamp applied); the other columns as the plain Live Link export estimates them
};

// The takes on the character as tracks named by its bones and morph targets (the channel CSV's).
TakeTracks tracksOnCharacter(const character::LoadedCharacter& character,
                             const CharacterTake& take);

struct CharacterExportRequest {
  std::filesystem::path animation;  // .ilmeanim
  // .glb, .gltf, .vrm, .fbx, .dae, or "default": Ilme's default head with its 52 ARKit morph
  // targets (driven by morphs, its neck by the head).
  std::filesystem::path character;
  std::filesystem::path rig;     // empty: assets/rigs/default.json (the takes' rig)
  std::filesystem::path output;  // .glb for glb; any name for the CSVs
  std::string take;              // empty: every take (Live Link: required unless there is one)
  CharacterOutput format = CharacterOutput::glb;
};

// The takes of `animation` (`request.take`, or every take) through `targets` onto a character
// already loaded, written atomically as `request.format` says (request.character and request.rig
// are not read; `rig` is the rig the takes were made with). The studio's File > Export takes onto
// character uses this with its own bindings.
CharacterExportSummary exportTakesOntoCharacter(const character::LoadedCharacter& character,
                                                const std::vector<rig::CharacterTarget>& targets,
                                                const rig::RigProfile& rig,
                                                const runtime::Animation& animation,
                                                const CharacterExportRequest& request);

// Loads, binds, evaluates and writes atomically; InputError (nothing written) for a bad model, a
// binding to a missing target, an unknown take, a glb output that is not .glb, or several takes
// for Live Link.
CharacterExportSummary exportOntoCharacter(const CharacterExportRequest& request);

}  // namespace ilme::exporter
