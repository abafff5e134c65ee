// Sampling and checking of in-memory animations (no file I/O here; see animation_file.cpp).
#include "ilme/runtime/animation.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace ilme::runtime {

const char* toString(ErrorCode code) {
  switch (code) {
    case ErrorCode::ok:
      return "ok";
    case ErrorCode::cannot_open:
      return "cannot_open";
    case ErrorCode::cannot_write:
      return "cannot_write";
    case ErrorCode::not_an_animation:
      return "not_an_animation";
    case ErrorCode::unsupported_version:
      return "unsupported_version";
    case ErrorCode::corrupt:
      return "corrupt";
    case ErrorCode::invalid_data:
      return "invalid_data";
  }
  return "unknown";
}

int Animation::findBone(const std::string& name) const {
  for (std::size_t i = 0; i < bones.size(); ++i) {
    if (bones[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int Animation::findMorph(const std::string& name) const {
  for (std::size_t i = 0; i < morphs.size(); ++i) {
    if (morphs[i] == name) return static_cast<int>(i);
  }
  return -1;
}

const Take* Animation::findTake(const std::string& name) const {
  for (const auto& take : takes) {
    if (take.name == name) return &take;
  }
  return nullptr;
}

namespace {

bool finite(const glm::quat& q) {
  return std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
}
bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
bool unitLength(const glm::quat& q) {
  const float n = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
  return std::abs(n - 1.0f) < 1e-3f;
}

Result invalid(const std::string& message) {
  return Result::failure(ErrorCode::invalid_data, message);
}

}  // namespace

Result Animation::check() const {
  std::set<std::string> bone_names;
  for (std::size_t b = 0; b < bones.size(); ++b) {
    const auto& bone = bones[b];
    if (bone.name.empty()) return invalid("bone " + std::to_string(b) + " has no name");
    if (bone.name.size() > 0xffff) return invalid("bone name longer than 65535 bytes");
    if (!bone_names.insert(bone.name).second) {
      return invalid("bone '" + bone.name + "' appears twice; bone names must be unique");
    }
    if ((bone.channels & (kRotation | kTranslation)) == 0 ||
        (bone.channels & ~(kRotation | kTranslation)) != 0) {
      return invalid("bone '" + bone.name + "' has channel flags " + std::to_string(bone.channels) +
                     "; use rotation (1), translation (2) or both");
    }
  }
  std::set<std::string> morph_names;
  for (const auto& name : morphs) {
    if (name.empty() || name.size() > 0xffff) return invalid("a morph target has no name");
    if (!morph_names.insert(name).second) {
      return invalid("morph target '" + name + "' appears twice; names must be unique");
    }
  }
  std::set<std::string> take_names;
  for (const auto& take : takes) {
    const std::string where = "take '" + take.name + "'";
    if (take.name.empty()) return invalid("a take has no name; give every take a name");
    if (take.name.size() > 0xffff) return invalid(where + ": name longer than 65535 bytes");
    if (!take_names.insert(take.name).second) {
      return invalid(where + " appears twice; take names must be unique");
    }
    const std::size_t n = take.times_ms.size();
    if (n == 0) return invalid(where + " has no samples; a take needs at least one");
    if (n > 0xffffffffu) return invalid(where + " has more than 2^32 samples");
    for (std::size_t i = 1; i < n; ++i) {
      if (take.times_ms[i] <= take.times_ms[i - 1]) {
        return invalid(where + ": sample time " + std::to_string(take.times_ms[i]) + " ms at " +
                       std::to_string(i) + " does not come after " +
                       std::to_string(take.times_ms[i - 1]) + " ms; times must increase");
      }
    }
    if (take.rotations.size() != bones.size() || take.translations.size() != bones.size()) {
      return invalid(where + " has channels for " + std::to_string(take.rotations.size()) +
                     " bones, the animation has " + std::to_string(bones.size()));
    }
    for (std::size_t b = 0; b < bones.size(); ++b) {
      const auto& bone = bones[b];
      const std::size_t want_r = (bone.channels & kRotation) ? n : 0;
      const std::size_t want_t = (bone.channels & kTranslation) ? n : 0;
      if (take.rotations[b].size() != want_r || take.translations[b].size() != want_t) {
        return invalid(where + ", bone '" + bone.name +
                       "': " + std::to_string(take.rotations[b].size()) + " rotations and " +
                       std::to_string(take.translations[b].size()) + " translations for " +
                       std::to_string(n) + " samples");
      }
      for (std::size_t i = 0; i < want_r; ++i) {
        if (!finite(take.rotations[b][i]) || !unitLength(take.rotations[b][i])) {
          return invalid(where + ", bone '" + bone.name + "': rotation " + std::to_string(i) +
                         " is not a finite unit quaternion");
        }
      }
      for (std::size_t i = 0; i < want_t; ++i) {
        if (!finite(take.translations[b][i])) {
          return invalid(where + ", bone '" + bone.name + "': translation " + std::to_string(i) +
                         " is not finite");
        }
      }
    }
    if (take.morph_weights.size() != morphs.size()) {
      return invalid(where + " has weights for " + std::to_string(take.morph_weights.size()) +
                     " morph targets, the animation has " + std::to_string(morphs.size()));
    }
    for (std::size_t m = 0; m < morphs.size(); ++m) {
      if (take.morph_weights[m].size() != n) {
        return invalid(where + ", morph target '" + morphs[m] +
                       "': " + std::to_string(take.morph_weights[m].size()) + " weights for " +
                       std::to_string(n) + " samples");
      }
      for (float w : take.morph_weights[m]) {
        if (!std::isfinite(w)) {
          return invalid(where + ", morph target '" + morphs[m] + "': a weight is not finite");
        }
      }
    }
    if (!take.head_rotations.empty()) {
      if (take.head_rotations.size() != n) {
        return invalid(where + ": " + std::to_string(take.head_rotations.size()) +
                       " head rotations for " + std::to_string(n) + " samples");
      }
      for (std::size_t i = 0; i < n; ++i) {
        if (!finite(take.head_rotations[i]) || !unitLength(take.head_rotations[i])) {
          return invalid(where + ": head rotation " + std::to_string(i) +
                         " is not a finite unit quaternion");
        }
      }
    }
  }
  return Result::success();
}

namespace {

// Where `time_ms` falls: samples i0 and i1 = i0 + 1 (or i0 == i1 at and beyond the ends) and the
// weight of i1.
struct Segment {
  std::size_t i0 = 0;
  std::size_t i1 = 0;
  float alpha = 0.0f;
};

Segment locate(const std::vector<std::int32_t>& times, double time_ms, SampleCursor* cursor) {
  const std::size_t n = times.size();
  if (n <= 1 || time_ms <= times[0]) return {0, 0, 0.0f};
  if (time_ms >= times[n - 1]) return {n - 1, n - 1, 0.0f};
  // Here times[0] < time_ms < times[n - 1], so a segment i in [0, n - 2] exists.
  std::size_t i = cursor ? cursor->segment : n;
  if (i < n - 1 && times[i] <= time_ms) {
    if (time_ms >= times[i + 1]) {
      ++i;  // the usual case in playback: the next segment
      if (time_ms >= times[i + 1]) i = n;
    }
  } else {
    i = n;
  }
  if (i >= n - 1) {
    const auto it = std::upper_bound(times.begin(), times.end(), time_ms,
                                     [](double t, std::int32_t sample) { return t < sample; });
    i = static_cast<std::size_t>(it - times.begin()) - 1;
  }
  if (cursor) cursor->segment = i;
  const double t0 = times[i];
  const double t1 = times[i + 1];
  return {i, i + 1, static_cast<float>((time_ms - t0) / (t1 - t0))};
}

glm::quat interpolate(const glm::quat& a, glm::quat b, float alpha,
                      RotationInterpolation interpolation) {
  float cos_angle = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
  if (cos_angle < 0.0f) {  // the shortest path: q and -q are the same rotation
    b = -b;
    cos_angle = -cos_angle;
  }
  float wa = 1.0f - alpha;
  float wb = alpha;
  if (interpolation == RotationInterpolation::slerp && cos_angle < 0.9995f) {
    const float angle = std::acos(cos_angle);
    const float inv_sin = 1.0f / std::sin(angle);
    wa = std::sin(wa * angle) * inv_sin;
    wb = std::sin(wb * angle) * inv_sin;
  }
  glm::quat q(wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z);
  const float inv_norm = 1.0f / std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return glm::quat(q.w * inv_norm, q.x * inv_norm, q.y * inv_norm, q.z * inv_norm);
}

}  // namespace

void sample(const Take& take, double time_ms, BoneTransform* out, std::size_t bone_count,
            SampleCursor* cursor, RotationInterpolation interpolation) {
  const Segment s = locate(take.times_ms, time_ms, cursor);
  const std::size_t count = std::min(bone_count, take.rotations.size());
  for (std::size_t b = 0; b < count; ++b) {
    const auto& rotations = take.rotations[b];
    const auto& translations = take.translations[b];
    if (rotations.empty()) {
      out[b].rotation = glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
    } else if (s.i0 == s.i1) {
      out[b].rotation = rotations[s.i0];
    } else {
      out[b].rotation = interpolate(rotations[s.i0], rotations[s.i1], s.alpha, interpolation);
    }
    if (translations.empty()) {
      out[b].translation = glm::vec3(0.0f);
    } else {
      const glm::vec3& p0 = translations[s.i0];
      const glm::vec3& p1 = translations[s.i1];
      out[b].translation = p0 + (p1 - p0) * s.alpha;
    }
  }
}

glm::quat sampleHead(const Take& take, double time_ms, SampleCursor* cursor,
                     RotationInterpolation interpolation) {
  if (take.head_rotations.empty()) return glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
  const Segment s = locate(take.times_ms, time_ms, cursor);
  if (s.i0 == s.i1) return take.head_rotations[s.i0];
  return interpolate(take.head_rotations[s.i0], take.head_rotations[s.i1], s.alpha, interpolation);
}

float sampleMorph(const Take& take, std::size_t morph, double time_ms, SampleCursor* cursor) {
  if (morph >= take.morph_weights.size() || take.morph_weights[morph].empty()) return 0.0f;
  const std::vector<float>& w = take.morph_weights[morph];
  const Segment s = locate(take.times_ms, time_ms, cursor);
  if (s.i0 == s.i1) return w[s.i0];
  return w[s.i0] + (w[s.i1] - w[s.i0]) * s.alpha;
}

Pose makePose(const Animation& animation) {
  Pose pose;
  pose.bones.resize(animation.bones.size());
  return pose;
}

void sample(const Take& take, double time_ms, Pose& pose, SampleCursor* cursor,
            RotationInterpolation interpolation) {
  // Locate once through the cursor; the head lookup then hits the cursor's segment at once.
  sample(take, time_ms, pose.bones.data(), pose.bones.size(), cursor, interpolation);
  pose.head = sampleHead(take, time_ms, cursor, interpolation);
}

}  // namespace ilme::runtime
