#include "ilme/export/take_tracks.hpp"
#include "ilme/pipeline/animate.hpp"
#include "ilme/rig/bindings.hpp"

namespace ilme::pipeline {

void addArkitWeights(runtime::Animation& animation, const exporter::LiveLinkOptions& options) {
  if (!animation.morphs.empty() || animation.takes.empty()) return;
  const std::vector<std::string>& names = rig::arkitNames();
  for (runtime::Take& take : animation.takes) {
    // Per sample: the 52 blendshapes, then the head and eye angles (not morphs).
    const std::vector<std::vector<double>> rows =
        exporter::liveLinkValues(exporter::tracksFromAnimation(animation, take), options);
    take.morph_weights.assign(names.size(), std::vector<float>(rows.size(), 0.0f));
    for (std::size_t s = 0; s < rows.size(); ++s) {
      for (std::size_t m = 0; m < names.size(); ++m) {
        take.morph_weights[m][s] = static_cast<float>(rows[s][m]);
      }
    }
  }
  animation.morphs = names;
}

}  // namespace ilme::pipeline
