#include "ilme/preview/character_take.hpp"

#include <algorithm>

#include "ilme/character/default_head.hpp"
#include "ilme/model/rotation.hpp"
#include "ilme/rig/bindings.hpp"

namespace ilme::preview {

character::LoadedCharacter loadCharacterOrDefault(const std::filesystem::path& character) {
  if (character == "default") {
    character::DefaultHeadOptions options;
    options.arkit_morphs = true;
    return character::fromCharacter(character::makeDefaultHead(options), "default");
  }
  return character::loadCharacter(character);
}

std::string headBoneOf(const character::LoadedCharacter& character) {
  return rig::conventionalBone(character.boneNames(), "head", character.humanoid).value_or("");
}

CharacterFrame characterFrameAt(const character::Skeleton& skeleton,
                                const exporter::CharacterTake& take, double time_ms) {
  CharacterFrame frame;
  frame.bones.assign(skeleton.bones.size(), character::BonePose{});
  const std::vector<std::int64_t>& times = take.times_ms;
  if (times.empty()) return frame;
  // The samples a and b around time_ms and the fraction t between them.
  std::size_t a = 0;
  std::size_t b = 0;
  double t = 0.0;
  if (time_ms >= static_cast<double>(times.back())) {
    a = b = times.size() - 1;
  } else if (time_ms > static_cast<double>(times.front())) {
    const auto it =
        std::upper_bound(times.begin(), times.end(), time_ms,
                         [](double v, std::int64_t s) { return v < static_cast<double>(s); });
    b = static_cast<std::size_t>(it - times.begin());
    a = b - 1;
    t = (time_ms - static_cast<double>(times[a])) / static_cast<double>(times[b] - times[a]);
  }
  for (const exporter::CharacterTake::BoneChannel& channel : take.bones) {
    if (channel.bone < 0 || static_cast<std::size_t>(channel.bone) >= frame.bones.size()) continue;
    character::BonePose& pose = frame.bones[static_cast<std::size_t>(channel.bone)];
    if (!channel.deltas.empty())
      pose.rotation = slerpShortest(channel.deltas[a], channel.deltas[b], t);
    if (!channel.offsets.empty()) {
      pose.translation_m = channel.offsets[a] + t * (channel.offsets[b] - channel.offsets[a]);
    }
  }
  for (const exporter::CharacterTake::MorphChannel& channel : take.morphs) {
    const double w = channel.weights[a] + t * (channel.weights[b] - channel.weights[a]);
    frame.weights.emplace_back(channel.target, static_cast<float>(w));
  }
  return frame;
}

}  // namespace ilme::preview
