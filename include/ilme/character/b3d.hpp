// Writing a Character as a Blitz3D .b3d file, a skinned format Irrlicht loads (its loader is the
// reference this writer is checked against in tests/character).
//
// Layout: BB3D version 1 { BRUS (one brush per material, no textures); NODE "<character name>"
// at identity { MESH (VRTS with normals, every part's vertices one after another; one TRIS chunk
// per part with its brush); NODE per root bone { BONE (vertex, weight) pairs; NODE per child ... }
// } }. Bone nodes carry the rest translation and rotation (w, x, y, z); scale 1. No KEYS: the
// animation stays in Ilme's animation file and the preview drives the bones.
//
// Coordinates are converted to B3D's left-handed frame with left_handed.hpp (z mirrored). Numbers
// are little-endian 32-bit, strings NUL-terminated; triangles are wound clockwise (Irrlicht's
// front).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "ilme/character/character.hpp"

namespace ilme::character {

// The file's bytes. The character must validate().
std::vector<std::uint8_t> encodeB3d(const Character& character);
// Writes the file atomically; throws InputError naming the file when it cannot.
void writeB3d(const Character& character, const std::filesystem::path& path);

}  // namespace ilme::character
