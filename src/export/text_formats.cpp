#include "ilme/export/text_formats.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>

#include "ilme/model/atomic_file.hpp"
#include "ilme/model/csv.hpp"
#include "ilme/model/rotation.hpp"
#include "ilme/rig/bindings.hpp"

namespace ilme::exporter {

namespace {

constexpr double kPi = 3.14159265358979323846;

double clamp01(double v) { return std::clamp(v, 0.0, 1.0); }

const BoneTrack* findTrack(const TakeTracks& take, const std::string& bone) {
  for (const BoneTrack& t : take.bones) {
    if (t.bone == bone) return &t;
  }
  return nullptr;
}

void writeText(const std::filesystem::path& path, const std::string& text) {
  writeFileAtomically(path, [&text](std::ostream& out) { out << text; });
}

}  // namespace

std::string TextSummary::brief() const {
  return std::to_string(rows) + " rows of " + std::to_string(columns) + " values";
}

// ---------------------------------------------------------------------------------------- BVH

Status BvhOptions::validate() const {
  if (!(frame_time_ms >= 0.0) || frame_time_ms > 10000.0) {
    return Status::invalid("frame_time_ms is " + std::to_string(frame_time_ms) +
                           ", must be 0 (the take's mean interval) to 10000");
  }
  return Status::ok();
}

std::string encodeBvh(const character::Character& character, const TakeTracks& take,
                      const BvhOptions& options, TextSummary* summary) {
  throwIfInvalid(options.validate(), "BVH export");
  requireCompatible(character, take, "BVH export");
  const auto& bones = character.skeleton.bones;
  const int count = static_cast<int>(bones.size());
  const std::optional<int> head_bone = character.skeleton.find("head");

  // Which bones to write: every bone, or the animated ones and their ancestors.
  std::vector<bool> keep(count, options.all_bones);
  for (const BoneTrack& track : take.bones) {
    for (int b = *character.skeleton.find(track.bone); b >= 0; b = bones[b].parent) keep[b] = true;
  }
  const bool fold_head = head_bone && foldsHeadSensor(take);
  if (fold_head) {
    for (int b = *head_bone; b >= 0; b = bones[b].parent) keep[b] = true;
  }
  std::vector<const BoneTrack*> track_of(count, nullptr);
  for (const BoneTrack& track : take.bones) track_of[*character.skeleton.find(track.bone)] = &track;
  const auto translates = [&](int b) {
    return bones[b].parent < 0 || (track_of[b] != nullptr && !track_of[b]->translations_m.empty());
  };

  std::ostringstream out;
  std::vector<int> order;  // joints in declaration (depth-first) order: MOTION's column order
  std::size_t columns = 0;
  const auto cm = [](double m) { return formatFixed(m * 100.0, 6); };
  const std::function<void(int, int)> joint = [&](int b, int depth) {
    const std::string pad(static_cast<std::size_t>(depth), '\t');
    const glm::dvec3 offset = bones[b].rest_translation_m;
    out << pad << (bones[b].parent < 0 ? "ROOT " : "JOINT ") << bones[b].name << "\n"
        << pad << "{\n";
    out << pad << "\tOFFSET " << cm(offset.x) << ' ' << cm(offset.y) << ' ' << cm(offset.z) << '\n';
    if (translates(b)) {
      out << pad << "\tCHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation\n";
      columns += 6;
    } else {
      out << pad << "\tCHANNELS 3 Yrotation Xrotation Zrotation\n";
      columns += 3;
    }
    order.push_back(b);
    bool has_child = false;
    for (int c = 0; c < count; ++c) {
      if (bones[c].parent == b && keep[c]) {
        joint(c, depth + 1);
        has_child = true;
      }
    }
    if (!has_child) {
      out << pad << "\tEnd Site\n"
          << pad << "\t{\n"
          << pad << "\t\tOFFSET 0 1 0\n"
          << pad << "\t}\n";
    }
    out << pad << "}\n";
  };
  out << "HIERARCHY\n";
  for (int b = 0; b < count; ++b) {
    if (bones[b].parent < 0 && keep[b]) joint(b, 0);
  }

  const double duration = static_cast<double>(take.times_ms.back() - take.times_ms.front());
  const std::size_t samples = take.sampleCount();
  double step = options.frame_time_ms;
  if (step <= 0.0) step = samples > 1 ? duration / static_cast<double>(samples - 1) : 40.0;
  const std::size_t frames = static_cast<std::size_t>(std::floor(duration / step + 1e-6)) + 1;
  out << "MOTION\nFrames: " << frames << "\nFrame Time: " << formatFixed(step / 1000.0, 7) << '\n';
  for (std::size_t f = 0; f < frames; ++f) {
    const double t = static_cast<double>(take.times_ms.front()) + static_cast<double>(f) * step;
    bool first = true;
    for (int b : order) {
      const BoneTrack* track = track_of[b];
      const glm::dvec3 position =
          bones[b].rest_translation_m + (track ? translationAt(take, *track, t) : glm::dvec3(0.0));
      glm::dquat rotation = bones[b].rest_rotation;
      if (track) rotation = rotation * rotationAt(take, *track, t);
      if (fold_head && b == *head_bone) rotation = rotation * headRotationAt(take, t);
      const EulerDeg e = eulerFromQuat(rotation);
      const auto value = [&](const std::string& v) {
        out << (first ? "" : " ") << v;
        first = false;
      };
      if (translates(b)) {
        value(cm(position.x));
        value(cm(position.y));
        value(cm(position.z));
      }
      value(formatFixed(e.yaw_deg, 6));
      value(formatFixed(e.pitch_deg, 6));
      value(formatFixed(e.roll_deg, 6));
    }
    out << '\n';
  }
  if (summary != nullptr) *summary = {frames, columns};
  return out.str();
}

TextSummary writeBvh(const character::Character& character, const TakeTracks& take,
                     const BvhOptions& options, const std::filesystem::path& path) {
  TextSummary summary;
  const std::string text = encodeBvh(character, take, options, &summary);
  writeText(path, text);
  return summary;
}

// --------------------------------------------------------------------------------- channel CSV

TextSummary writeChannelCsv(const character::Character& character,
                            const std::vector<TakeTracks>& takes,
                            const std::filesystem::path& path) {
  for (const TakeTracks& take : takes) requireCompatible(character, take, "CSV export");
  // Columns: the union of the takes' channels, in skeleton order.
  struct Column {
    int bone;
    bool rotation;
  };
  std::vector<Column> columns;
  bool head_sensor = false;
  for (std::size_t b = 0; b < character.skeleton.bones.size(); ++b) {
    bool rotates = false, translates = false;
    for (const TakeTracks& take : takes) {
      if (const BoneTrack* t = findTrack(take, character.skeleton.bones[b].name)) {
        rotates = rotates || !t->rotations.empty();
        translates = translates || !t->translations_m.empty();
      }
    }
    if (rotates) columns.push_back({static_cast<int>(b), true});
    if (translates) columns.push_back({static_cast<int>(b), false});
  }
  for (const TakeTracks& take : takes) head_sensor = head_sensor || !take.head_rotations.empty();
  // Morph weights (a take on a character with morph targets), in the order first met.
  std::vector<std::string> morph_columns;
  for (const TakeTracks& take : takes) {
    for (const MorphTrack& m : take.morphs) {
      if (std::find(morph_columns.begin(), morph_columns.end(), m.morph) == morph_columns.end()) {
        morph_columns.push_back(m.morph);
      }
    }
  }

  std::ostringstream out;
  out << "take,time_ms";
  std::size_t values = 1;
  const auto rotation_header = [&out, &values](const std::string& name) {
    for (const char* s : {".qw", ".qx", ".qy", ".qz", ".yaw_deg", ".pitch_deg", ".roll_deg"}) {
      out << ',' << name << s;
    }
    values += 7;
  };
  for (const Column& c : columns) {
    const std::string& name = character.skeleton.bones[c.bone].name;
    if (c.rotation) {
      rotation_header(name);
    } else {
      out << ',' << name << ".x_m," << name << ".y_m," << name << ".z_m";
      values += 3;
    }
  }
  if (head_sensor) rotation_header("head_sensor");
  for (const std::string& m : morph_columns) out << ',' << m << ".weight";
  values += morph_columns.size();
  out << '\n';
  const auto rotation_cells = [&out](const glm::dquat& q) {
    const EulerDeg e = eulerFromQuat(q);
    for (double v : {q.w, q.x, q.y, q.z, e.yaw_deg, e.pitch_deg, e.roll_deg}) {
      out << ',' << formatNumber(v == 0.0 ? 0.0 : v);
    }
  };
  std::size_t rows = 0;
  for (const TakeTracks& take : takes) {
    for (std::size_t s = 0; s < take.sampleCount(); ++s) {
      out << take.name << ',' << take.times_ms[s];
      for (const Column& c : columns) {
        const BoneTrack* t = findTrack(take, character.skeleton.bones[c.bone].name);
        if (c.rotation) {
          if (t != nullptr && !t->rotations.empty()) {
            rotation_cells(glm::normalize(t->rotations[s]));
          } else {
            out << ",,,,,,,";
          }
        } else if (t != nullptr && !t->translations_m.empty()) {
          const glm::dvec3& v = t->translations_m[s];
          out << ',' << formatNumber(v.x) << ',' << formatNumber(v.y) << ',' << formatNumber(v.z);
        } else {
          out << ",,,";
        }
      }
      if (head_sensor) {
        if (!take.head_rotations.empty()) {
          rotation_cells(glm::normalize(take.head_rotations[s]));
        } else {
          out << ",,,,,,,";
        }
      }
      for (const std::string& name : morph_columns) {
        const auto m = std::find_if(take.morphs.begin(), take.morphs.end(),
                                    [&name](const MorphTrack& t) { return t.morph == name; });
        out << ',';
        if (m != take.morphs.end()) out << formatNumber(m->weights[s]);
      }
      out << '\n';
      ++rows;
    }
  }
  writeText(path, out.str());
  return {rows, values};
}

// ------------------------------------------------------------------------------ Live Link Face

const std::vector<std::string>& arkitBlendshapes() { return rig::arkitNames(); }

Status LiveLinkOptions::validate() const {
  for (double v : {jaw_open_full_deg, lip_gap_full_m, jaw_hinge_to_lips_m, smile_full_m,
                   frown_full_m, stretch_full_m, pucker_full_m, funnel_full_m, brow_up_full_m,
                   brow_down_full_m, cheek_puff_full_m, cheek_squint_full_m}) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      return Status::invalid("every Live Link full-scale value must be positive");
    }
  }
  if (!(fps > 0.0 && fps <= 1000.0)) {
    return Status::invalid("fps is " + std::to_string(fps) + ", must be above 0 (default 60)");
  }
  return Status::ok();
}

std::string liveLinkTimecode(std::int64_t time_ms, double fps) {
  const std::int64_t total_s = time_ms / 1000;
  const double in_second_s = static_cast<double>(time_ms - total_s * 1000) / 1000.0;
  const double frames = in_second_s * fps;
  const auto frame = static_cast<std::int64_t>(std::floor(frames + 1e-9));
  const auto fraction = static_cast<std::int64_t>(std::llround((frames - frame) * 1000.0));
  char text[64];
  std::snprintf(text, sizeof text, "%02lld:%02lld:%02lld:%02lld.%03lld",
                static_cast<long long>(total_s / 3600), static_cast<long long>(total_s / 60 % 60),
                static_cast<long long>(total_s % 60), static_cast<long long>(frame),
                static_cast<long long>(std::min<std::int64_t>(fraction, 999)));
  return text;
}

std::vector<std::vector<double>> liveLinkValues(const TakeTracks& take,
                                                const LiveLinkOptions& options) {
  throwIfInvalid(options.validate(), "Live Link export");
  const auto& names = arkitBlendshapes();
  const auto index = [&names](const char* name) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  const auto offset = [&take](const char* bone, std::size_t s) {
    const BoneTrack* t = findTrack(take, bone);
    return t != nullptr && !t->translations_m.empty() ? t->translations_m[s] : glm::dvec3(0.0);
  };
  const auto rotation = [&take](const char* bone, std::size_t s) {
    const BoneTrack* t = findTrack(take, bone);
    return t != nullptr && !t->rotations.empty() ? glm::normalize(t->rotations[s])
                                                 : glm::dquat(1.0, 0.0, 0.0, 0.0);
  };
  const LiveLinkOptions& o = options;
  std::vector<std::vector<double>> rows;
  for (std::size_t s = 0; s < take.sampleCount(); ++s) {
    std::vector<double> v(names.size() + 9, 0.0);
    const auto set = [&](const char* name, double value) { v[index(name)] = clamp01(value); };
    // Jaw and lips.
    const double jaw_deg = eulerFromQuat(rotation("jaw", s)).pitch_deg;
    const double jaw_open = clamp01(jaw_deg / o.jaw_open_full_deg);
    set("JawOpen", jaw_open);
    const glm::dvec3 upper = offset("lip_upper", s), lower = offset("lip_lower", s);
    const double jaw_drop_m = std::max(0.0, jaw_deg) * kPi / 180.0 * o.jaw_hinge_to_lips_m;
    const double lip_gap_m = upper.y - (lower.y - jaw_drop_m);
    set("MouthClose", jaw_open - std::max(0.0, lip_gap_m) / o.lip_gap_full_m);
    set("MouthFunnel", 0.5 * (upper.z + lower.z) / o.funnel_full_m);
    // Mouth corners: +X is the actor's left, so "out" is +x on the left and -x on the right.
    const glm::dvec3 left = offset("mouth_left", s), right = offset("mouth_right", s);
    const double out_left = left.x, out_right = -right.x;
    set("MouthSmileLeft", (0.7 * left.y + 0.3 * std::max(0.0, out_left)) / o.smile_full_m);
    set("MouthSmileRight", (0.7 * right.y + 0.3 * std::max(0.0, out_right)) / o.smile_full_m);
    set("MouthFrownLeft", -left.y / o.frown_full_m);
    set("MouthFrownRight", -right.y / o.frown_full_m);
    set("MouthStretchLeft", (out_left - std::max(0.0, left.y)) / o.stretch_full_m);
    set("MouthStretchRight", (out_right - std::max(0.0, right.y)) / o.stretch_full_m);
    set("MouthPucker", -0.5 * (out_left + out_right) / o.pucker_full_m);
    // Brows.
    const double inner_l = offset("brow_left_inner", s).y,
                 inner_r = offset("brow_right_inner", s).y;
    const double outer_l = offset("brow_left_outer", s).y,
                 outer_r = offset("brow_right_outer", s).y;
    set("BrowInnerUp", 0.5 * (inner_l + inner_r) / o.brow_up_full_m);
    set("BrowOuterUpLeft", outer_l / o.brow_up_full_m);
    set("BrowOuterUpRight", outer_r / o.brow_up_full_m);
    set("BrowDownLeft", -0.5 * (inner_l + outer_l) / o.brow_down_full_m);
    set("BrowDownRight", -0.5 * (inner_r + outer_r) / o.brow_down_full_m);
    // Cheeks.
    const glm::dvec3 cheek_l = offset("cheek_left", s), cheek_r = offset("cheek_right", s);
    set("CheekPuff", 0.5 * (cheek_l.x - cheek_r.x) / o.cheek_puff_full_m);
    set("CheekSquintLeft", cheek_l.y / o.cheek_squint_full_m);
    set("CheekSquintRight", cheek_r.y / o.cheek_squint_full_m);
    // Head: sensors, then the neck's and head's own rotations, as radians.
    const glm::dquat head_total =
        rotation("neck", s) * rotation("head", s) *
        (take.head_rotations.empty() ? glm::dquat(1.0, 0.0, 0.0, 0.0)
                                     : glm::normalize(take.head_rotations[s]));
    const EulerDeg e = eulerFromQuat(head_total);
    v[names.size() + 0] = e.yaw_deg * kPi / 180.0;
    v[names.size() + 1] = e.pitch_deg * kPi / 180.0;
    v[names.size() + 2] = e.roll_deg * kPi / 180.0;
    rows.push_back(std::move(v));
  }
  return rows;
}

TextSummary writeLiveLinkCsv(const character::Character& character, const TakeTracks& take,
                             std::int64_t take_start_ms, const LiveLinkOptions& options,
                             const std::filesystem::path& path) {
  requireCompatible(character, take, "Live Link export");
  return writeLiveLinkRows(take.times_ms, liveLinkValues(take, options), take_start_ms, options,
                           path);
}

TextSummary writeLiveLinkRows(const std::vector<std::int64_t>& times_ms,
                              const std::vector<std::vector<double>>& rows,
                              std::int64_t take_start_ms, const LiveLinkOptions& options,
                              const std::filesystem::path& path) {
  std::ostringstream out;
  out << "Timecode,BlendShapeCount";
  for (const std::string& name : arkitBlendshapes()) out << ',' << name;
  for (const char* name : {"HeadYaw", "HeadPitch", "HeadRoll", "LeftEyeYaw", "LeftEyePitch",
                           "LeftEyeRoll", "RightEyeYaw", "RightEyePitch", "RightEyeRoll"}) {
    out << ',' << name;
  }
  out << '\n';
  for (std::size_t s = 0; s < rows.size(); ++s) {
    out << liveLinkTimecode(take_start_ms + times_ms[s], options.fps) << ",61";
    for (double v : rows[s]) out << ',' << formatFixed(v, 6);
    out << '\n';
  }
  writeText(path, out.str());
  return {rows.size(), 63};
}

}  // namespace ilme::exporter
