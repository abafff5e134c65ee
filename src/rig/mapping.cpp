#include "ilme/rig/mapping.hpp"

#include <algorithm>
#include <map>
#include <sstream>

#include "ilme/model/rotation.hpp"
#include "ilme/rig/control_stick.hpp"

namespace ilme::rig {
namespace {

ValueState combine(ValueState so_far, ValueState next) {
  if (!isReal(so_far)) return so_far;
  if (!isReal(next)) return next;
  return (so_far == ValueState::interpolated || next == ValueState::interpolated)
             ? ValueState::interpolated
             : ValueState::observed;
}

// Clamps each axis to its limit; true if any changed.
bool applyLimits(const RigBone& bone, double (&components)[3]) {
  bool changed = false;
  for (int axis = 0; axis < 3; ++axis) {
    if (!bone.limits[axis]) continue;
    const double clamped =
        std::clamp(components[axis], bone.limits[axis]->min, bone.limits[axis]->max);
    changed = changed || clamped != components[axis];
    components[axis] = clamped;
  }
  return changed;
}

// Angles about X, Y, Z (degrees) as Ry(y) Rx(x) Rz(z), the thesis's yaw-pitch-roll order.
glm::dquat rotationFromAngles(const double (&deg)[3]) {
  return quatFromEuler(EulerDeg{deg[1], deg[0], deg[2]});
}

}  // namespace

std::string RigMappingSummary::brief() const {
  std::ostringstream out;
  out << frames << " frames, " << bones << " bones; " << stick_clamped
      << " stick samples beyond the outer ring, " << limited << " limited, " << unreal
      << " from unreal sources";
  if (head_missing) out << "; no head data: head bones at rest";
  return out.str();
}

std::vector<std::string> boneChannels(const RigBone& bone) {
  if (bone.mode == BoneMode::rotate) {
    return {bone.bone + ".qw", bone.bone + ".qx", bone.bone + ".qy", bone.bone + ".qz"};
  }
  return {bone.bone + ".tx", bone.bone + ".ty", bone.bone + ".tz"};
}

RigMapping mapToBones(const RigProfile& rig, const Clip& face, const Clip* head) {
  const std::string where = "rig '" + (rig.name.empty() ? std::string("unnamed") : rig.name) + "'";
  throwIfInvalid(rig.validate(), where);
  const ChannelLayout& layout = face.channels();
  std::vector<std::string> markers;
  for (const auto& name : layout.names()) {
    if (name.size() > 2 && name.compare(name.size() - 2, 2, ".x") == 0) {
      const std::string marker = name.substr(0, name.size() - 2);
      if (layout.find(marker + ".y")) markers.push_back(marker);
    }
  }
  rig.requireMarkers(markers, where);

  std::size_t yaw = 0, pitch = 0, roll = 0;
  const bool use_head = head != nullptr && !head->empty();
  if (use_head) {
    const auto& h = head->channels();
    if (!h.find("yaw_deg") || !h.find("pitch_deg") || !h.find("roll_deg")) {
      throw InputError(where +
                       ": the head clip has no yaw_deg, pitch_deg and roll_deg channels; "
                       "give it a head CSV made by `ilme head`");
    }
    yaw = h.index("yaw_deg");
    pitch = h.index("pitch_deg");
    roll = h.index("roll_deg");
  }

  // Per bone: its source channels and output channels.
  struct Plan {
    const RigBone* bone;
    std::size_t x = 0, y = 0;  // marker sources
    int parent = -1;           // index into plans
    std::size_t out = 0;       // first output channel
  };
  std::vector<Plan> plans;
  std::vector<std::string> names;
  std::map<std::string, int> index_of;
  for (const auto& bone : rig.bones) {
    Plan plan{&bone};
    if (!bone.isHead()) {
      plan.x = layout.index(bone.source + ".x");
      plan.y = layout.index(bone.source + ".y");
    }
    plan.out = names.size();
    for (auto& channel : boneChannels(bone)) names.push_back(std::move(channel));
    index_of[bone.bone] = static_cast<int>(plans.size());
    plans.push_back(plan);
  }
  for (auto& plan : plans) {
    if (!plan.bone->parent.empty()) plan.parent = index_of.at(plan.bone->parent);
  }

  RigMapping result{Clip(ChannelLayout(names)), {}};
  result.summary.bones = static_cast<std::int64_t>(plans.size());
  result.summary.head_missing =
      !use_head &&
      std::any_of(rig.bones.begin(), rig.bones.end(), [](const RigBone& b) { return b.isHead(); });
  result.bones.reserve(face.size());
  std::vector<glm::dquat> rotation(plans.size());
  std::vector<ValueState> state(plans.size());
  for (const Frame& in : face.frames()) {
    Frame out(in.time_ms, names.size());
    std::optional<Frame> head_frame;
    if (use_head) head_frame = head->valueAt(in.time_ms);
    // Rotations first (children of the jaw need the jaw's rotation), then translations.
    for (int pass = 0; pass < 2; ++pass) {
      for (std::size_t i = 0; i < plans.size(); ++i) {
        const Plan& plan = plans[i];
        const RigBone& bone = *plan.bone;
        if ((bone.mode == BoneMode::rotate) != (pass == 0)) continue;
        double c[3] = {0.0, 0.0, 0.0};
        if (bone.isHead()) {
          if (head_frame) {
            c[0] = head_frame->values[pitch] * bone.head_gain;
            c[1] = head_frame->values[yaw] * bone.head_gain;
            c[2] = head_frame->values[roll] * bone.head_gain;
            state[i] = combine(combine(combine(ValueState::observed, head_frame->states[yaw]),
                                       head_frame->states[pitch]),
                               head_frame->states[roll]);
          } else {
            state[i] = ValueState::observed;  // no head data: deliberately at rest (summary says)
          }
        } else {
          ControlStick stick(bone.scale);
          stick.setValue({in.values[plan.x], in.values[plan.y]});
          if (stick.clamped()) ++result.summary.stick_clamped;
          const glm::dvec2 v = stick.boneValue();
          c[bone.stick_x.axis] += bone.stick_x.sign * v.x;
          c[bone.stick_y.axis] += bone.stick_y.sign * v.y;
          state[i] = combine(in.states[plan.x], in.states[plan.y]);
        }
        if (applyLimits(bone, c)) ++result.summary.limited;
        if (bone.mode == BoneMode::rotate) {
          rotation[i] =
              bone.isHead() && !head_frame ? glm::dquat(1, 0, 0, 0) : rotationFromAngles(c);
          const glm::dquat& q = rotation[i];
          const double values[4] = {q.w, q.x, q.y, q.z};
          for (int k = 0; k < 4; ++k) out.set(plan.out + k, values[k], state[i]);
        } else {
          glm::dvec3 d(c[0], c[1], c[2]);
          if (plan.parent >= 0) {
            // The marker cannot see the axis its stick does not drive (depth, for a camera in
            // front): there the bone follows the parent. Then remove the parent's share:
            // R^-1 (r + d) - r, in the parent's frame.
            const glm::dquat& parent_rotation = rotation[plan.parent];
            const glm::dvec3& r = bone.offset_from_parent_m;
            const glm::dvec3 parent_share = parent_rotation * r - r;
            for (int axis = 0; axis < 3; ++axis) {
              if (axis != bone.stick_x.axis && axis != bone.stick_y.axis)
                d[axis] = parent_share[axis];
            }
            d = glm::inverse(parent_rotation) * (r + d) - r;
            state[i] = combine(state[i], state[plan.parent]);
          }
          for (int k = 0; k < 3; ++k) out.set(plan.out + k, d[k], state[i]);
        }
        if (!isReal(state[i])) ++result.summary.unreal;
      }
    }
    result.bones.append(std::move(out));
  }
  result.summary.frames = static_cast<std::int64_t>(result.bones.size());
  return result;
}

}  // namespace ilme::rig
