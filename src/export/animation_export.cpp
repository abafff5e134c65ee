#include "ilme/export/animation_export.hpp"

#include "ilme/character/default_head.hpp"
#include "ilme/runtime/animation.hpp"

namespace ilme::exporter {

std::string ExportSummary::brief() const {
  return std::to_string(takes) + (takes == 1 ? " take, " : " takes, ") + std::to_string(samples) +
         " samples; " + detail;
}

TakeTracks tracksFromAnimation(const runtime::Animation& animation, const runtime::Take& take) {
  TakeTracks out;
  out.name = take.name;
  out.times_ms.assign(take.times_ms.begin(), take.times_ms.end());
  for (std::size_t b = 0; b < animation.bones.size(); ++b) {
    BoneTrack track;
    track.bone = animation.bones[b].name;
    if (b < take.rotations.size()) {
      for (const glm::quat& q : take.rotations[b]) track.rotations.emplace_back(glm::dquat(q));
    }
    if (b < take.translations.size()) {
      for (const glm::vec3& t : take.translations[b]) {
        track.translations_m.emplace_back(glm::dvec3(t));
      }
    }
    out.bones.push_back(std::move(track));
  }
  for (const glm::quat& q : take.head_rotations) out.head_rotations.emplace_back(glm::dquat(q));
  for (std::size_t m = 0; m < animation.morphs.size() && m < take.morph_weights.size(); ++m) {
    out.morphs.push_back({animation.morphs[m], std::vector<double>(take.morph_weights[m].begin(),
                                                                   take.morph_weights[m].end())});
  }
  return out;
}

ExportSummary exportAnimation(const ExportRequest& request) {
  runtime::Animation animation;
  const runtime::Result loaded = runtime::loadAnimation(request.animation.string(), animation);
  if (!loaded) throw InputError(loaded.message);
  std::vector<const runtime::Take*> takes;
  if (!request.take.empty()) {
    const runtime::Take* take = animation.findTake(request.take);
    if (take == nullptr) {
      std::string names;
      for (const runtime::Take& t : animation.takes) names += (names.empty() ? "" : ", ") + t.name;
      throw InputError(request.animation.string() + ": no take '" + request.take +
                       "'; the file has " + (names.empty() ? "no takes" : names));
    }
    takes.push_back(take);
  } else if (request.all_takes || animation.takes.size() == 1) {
    for (const runtime::Take& t : animation.takes) takes.push_back(&t);
  } else {
    throw InputError(request.animation.string() + " has " + std::to_string(animation.takes.size()) +
                     " takes; pick one with --take NAME or export all with --all");
  }
  const bool single =
      request.format == ExportFormat::bvh || request.format == ExportFormat::livelink;
  if (single && takes.size() != 1) {
    throw InputError(request.animation.string() +
                     ": BVH and Live Link files hold one take; pick one with --take NAME");
  }
  std::vector<TakeTracks> tracks;
  ExportSummary summary;
  for (const runtime::Take* take : takes) {
    tracks.push_back(tracksFromAnimation(animation, *take));
    // The default head moves by its bones; the file's ARKit weights (which `ilme process` derives
    // from the same bones) are for a character's morph targets (`--character`, the runtime).
    tracks.back().morphs.clear();
    summary.samples += take->sampleCount();
  }
  summary.takes = tracks.size();
  const character::Character head = character::makeDefaultHead();
  switch (request.format) {
    case ExportFormat::glb: {
      GltfOptions options;
      options.skeleton_only = request.skeleton_only;
      summary.detail = writeGlb(head, tracks, options, request.output).brief();
      break;
    }
    case ExportFormat::bvh:
      summary.detail = writeBvh(head, tracks[0], {}, request.output).brief();
      break;
    case ExportFormat::csv:
      summary.detail = writeChannelCsv(head, tracks, request.output).brief();
      break;
    case ExportFormat::livelink:
      summary.detail =
          writeLiveLinkCsv(head, tracks[0], takes[0]->start_ms, {}, request.output).brief();
      break;
  }
  return summary;
}

}  // namespace ilme::exporter
