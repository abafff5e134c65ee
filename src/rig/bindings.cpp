#include "ilme/rig/bindings.hpp"

#include <algorithm>
#include <cctype>

namespace ilme::rig {

namespace {

std::string key(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
    }
  }
  return out;
}

bool endsWith(std::string_view text, std::string_view tail) {
  return text.size() >= tail.size() && text.substr(text.size() - tail.size()) == tail;
}

std::string listOf(const std::vector<std::string>& names, std::size_t most = 12) {
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < most; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > most) out += ", ... (" + std::to_string(names.size()) + " in all)";
  return out.empty() ? "none" : out;
}

// A bone name without its namespace ("mixamorig:Head", "Armature|Head") or common rig prefixes.
std::string boneKey(std::string_view name) {
  for (char sep : {':', '|'}) {
    const auto at = name.rfind(sep);
    if (at != std::string_view::npos) name = name.substr(at + 1);
  }
  std::string k = key(name);
  for (const char* prefix :
       {"mixamorig", "jbipc", "bip01", "bip001", "def", "cc_base_", "ccbase", "rigify", "bone"}) {
    const std::string p = key(prefix);
    if (k.size() > p.size() && k.compare(0, p.size(), p) == 0) k = k.substr(p.size());
  }
  return k;
}

}  // namespace

const std::vector<std::string>& arkitNames() {
  static const std::vector<std::string> kNames = {"EyeBlinkLeft",
                                                  "EyeLookDownLeft",
                                                  "EyeLookInLeft",
                                                  "EyeLookOutLeft",
                                                  "EyeLookUpLeft",
                                                  "EyeSquintLeft",
                                                  "EyeWideLeft",
                                                  "EyeBlinkRight",
                                                  "EyeLookDownRight",
                                                  "EyeLookInRight",
                                                  "EyeLookOutRight",
                                                  "EyeLookUpRight",
                                                  "EyeSquintRight",
                                                  "EyeWideRight",
                                                  "JawForward",
                                                  "JawRight",
                                                  "JawLeft",
                                                  "JawOpen",
                                                  "MouthClose",
                                                  "MouthFunnel",
                                                  "MouthPucker",
                                                  "MouthRight",
                                                  "MouthLeft",
                                                  "MouthSmileLeft",
                                                  "MouthSmileRight",
                                                  "MouthFrownLeft",
                                                  "MouthFrownRight",
                                                  "MouthDimpleLeft",
                                                  "MouthDimpleRight",
                                                  "MouthStretchLeft",
                                                  "MouthStretchRight",
                                                  "MouthRollLower",
                                                  "MouthRollUpper",
                                                  "MouthShrugLower",
                                                  "MouthShrugUpper",
                                                  "MouthPressLeft",
                                                  "MouthPressRight",
                                                  "MouthLowerDownLeft",
                                                  "MouthLowerDownRight",
                                                  "MouthUpperUpLeft",
                                                  "MouthUpperUpRight",
                                                  "BrowDownLeft",
                                                  "BrowDownRight",
                                                  "BrowInnerUp",
                                                  "BrowOuterUpLeft",
                                                  "BrowOuterUpRight",
                                                  "CheekPuff",
                                                  "CheekSquintLeft",
                                                  "CheekSquintRight",
                                                  "NoseSneerLeft",
                                                  "NoseSneerRight",
                                                  "TongueOut"};
  return kNames;
}

std::optional<std::string> arkitNameOf(std::string_view morph) {
  // "blendShape1.jawOpen", "Face.M_F00_000_00_Fcl_jawOpen": the part after the last separator.
  for (char sep : {'.', ':', '|'}) {
    const auto at = morph.rfind(sep);
    // A trailing ".L" / ".R" is a side, not a prefix.
    if (at != std::string_view::npos && at + 2 != morph.size()) morph = morph.substr(at + 1);
  }
  std::string text(morph);
  // "AK_25_JawOpen", "ARKit_jawOpen", "Face_jawOpen": drop a leading word-and-number prefix.
  std::string lowered = key(text);
  std::string side;
  const std::string raw = text;
  if (endsWith(raw, "_L") || endsWith(raw, ".L") || endsWith(raw, "-L") || endsWith(raw, "_l") ||
      endsWith(raw, " L")) {
    side = "left";
    lowered.pop_back();
  } else if (endsWith(raw, "_R") || endsWith(raw, ".R") || endsWith(raw, "-R") ||
             endsWith(raw, "_r") || endsWith(raw, " R")) {
    side = "right";
    lowered.pop_back();
  }
  const auto match = [&](const std::string& candidate) -> std::optional<std::string> {
    for (const std::string& name : arkitNames()) {
      if (key(name) == candidate) return name;
    }
    return std::nullopt;
  };
  std::vector<std::string> stems = {lowered};
  // Prefixes: "ak25", "arkit", "face", "bs", "blendshape" (and digits after them).
  for (const char* prefix : {"ak", "arkit", "face", "bs", "blendshape", "shape", "ex"}) {
    const std::string p = prefix;
    if (lowered.size() > p.size() && lowered.compare(0, p.size(), p) == 0) {
      std::size_t at = p.size();
      while (at < lowered.size() && std::isdigit(static_cast<unsigned char>(lowered[at]))) ++at;
      stems.push_back(lowered.substr(at));
    }
  }
  for (const std::string& stem : stems) {
    if (!side.empty()) {
      if (auto found = match(stem + side)) return found;
    }
    if (auto found = match(stem)) return found;
  }
  return std::nullopt;
}

std::optional<std::string> conventionalBone(const std::vector<std::string>& bones,
                                            const std::string& role,
                                            const std::map<std::string, std::string>& humanoid) {
  if (const auto it = humanoid.find(role); it != humanoid.end()) {
    if (std::find(bones.begin(), bones.end(), it->second) != bones.end()) return it->second;
  }
  std::vector<std::string> keys = {role};
  if (role == "jaw") keys = {"jaw", "jawbone", "lowerjaw", "jawroot", "facialjaw", "jaw01"};
  if (role == "head") keys = {"head", "head01", "headbone"};
  if (role == "neck") keys = {"neck", "neck01", "neck1", "neckbone"};
  for (const std::string& k : keys) {
    for (const std::string& bone : bones) {
      if (boneKey(bone) == k) return bone;
    }
  }
  // Then the last word of a prefixed name ("RobotArmature_Neck", "DEF-head", "Rig.Jaw").
  for (const std::string& k : keys) {
    for (const std::string& bone : bones) {
      const auto at = bone.find_last_of(":|_.- ");
      if (at != std::string::npos && key(bone.substr(at + 1)) == k) return bone;
    }
  }
  return std::nullopt;
}

AutoBinding autoBind(const RigProfile& rig, const std::vector<std::string>& bones,
                     const std::vector<std::string>& morphs,
                     const std::map<std::string, std::string>& humanoid) {
  AutoBinding out;
  for (const std::string& morph : morphs) {
    if (const auto name = arkitNameOf(morph)) {
      CharacterTarget t;
      t.kind = TargetKind::morph;
      t.target = morph;
      t.terms = {{std::string(kArkitSource) + *name, 1.0}};
      t.automatic = true;
      out.targets.push_back(std::move(t));
    } else {
      out.unbound_morphs.push_back(morph);
    }
  }
  const auto bone_target = [&](const std::string& bone, const std::string& from, double gain) {
    CharacterTarget t;
    t.kind = TargetKind::bone;
    t.target = bone;
    t.from = from;
    t.gain = gain;
    t.automatic = true;
    out.targets.push_back(std::move(t));
  };
  // A character with the rig's own bone names (Ilme's default rig): every rig bone onto its
  // namesake.
  const bool default_rig =
      !rig.bones.empty() && std::all_of(rig.bones.begin(), rig.bones.end(), [&](const RigBone& b) {
        return std::find(bones.begin(), bones.end(), b.bone) != bones.end();
      });
  // A face moved by ARKit morph targets is not moved by face bones too (that would count the
  // motion twice): then only the head's rotation goes onto bones.
  const bool morph_face = !out.targets.empty();
  const bool jaw_morph = std::any_of(out.targets.begin(), out.targets.end(), [](const auto& t) {
    return t.terms.size() == 1 && t.terms[0].source == std::string(kArkitSource) + "JawOpen";
  });
  if (default_rig) {
    for (const RigBone& b : rig.bones) {
      if (!morph_face || b.isHead()) bone_target(b.bone, b.bone, 1.0);
    }
    return out;
  }
  // The take's head rotation: from its neck bone when the rig has one, else the head sensors.
  std::string head_from = kHeadSource;
  for (const RigBone& b : rig.bones) {
    if (b.isHead()) head_from = b.bone;
  }
  const auto neck = conventionalBone(bones, "neck", humanoid);
  const auto head = conventionalBone(bones, "head", humanoid);
  if (neck && head) {
    bone_target(*neck, head_from, 0.5);
    bone_target(*head, head_from, 0.5);
  } else if (neck || head) {
    bone_target(neck ? *neck : *head, head_from, 1.0);
  }
  const auto jaw = conventionalBone(bones, "jaw", humanoid);
  if (jaw && rig.find("jaw") && !jaw_morph) {
    bone_target(*jaw, "jaw", 1.0);
  }
  return out;
}

std::vector<CharacterTarget> bindCharacter(const RigProfile& rig,
                                           const std::vector<std::string>& bones,
                                           const std::vector<std::string>& morphs,
                                           const std::map<std::string, std::string>& humanoid,
                                           const std::string& rig_where,
                                           const std::string& character_where) {
  if (!rig.targets.empty()) {
    for (const CharacterTarget& t : rig.targets) {
      const bool bone = t.kind == TargetKind::bone;
      const auto& names = bone ? bones : morphs;
      if (std::find(names.begin(), names.end(), t.target) != names.end()) continue;
      throw InputError(rig_where + ": target " + (bone ? "bone '" : "morph target '") + t.target +
                       "' is not in " + character_where + " (it has the " +
                       (bone ? "bones " : "morph targets ") + listOf(names) +
                       "); rename the target or remove it");
    }
    return rig.targets;
  }
  AutoBinding autobound = autoBind(rig, bones, morphs, humanoid);
  if (autobound.targets.empty()) {
    throw InputError(character_where +
                     ": nothing in it follows a convention Ilme binds on its own (its bones: " +
                     listOf(bones) + "; its morph targets: " + listOf(morphs) +
                     "); name ARKit blendshapes or a Head / Neck / Jaw bone, or give a rig "
                     "profile with targets (--rig FILE)");
  }
  return autobound.targets;
}

}  // namespace ilme::rig
