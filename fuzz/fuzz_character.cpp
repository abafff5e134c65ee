// The animator's own character (issue 13): a glTF, GLB or VRM model through the importer
// (tinygltf), as `ilme export --character FILE` and the studio load it. The bytes are one file;
// whether it is read as binary glTF is told by its magic, as the importer does.
#include "fuzz_support.hpp"
#include "ilme/character/import.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ilme::fuzz::writeFile("character.glb", data, size);
  ilme::fuzz::expectInputErrorOnly([&] {
    const ilme::character::LoadedCharacter loaded = ilme::character::loadCharacter(path);
    (void)loaded.brief();
    (void)loaded.boneNames();
    (void)loaded.morphNames();
  });
  return 0;
}
