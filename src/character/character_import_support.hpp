// Shared steps of the character readers (import_gltf.cpp, import_assimp.cpp).
#pragma once

#include <glm/mat4x4.hpp>

#include "ilme/character/import.hpp"

namespace ilme::character {

// A transform matrix as translation, rotation and scale (no shear).
NodeRest decompose(const glm::dmat4& m);

// The checks every reader ends with: a mesh to show, something the rig can drive (unless
// options say otherwise), a valid Character. Throws InputError naming the file and what it has.
void finishImport(LoadedCharacter& loaded, const ImportOptions& options);

}  // namespace ilme::character
