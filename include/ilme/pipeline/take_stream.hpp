// Long takes with flat memory (issue 16): the steps of `ilme process` after tracking, run on a
// stream of tracked frames in chunks, so a one-hour take costs what a one-minute take does.
//
//   tracked frames --GapFillStream--> filled tracks --AnimateStream (chunks)--> AnimatedChunk
//   AnimatedChunk --TracksCsvStream--> tracks.csv      --AnimationFileStream--> NAME.ilmeanim
//
// Each stage gives what its whole-clip counterpart gives (markers::fillGaps,
// pipeline::animateTracks, writeTracksCsv, buildTakes + writeAnimationFile): gap filling, the
// normalization, the rig and both files exactly; the smoothing to rounding, since each chunk is
// smoothed with a margin of frames on each side long enough for the filter to forget its start
// (tests/pipeline/take_stream_test.cpp holds them to it).
#pragma once

#include <cstdint>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ilme/animation/animation_file.hpp"
#include "ilme/markers/calibration.hpp"
#include "ilme/markers/gap_fill.hpp"
#include "ilme/model/atomic_file.hpp"
#include "ilme/model/clip.hpp"
#include "ilme/pipeline/cut_list.hpp"
#include "ilme/pipeline/project.hpp"
#include "ilme/rig/mapping.hpp"
#include "ilme/rig/rig_profile.hpp"

namespace ilme::pipeline {

using FrameSink = std::function<void(Frame&&)>;

// markers::fillGaps on a stream of tracks frames (channels M.x, M.y, M.area): frames come out in
// order with the values and states fillGaps gives on the whole clip, and the same summary. Only
// the frames of a lost span still open are held (a marker lost for a minute holds a minute;
// GapFillOptions::max_gap_ms bounds it).
class GapFillStream {
 public:
  GapFillStream(const ChannelLayout& tracks_layout, markers::GapFillOptions options,
                FrameSink sink);
  void push(Frame frame);
  // Closes the spans still open (a span at the end holds the last real value) and hands on the
  // rest.
  void finish();
  const markers::GapFillSummary& summary() const { return summary_; }
  std::size_t peakHeld() const { return peak_held_; }  // most frames held at once

 private:
  struct Span {
    bool open = false;
    std::int64_t start = 0;  // first lost frame
    std::int64_t start_ms = 0;
    bool has_before = false;
    std::int64_t before_ms = 0;
    double before[3] = {0, 0, 0};
  };
  void close(std::size_t marker, bool has_after, const Frame* after);
  void release();

  markers::GapFillOptions options_;
  FrameSink sink_;
  markers::GapFillSummary summary_;
  std::vector<Span> spans_;
  std::deque<Frame> held_;
  std::int64_t held_start_ = 0;  // index of held_.front()
  std::int64_t next_ = 0;        // index of the next frame
  std::optional<Frame> previous_;
  std::size_t peak_held_ = 0;
};

// One chunk of a take's frames through the steps of animateTracks: `tracks` (gap filled, pixels),
// `face` (smoothed and normalized) and `bones` (the rig's output) hold the same frames.
struct AnimatedChunk {
  const Clip& tracks;
  const Clip& face;
  const Clip& bones;
};

// animateTracks in chunks: each chunk of `chunk_frames` is smoothed together with margin frames
// on both sides (the moving average's window, or as many frames as the one-euro filter needs to
// forget its start to 1e-12 of a step, whichever is longer), then normalized and mapped onto the
// rig, and handed to the sink. Holds at most chunk + 2 x margin frames.
class AnimateStream {
 public:
  using ChunkSink = std::function<void(const AnimatedChunk&)>;
  // `frame_interval_ms` is the video's frame interval (it sets the one-euro margin); `head` may be
  // null (animateTracks's head).
  AnimateStream(const ChannelLayout& tracks_layout, const markers::Calibration& calibration,
                const MarkerFilterSettings& smoothing, const rig::RigProfile& rig, const Clip* head,
                double frame_interval_ms, ChunkSink sink, std::size_t chunk_frames = 1200);
  void push(Frame frame);
  void finish();
  const rig::RigMappingSummary& rigSummary() const { return rig_summary_; }
  const std::string& smoothing() const { return smoothing_name_; }
  std::size_t marginFrames() const { return margin_; }

 private:
  void run(std::size_t emit_count);

  ChannelLayout layout_;
  MarkerFilterSettings smoothing_;
  const rig::RigProfile& rig_;
  const Clip* head_;
  ChunkSink sink_;
  std::size_t chunk_;
  std::size_t margin_ = 0;
  std::shared_ptr<const IFilter> filter_;
  std::shared_ptr<const IFilter> normalize_;
  std::string smoothing_name_ = "none";
  std::deque<Frame> held_;
  std::size_t context_ = 0;  // frames at the front of held_ already handed on (left margin)
  rig::RigMappingSummary rig_summary_;
  bool any_chunk_ = false;
};

// writeTracksCsv on a stream: the rows of each frame as it comes (the file is atomic: it appears
// at commit()). Every frame must carry confidence or none (as the tracker's output does).
class TracksCsvStream {
 public:
  TracksCsvStream(const ChannelLayout& tracks_layout, const std::filesystem::path& path);
  void add(const Clip& tracks);
  void commit();

 private:
  std::vector<std::string> markers_;
  std::unique_ptr<AtomicFile> file_;
  std::int64_t frame_ = 0;
  std::optional<bool> with_confidence_;
};

// buildTakes + writeAnimationFile on a stream of bone frames: the same file, byte for byte, and
// the same summary. Each take's samples go to a spill file beside the output as they come; the
// file is assembled and written atomically by finish(). Morph weights (format version 2): a
// MorphBuilder (e.g. addArkitWeights) is handed each chunk's samples of each take as an Animation
// of one take (times from the take's start) and fills its morphs and morph_weights, as it would on
// the whole animation; it must look at one sample at a time and name the same morphs every time.
class AnimationFileStream {
 public:
  // `where` names the recording in messages (buildTakes's). Throws InputError for no takes,
  // duplicate or empty names, a head clip without the angle channels.
  using MorphBuilder = std::function<void(runtime::Animation& fragment)>;
  AnimationFileStream(const std::vector<Take>& takes, const Clip* head, std::string where,
                      std::filesystem::path path, MorphBuilder morphs = {});
  ~AnimationFileStream();
  AnimationFileStream(const AnimationFileStream&) = delete;
  AnimationFileStream& operator=(const AnimationFileStream&) = delete;

  // Bone frames in time order (chunks of any size).
  void add(const Clip& bones);
  // Throws InputError for a take that holds no frame ("widen it", as buildTakes) or data the
  // format refuses; writes the file.
  void finish();
  const animation::BuildSummary& summary() const { return summary_; }
  std::int64_t samples(std::size_t take) const { return takes_[take].samples; }

 private:
  struct TakeSpill {
    Take take;
    std::filesystem::path spill;
    std::fstream stream;
    std::int64_t samples = 0;
    std::vector<glm::quat> last_rotation;  // per bone: the previous sample (hemisphere, holds)
    std::vector<glm::vec3> last_translation;
    std::optional<glm::quat> last_head;
    std::vector<char> pending;  // this chunk's records, before their morph weights
    runtime::Take fragment;     // this chunk's samples, for the morph builder
  };
  void addFrame(TakeSpill& take, const Frame& frame);
  void writePending(TakeSpill& take);
  std::size_t recordFloats() const;

  std::string where_;
  std::filesystem::path path_;
  const Clip* head_;
  MorphBuilder morph_builder_;
  std::vector<std::string> morphs_;
  bool morphs_known_ = false;
  std::size_t yaw_ = 0, pitch_ = 0, roll_ = 0;
  std::vector<runtime::BoneInfo> bones_;
  struct Channels {
    std::size_t rotation = 0, translation = 0;
  };
  std::vector<Channels> channels_;
  std::vector<TakeSpill> takes_;
  animation::BuildSummary summary_;
  std::vector<char> record_;
};

}  // namespace ilme::pipeline
