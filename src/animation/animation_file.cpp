#include "ilme/animation/animation_file.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "ilme/model/atomic_file.hpp"
#include "ilme/model/rotation.hpp"
#include "ilme/model/status.hpp"

namespace ilme::animation {
namespace {

constexpr const char* kRotationSuffixes[4] = {".qw", ".qx", ".qy", ".qz"};
constexpr const char* kTranslationSuffixes[3] = {".tx", ".ty", ".tz"};

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() > suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

struct BoneChannels {
  std::size_t rotation = 0;     // first channel (.qw) when the bone rotates
  std::size_t translation = 0;  // first channel (.tx) when it translates
};

std::vector<BoneChannels> channelsOf(const ChannelLayout& layout,
                                     const std::vector<runtime::BoneInfo>& bones) {
  std::vector<BoneChannels> out;
  for (const auto& bone : bones) {
    BoneChannels c;
    if (bone.channels & runtime::kRotation) c.rotation = layout.index(bone.name + ".qw");
    if (bone.channels & runtime::kTranslation) c.translation = layout.index(bone.name + ".tx");
    out.push_back(c);
  }
  return out;
}

}  // namespace

std::string BuildSummary::brief() const {
  std::ostringstream out;
  out << takes << " takes, " << bones << " bones, " << samples << " samples; " << unreal_kept
      << " bone samples from lost or interpolated tracks, " << unreal_held << " held over gaps";
  return out.str();
}

std::vector<runtime::BoneInfo> bonesOfLayout(const ChannelLayout& layout) {
  std::vector<runtime::BoneInfo> bones;
  std::map<std::string, std::size_t> index;
  std::set<std::string> seen;
  for (const auto& name : layout.names()) {
    if (seen.count(name)) continue;
    std::string bone;
    std::uint8_t kind = 0;
    const char* const* suffixes = nullptr;
    int count = 0;
    for (const char* s : kRotationSuffixes) {
      if (endsWith(name, s)) bone = name.substr(0, name.size() - 3), kind = runtime::kRotation;
    }
    for (const char* s : kTranslationSuffixes) {
      if (endsWith(name, s)) bone = name.substr(0, name.size() - 3), kind = runtime::kTranslation;
    }
    if (kind == 0) {
      throw InputError("animation: channel '" + name +
                       "' is not a bone channel (BONE.qw..qz or BONE.tx..tz); map the clip "
                       "through a rig first");
    }
    suffixes = kind == runtime::kRotation ? kRotationSuffixes : kTranslationSuffixes;
    count = kind == runtime::kRotation ? 4 : 3;
    const auto first = layout.find(bone + suffixes[0]);
    for (int k = 0; k < count; ++k) {
      const auto channel = layout.find(bone + suffixes[k]);
      if (!channel || *channel != *first + k) {
        throw InputError("animation: bone '" + bone + "' lacks " + bone + suffixes[k] +
                         " right after its other channels; give all " + std::to_string(count) +
                         " channels in order");
      }
      seen.insert(bone + suffixes[k]);
    }
    const auto found = index.find(bone);
    if (found == index.end()) {
      index[bone] = bones.size();
      bones.push_back({bone, kind});
    } else {
      bones[found->second].channels |= kind;
    }
  }
  return bones;
}

AnimationBuild buildAnimation(const std::vector<TakeSource>& takes) {
  if (takes.empty()) throw InputError("animation: no takes to write; check the cut list");
  AnimationBuild result;
  runtime::Animation& animation = result.animation;
  std::set<std::string> names;
  for (const auto& source : takes) {
    const std::string where = "animation: take '" + source.name + "'";
    if (source.name.empty()) throw InputError("animation: a take has no name; name every take");
    if (!names.insert(source.name).second) {
      throw InputError(where + " appears twice; give every take its own name");
    }
    if (source.bones == nullptr || source.bones->empty()) {
      throw InputError(where + " has no frames; check that its cut lies inside the video");
    }
    const Clip& clip = *source.bones;
    const auto bones = bonesOfLayout(clip.channels());
    if (animation.bones.empty() && animation.takes.empty()) {
      animation.bones = bones;
    } else {
      bool same = bones.size() == animation.bones.size();
      for (std::size_t b = 0; same && b < bones.size(); ++b) {
        same = bones[b].name == animation.bones[b].name &&
               bones[b].channels == animation.bones[b].channels;
      }
      if (!same) {
        throw InputError(where +
                         " has other bones than the first take; map every take with the "
                         "same rig");
      }
    }
    const auto channels = channelsOf(clip.channels(), bones);
    std::size_t yaw = 0, pitch = 0, roll = 0;
    if (source.head) {
      const auto& h = source.head->channels();
      if (!h.find("yaw_deg") || !h.find("pitch_deg") || !h.find("roll_deg")) {
        throw InputError(where + ": the head clip has no yaw_deg, pitch_deg, roll_deg channels");
      }
      yaw = h.index("yaw_deg");
      pitch = h.index("pitch_deg");
      roll = h.index("roll_deg");
    }

    runtime::Take take;
    take.name = source.name;
    take.start_ms = source.start_ms;
    const std::size_t n = clip.size();
    take.times_ms.reserve(n);
    take.rotations.resize(bones.size());
    take.translations.resize(bones.size());
    for (std::size_t b = 0; b < bones.size(); ++b) {
      if (bones[b].channels & runtime::kRotation) take.rotations[b].reserve(n);
      if (bones[b].channels & runtime::kTranslation) take.translations[b].reserve(n);
    }
    for (const Frame& frame : clip.frames()) {
      const std::int64_t t = frame.time_ms - source.start_ms;
      if (t < 0 || t > std::numeric_limits<std::int32_t>::max()) {
        throw InputError(where + ": a frame at " + std::to_string(frame.time_ms) +
                         " ms lies before the take's start (" + std::to_string(source.start_ms) +
                         " ms) or too far after it; cut the bone clip to the take");
      }
      take.times_ms.push_back(static_cast<std::int32_t>(t));
      for (std::size_t b = 0; b < bones.size(); ++b) {
        if (bones[b].channels & runtime::kRotation) {
          auto& out = take.rotations[b];
          const std::size_t c = channels[b].rotation;
          const ValueState state = frame.states[c];
          glm::quat q(1.0f, 0.0f, 0.0f, 0.0f);
          if (state == ValueState::missing || state == ValueState::hidden) {
            if (!out.empty()) q = out.back();
            ++result.summary.unreal_held;
          } else {
            if (!isReal(state) || state == ValueState::interpolated) ++result.summary.unreal_kept;
            const double* v = &frame.values[c];
            const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
            if (!(norm > 0.0) || !std::isfinite(norm)) {
              throw InputError(where + ": bone '" + bones[b].name + "' has no valid rotation at " +
                               std::to_string(frame.time_ms) + " ms");
            }
            q = glm::quat(static_cast<float>(v[0] / norm), static_cast<float>(v[1] / norm),
                          static_cast<float>(v[2] / norm), static_cast<float>(v[3] / norm));
            if (!out.empty() && glm::dot(q, out.back()) < 0.0f) q = -q;  // one hemisphere
          }
          out.push_back(q);
        }
        if (bones[b].channels & runtime::kTranslation) {
          auto& out = take.translations[b];
          const std::size_t c = channels[b].translation;
          const ValueState state = frame.states[c];
          glm::vec3 p(0.0f);
          if (state == ValueState::missing || state == ValueState::hidden) {
            if (!out.empty()) p = out.back();
            ++result.summary.unreal_held;
          } else {
            if (!isReal(state) || state == ValueState::interpolated) ++result.summary.unreal_kept;
            p = glm::vec3(static_cast<float>(frame.values[c]),
                          static_cast<float>(frame.values[c + 1]),
                          static_cast<float>(frame.values[c + 2]));
          }
          out.push_back(p);
        }
      }
      if (source.head && !source.head->empty()) {
        const auto h = source.head->valueAt(frame.time_ms);
        const glm::dquat q = quatFromEuler({h->values[yaw], h->values[pitch], h->values[roll]});
        glm::quat qf(static_cast<float>(q.w), static_cast<float>(q.x), static_cast<float>(q.y),
                     static_cast<float>(q.z));
        if (!take.head_rotations.empty() && glm::dot(qf, take.head_rotations.back()) < 0.0f) {
          qf = -qf;
        }
        take.head_rotations.push_back(qf);
      }
    }
    result.summary.samples += static_cast<std::int64_t>(n);
    animation.takes.push_back(std::move(take));
  }
  if (const runtime::Result checked = animation.check(); !checked) {
    throw InputError("animation: " + checked.message);
  }
  result.summary.takes = static_cast<std::int64_t>(animation.takes.size());
  result.summary.bones = static_cast<std::int64_t>(animation.bones.size());
  return result;
}

Clip takeToClip(const runtime::Animation& animation, const runtime::Take& take) {
  std::vector<std::string> names;
  for (const auto& bone : animation.bones) {
    if (bone.channels & runtime::kRotation) {
      for (const char* s : kRotationSuffixes) names.push_back(bone.name + s);
    }
    if (bone.channels & runtime::kTranslation) {
      for (const char* s : kTranslationSuffixes) names.push_back(bone.name + s);
    }
  }
  Clip clip{ChannelLayout(names)};
  clip.reserve(take.sampleCount());
  for (std::size_t i = 0; i < take.sampleCount(); ++i) {
    Frame frame(take.start_ms + take.times_ms[i], names.size());
    std::size_t c = 0;
    for (std::size_t b = 0; b < animation.bones.size(); ++b) {
      if (!take.rotations[b].empty()) {
        const glm::quat& q = take.rotations[b][i];
        for (float v : {q.w, q.x, q.y, q.z}) frame.set(c++, v);
      }
      if (!take.translations[b].empty()) {
        const glm::vec3& p = take.translations[b][i];
        for (float v : {p.x, p.y, p.z}) frame.set(c++, v);
      }
    }
    clip.append(std::move(frame));
  }
  return clip;
}

void writeAnimationFile(const runtime::Animation& animation, const std::filesystem::path& path) {
  std::vector<std::uint8_t> bytes;
  if (const runtime::Result encoded = runtime::encodeAnimation(animation, bytes); !encoded) {
    throw InputError(path.string() + ": " + encoded.message);
  }
  writeFileAtomically(
      path,
      [&](std::ostream& out) {
        out.write(reinterpret_cast<const char*>(bytes.data()),
                  static_cast<std::streamsize>(bytes.size()));
      },
      true);
}

runtime::Animation readAnimationFile(const std::filesystem::path& path) {
  runtime::Animation animation;
  if (const runtime::Result loaded = runtime::loadAnimation(path.string(), animation); !loaded) {
    throw InputError(loaded.message);
  }
  return animation;
}

}  // namespace ilme::animation
