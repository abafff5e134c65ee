#include "ilme/preview/take_render.hpp"

#include <cmath>
#include <optional>

#include "ilme/export/take_tracks.hpp"
#include "ilme/media/audio_track.hpp"
#include "ilme/media/video_writer.hpp"
#include "ilme/model/assets.hpp"
#include "ilme/preview/character_take.hpp"
#include "ilme/rig/bindings.hpp"
#include "ilme/runtime/animation.hpp"

namespace ilme::preview {

Status TakeRenderOptions::validate() const {
  if (Status s = view.validate(); !s) return s;
  if (view.width_px % 2 != 0 || view.height_px % 2 != 0) {
    return Status::invalid("size is " + std::to_string(view.width_px) + "x" +
                           std::to_string(view.height_px) + ", both must be even for H.264");
  }
  if (!model.empty() && !character.empty()) {
    return Status::invalid("give a model or a character, not both");
  }
  if (!rig.empty() && character.empty()) {
    return Status::invalid("a rig profile is for a character; give the character too");
  }
  if (!(fps >= 0.0 && fps <= 240.0)) {
    return Status::invalid("fps is " + std::to_string(fps) + ", must be 0 (the take's) to 240");
  }
  return Status::ok();
}

std::string TakeRenderSummary::brief() const {
  std::string out =
      std::to_string(frames) + " frames, " + std::to_string(duration_ms) + " ms" +
      (audio_samples > 0 ? ", " + std::to_string(audio_samples) + " audio samples" : ", no audio");
  if (bone_targets + morph_targets > 0) {
    out += "; on the character " + std::to_string(bone_targets) + " bones and " +
           std::to_string(morph_targets) + " morph targets";
  }
  for (const std::string& n : notes) out += "\n  note: " + n;
  return out;
}

namespace {

// The runtime's pose as the renderer's bone slots (the head sensors on the head bone when folded).
void setBonePoses(const runtime::Animation& animation, const runtime::Pose& pose, bool fold_head,
                  int head_slot, std::vector<character::BonePose>& bone_poses) {
  for (std::size_t b = 0; b < animation.bones.size(); ++b) {
    bone_poses[b].rotation = glm::dquat(pose.bones[b].rotation);
    bone_poses[b].translation_m = glm::dvec3(pose.bones[b].translation);
  }
  if (fold_head) {
    bone_poses[static_cast<std::size_t>(head_slot)].rotation =
        bone_poses[static_cast<std::size_t>(head_slot)].rotation * glm::dquat(pose.head);
  }
}

}  // namespace

TakeRenderSummary renderTake(const std::filesystem::path& animation_path,
                             const std::string& take_name, const std::filesystem::path& output,
                             const TakeRenderOptions& options, const Progress& progress) {
  throwIfInvalid(options.validate(), "render options");
  runtime::Animation animation;
  const runtime::Result loaded = runtime::loadAnimation(animation_path.string(), animation);
  if (!loaded) throw InputError(loaded.message);
  const runtime::Take* take = animation.findTake(take_name);
  if (take == nullptr) {
    std::string names;
    for (const runtime::Take& t : animation.takes) names += (names.empty() ? "" : ", ") + t.name;
    throw InputError(animation_path.string() + ": no take '" + take_name + "'; the file has " +
                     (names.empty() ? "no takes" : names));
  }
  // On a character: the take evaluated once into its channels, the renderer framed on its head.
  std::optional<character::LoadedCharacter> on_character;
  exporter::CharacterTake character_take;
  std::unique_ptr<HeadRenderer> renderer;
  TakeRenderSummary summary;
  if (!options.character.empty()) {
    on_character = loadCharacterOrDefault(options.character);
    const std::filesystem::path rig_path =
        options.rig.empty() ? assetPath("rigs/default.json") : options.rig;
    const rig::RigProfile rig = rig::readRigProfile(rig_path);
    const std::vector<rig::CharacterTarget> targets =
        rig::bindCharacter(rig, on_character->boneNames(), on_character->morphNames(),
                           on_character->humanoid, rig_path.string(), options.character.string());
    character_take = exporter::evaluateTake(*on_character, targets, rig,
                                            exporter::tracksFromAnimation(animation, *take));
    summary.bone_targets = character_take.bones.size();
    summary.morph_targets = character_take.morphs.size();
    summary.notes = on_character->notes;
    renderer = std::make_unique<HeadRenderer>(options.view, on_character->character,
                                              headBoneOf(*on_character));
    renderer->bindBones(on_character->boneNames());
    renderer->frame();
    for (const std::string& note : renderer->notes()) summary.notes.push_back(note);
  } else {
    renderer = options.model.empty() ? std::make_unique<HeadRenderer>(options.view)
                                     : std::make_unique<HeadRenderer>(options.view, options.model);
  }
  std::vector<std::string> bones;
  for (const runtime::BoneInfo& b : animation.bones) bones.push_back(b.name);
  // The head sensors' rotation goes on the head bone when no neck or head channel carries it.
  bool fold_head = take->hasHeadRotation();
  for (const runtime::BoneInfo& b : animation.bones) {
    if ((b.name == "neck" || b.name == "head") && (b.channels & runtime::kRotation)) {
      fold_head = false;
    }
  }
  int head_slot = -1;
  for (std::size_t i = 0; i < bones.size(); ++i) {
    if (bones[i] == "head") head_slot = static_cast<int>(i);
  }
  if (fold_head && head_slot < 0) {
    head_slot = static_cast<int>(bones.size());
    bones.push_back("head");
  }
  if (!on_character) renderer->bindBones(bones);

  const std::int64_t duration_ms = take->durationMs();
  double fps = options.fps;
  if (fps <= 0.0) {
    fps = take->sampleCount() > 1
              ? 1000.0 * static_cast<double>(take->sampleCount() - 1) / duration_ms
              : 25.0;
  }
  const auto frames = static_cast<std::int64_t>(std::floor(duration_ms * fps / 1000.0 + 1e-6)) + 1;

  media::AudioTrack audio;
  if (!options.audio.empty()) {
    media::AudioDecodeOptions decode;
    decode.sample_rate_hz = 48000;
    decode.mono = true;
    const std::string ext = options.audio.extension().string();
    audio = ext == ".wav" || ext == ".WAV" ? media::AudioTrack::readWav(options.audio)
                                           : media::AudioTrack::decode(options.audio, decode);
    const std::int64_t end_ms =
        take->start_ms + static_cast<std::int64_t>(std::llround(frames * 1000.0 / fps));
    audio = audio.cut(take->start_ms, end_ms);
  }

  media::VideoWriterOptions writer_options;
  writer_options.width = options.view.width_px;
  writer_options.height = options.view.height_px;
  writer_options.fps = fps;
  if (!audio.samples.empty()) {
    writer_options.audio_channels = audio.channels;
    writer_options.audio_rate_hz = audio.sample_rate_hz;
  }
  media::VideoWriter writer(output, writer_options);

  runtime::Pose pose = runtime::makePose(animation);
  runtime::SampleCursor cursor;
  std::vector<character::BonePose> bone_poses(bones.size());
  std::vector<std::uint8_t> bgr;
  std::size_t audio_written = 0;
  const std::size_t audio_frames =
      audio.channels > 0 ? audio.samples.size() / static_cast<std::size_t>(audio.channels) : 0;
  for (std::int64_t f = 0; f < frames; ++f) {
    progress.checkCancelled();
    const double t_ms = static_cast<double>(f) * 1000.0 / fps;
    if (on_character) {
      const CharacterFrame at =
          characterFrameAt(on_character->character.skeleton, character_take, t_ms);
      renderer->setPose(at.bones);
      renderer->setMorphWeights(at.weights);
    } else {
      runtime::sample(*take, t_ms, pose, &cursor);
      setBonePoses(animation, pose, fold_head, head_slot, bone_poses);
      renderer->setPose(bone_poses);
    }
    const RgbImage image = renderer->render();
    bgr.resize(image.rgb.size());
    for (std::size_t i = 0; i + 2 < image.rgb.size(); i += 3) {
      bgr[i] = image.rgb[i + 2];
      bgr[i + 1] = image.rgb[i + 1];
      bgr[i + 2] = image.rgb[i];
    }
    const auto time_ms = static_cast<std::int64_t>(std::llround(t_ms));
    writer.writeBgr(bgr.data(), time_ms);
    // Audio up to the next frame's time, so the muxer interleaves as it goes.
    if (audio_frames > 0) {
      const auto until = std::min<std::size_t>(
          audio_frames,
          static_cast<std::size_t>(std::llround((f + 1) * audio.sample_rate_hz / fps)));
      if (until > audio_written) {
        writer.writeAudio(audio.samples.data() + audio_written * audio.channels,
                          until - audio_written);
        audio_written = until;
      }
    }
    progress.report(f + 1, frames, "render");
  }
  if (audio_written < audio_frames) {
    writer.writeAudio(audio.samples.data() + audio_written * audio.channels,
                      audio_frames - audio_written);
    audio_written = audio_frames;
  }
  const media::VideoWriteSummary written = writer.finish();
  summary.frames = written.frames;
  summary.duration_ms = written.duration_ms;
  summary.audio_samples = static_cast<std::int64_t>(audio_written);
  return summary;
}

}  // namespace ilme::preview
