#include "ilme/export/take_tracks.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "ilme/model/rotation.hpp"

namespace ilme::exporter {

namespace {

bool finite(const glm::dquat& q) {
  return std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
}
bool finite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

Status TakeTracks::validate() const {
  const std::string where = "take '" + name + "'";
  if (name.empty()) return Status::invalid("a take has no name");
  if (times_ms.empty()) return Status::invalid(where + " has no samples");
  for (std::size_t i = 1; i < times_ms.size(); ++i) {
    if (times_ms[i] <= times_ms[i - 1]) {
      return Status::invalid(where + ": sample times do not increase at sample " +
                             std::to_string(i));
    }
  }
  std::set<std::string> names;
  for (const BoneTrack& bone : bones) {
    if (!names.insert(bone.bone).second) {
      return Status::invalid(where + " has bone '" + bone.bone + "' twice");
    }
    if (!bone.rotations.empty() && bone.rotations.size() != times_ms.size()) {
      return Status::invalid(where + ": bone '" + bone.bone + "' has " +
                             std::to_string(bone.rotations.size()) + " rotations for " +
                             std::to_string(times_ms.size()) + " samples");
    }
    if (!bone.translations_m.empty() && bone.translations_m.size() != times_ms.size()) {
      return Status::invalid(where + ": bone '" + bone.bone + "' has " +
                             std::to_string(bone.translations_m.size()) + " translations for " +
                             std::to_string(times_ms.size()) + " samples");
    }
    for (const glm::dquat& q : bone.rotations) {
      if (!finite(q) || glm::length(q) < 1e-6) {
        return Status::invalid(where + ": bone '" + bone.bone + "' has an invalid rotation");
      }
    }
    for (const glm::dvec3& t : bone.translations_m) {
      if (!finite(t)) {
        return Status::invalid(where + ": bone '" + bone.bone + "' has a non-finite translation");
      }
    }
  }
  std::set<std::string> morph_names;
  for (const MorphTrack& m : morphs) {
    if (!morph_names.insert(m.morph).second) {
      return Status::invalid(where + " has morph target '" + m.morph + "' twice");
    }
    if (m.weights.size() != times_ms.size()) {
      return Status::invalid(where + ": morph target '" + m.morph + "' has " +
                             std::to_string(m.weights.size()) + " weights for " +
                             std::to_string(times_ms.size()) + " samples");
    }
    for (double w : m.weights) {
      if (!std::isfinite(w)) {
        return Status::invalid(where + ": morph target '" + m.morph + "' has a non-finite weight");
      }
    }
  }
  if (!head_rotations.empty() && head_rotations.size() != times_ms.size()) {
    return Status::invalid(where + " has " + std::to_string(head_rotations.size()) +
                           " head rotations for " + std::to_string(times_ms.size()) + " samples");
  }
  for (const glm::dquat& q : head_rotations) {
    if (!finite(q) || glm::length(q) < 1e-6) {
      return Status::invalid(where + " has an invalid head rotation");
    }
  }
  return Status::ok();
}

std::vector<std::string> boneNames(const TakeTracks& take) {
  std::vector<std::string> names;
  for (const BoneTrack& bone : take.bones) names.push_back(bone.bone);
  return names;
}

bool foldsHeadSensor(const TakeTracks& take) {
  if (take.head_rotations.empty()) return false;
  for (const BoneTrack& t : take.bones) {
    if ((t.bone == "neck" || t.bone == "head") && !t.rotations.empty()) return false;
  }
  return true;
}

void requireCompatible(const character::Character& character, const TakeTracks& take,
                       const std::string& what) {
  throwIfInvalid(take.validate(), what);
  const std::vector<std::string> missing = character.skeleton.missing(boneNames(take));
  const std::vector<std::string> morphs = character.morphNames();
  for (const MorphTrack& m : take.morphs) {
    if (std::find(morphs.begin(), morphs.end(), m.morph) != morphs.end()) continue;
    throw InputError(what + ": the model '" + character.name + "' has no morph target '" + m.morph +
                     "' that take '" + take.name + "' animates; use a model with it");
  }
  if (missing.empty()) return;
  std::string names;
  for (const std::string& m : missing) names += (names.empty() ? "" : ", ") + m;
  throw InputError(what + ": the model '" + character.name + "' lacks the bones " + names +
                   " that take '" + take.name + "' animates; use a model with those bones");
}

namespace {

// The segment [i, i + 1] around time_ms and the fraction within it (ends held).
std::pair<std::size_t, double> locate(const TakeTracks& take, double time_ms) {
  const auto& t = take.times_ms;
  if (t.size() == 1 || time_ms <= static_cast<double>(t.front())) return {0, 0.0};
  if (time_ms >= static_cast<double>(t.back())) return {t.size() - 2, 1.0};
  const auto it = std::upper_bound(t.begin(), t.end(), time_ms, [](double v, std::int64_t x) {
    return v < static_cast<double>(x);
  });
  const std::size_t i = static_cast<std::size_t>(it - t.begin()) - 1;
  return {i, (time_ms - static_cast<double>(t[i])) / static_cast<double>(t[i + 1] - t[i])};
}

glm::dquat rotationIn(const TakeTracks& take, const std::vector<glm::dquat>& values,
                      double time_ms) {
  if (values.empty()) return glm::dquat(1.0, 0.0, 0.0, 0.0);
  if (values.size() == 1) return glm::normalize(values[0]);
  const auto [i, u] = locate(take, time_ms);
  return slerpShortest(glm::normalize(values[i]), glm::normalize(values[i + 1]), u);
}

}  // namespace

glm::dquat rotationAt(const TakeTracks& take, const BoneTrack& track, double time_ms) {
  return rotationIn(take, track.rotations, time_ms);
}

glm::dvec3 translationAt(const TakeTracks& take, const BoneTrack& track, double time_ms) {
  if (track.translations_m.empty()) return glm::dvec3(0.0);
  if (track.translations_m.size() == 1) return track.translations_m[0];
  const auto [i, u] = locate(take, time_ms);
  return track.translations_m[i] * (1.0 - u) + track.translations_m[i + 1] * u;
}

glm::dquat headRotationAt(const TakeTracks& take, double time_ms) {
  return rotationIn(take, take.head_rotations, time_ms);
}

}  // namespace ilme::exporter
