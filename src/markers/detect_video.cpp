#include "ilme/markers/detect_video.hpp"

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "ilme/markers/detections_csv.hpp"
#include "ilme/media/video_source.hpp"

namespace ilme::markers {

namespace fs = std::filesystem;

Status DetectVideoOptions::validate() const {
  if (Status s = detector.validate(); !s) return s;
  if (threads < 0 || threads > 256) {
    return Status::invalid("threads = " + std::to_string(threads) +
                           ": must be 0 (all cores) to 256");
  }
  if (decoder_threads < 0 || decoder_threads > 64) {
    return Status::invalid("decoder_threads = " + std::to_string(decoder_threads) +
                           ": must be 0 (FFmpeg's choice) to 64");
  }
  if (queue_frames < 0 || queue_frames > 4096) {
    return Status::invalid("queue_frames = " + std::to_string(queue_frames) +
                           ": must be 0 (automatic) to 4096");
  }
  return Status::ok();
}

std::string DetectVideoSummary::brief() const {
  char text[256];
  std::snprintf(
      text, sizeof(text),
      "%lld frames, %.1f candidates per frame, %lld decode errors, %.0f fps (%d thread%s)",
      static_cast<long long>(frames), candidatesPerFrame(), static_cast<long long>(decode_errors),
      fps(), threads, threads == 1 ? "" : "s");
  std::string out = text;
  if (truncated) out += ", file cut short";
  return out;
}

namespace {

struct Pipeline {
  std::mutex mutex;
  std::condition_variable work_ready;    // workers: a frame to detect, or the end
  std::condition_variable space_ready;   // decoder: room for another frame
  std::condition_variable result_ready;  // delivery: the next result, or the end
  std::deque<std::pair<std::int64_t, media::VideoFrame>> work;
  std::vector<media::VideoFrame> spare;  // detected frames whose buffers the decoder reuses
  std::map<std::int64_t, FrameCandidates> results;
  std::int64_t decoded = 0;    // frames handed to workers
  std::int64_t delivered = 0;  // frames given to the callback
  bool decode_done = false;
  bool stop = false;
  std::exception_ptr error;

  void fail(std::exception_ptr e) {
    std::lock_guard lock(mutex);
    if (!error) error = e;
    stop = true;
    work_ready.notify_all();
    space_ready.notify_all();
    result_ready.notify_all();
  }
};

// Stops and joins the threads however the delivery loop ends.
struct ThreadGuard {
  Pipeline& pipeline;
  std::vector<std::thread> threads;
  ~ThreadGuard() {
    {
      std::lock_guard lock(pipeline.mutex);
      pipeline.stop = true;
    }
    pipeline.work_ready.notify_all();
    pipeline.space_ready.notify_all();
    pipeline.result_ready.notify_all();
    for (std::thread& t : threads) {
      if (t.joinable()) t.join();
    }
  }
};

}  // namespace

DetectVideoSummary detectVideo(const fs::path& video, const DetectVideoOptions& options,
                               const std::function<void(FrameCandidates&&)>& on_frame,
                               const Progress& progress) {
  throwIfInvalid(options.validate(), "detect options");
  const auto start = std::chrono::steady_clock::now();
  media::VideoSourceOptions source_options;
  source_options.decoder_threads = options.decoder_threads;
  media::VideoSource source(video, source_options);  // throws InputError for a bad file
  const std::int64_t total = source.info().frame_count_estimate;

  DetectVideoSummary summary;
  summary.threads = options.threads > 0
                        ? options.threads
                        : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const std::int64_t in_flight =
      options.queue_frames > 0 ? options.queue_frames : 2 * summary.threads + 4;

  Pipeline pipeline;
  ThreadGuard guard{pipeline, {}};
  guard.threads.emplace_back([&] {
    try {
      for (;;) {
        media::VideoFrame frame;
        {
          std::unique_lock lock(pipeline.mutex);
          pipeline.space_ready.wait(lock, [&] {
            return pipeline.stop || pipeline.decoded - pipeline.delivered < in_flight;
          });
          if (pipeline.stop) return;
          if (!pipeline.spare.empty()) {
            frame = std::move(pipeline.spare.back());
            pipeline.spare.pop_back();
          }
        }
        const bool got = source.next(frame);
        std::lock_guard lock(pipeline.mutex);
        if (!got) {
          pipeline.decode_done = true;
          pipeline.work_ready.notify_all();
          pipeline.result_ready.notify_all();
          return;
        }
        pipeline.work.emplace_back(pipeline.decoded++, std::move(frame));
        pipeline.work_ready.notify_one();
      }
    } catch (...) {
      pipeline.fail(std::current_exception());
    }
  });
  for (int w = 0; w < summary.threads; ++w) {
    guard.threads.emplace_back([&] {
      try {
        MarkerDetector detector(options.detector);
        for (;;) {
          std::pair<std::int64_t, media::VideoFrame> item;
          {
            std::unique_lock lock(pipeline.mutex);
            pipeline.work_ready.wait(lock, [&] {
              return pipeline.stop || !pipeline.work.empty() || pipeline.decode_done;
            });
            if (pipeline.stop || pipeline.work.empty()) return;
            item = std::move(pipeline.work.front());
            pipeline.work.pop_front();
          }
          FrameCandidates result;
          result.frame = item.second.index;
          result.time_ms = item.second.time_ms;
          result.candidates = detector.detect(item.second);
          std::lock_guard lock(pipeline.mutex);
          pipeline.spare.push_back(std::move(item.second));  // its buffers serve a later frame
          pipeline.results.emplace(item.first, std::move(result));
          pipeline.result_ready.notify_one();  // only the delivering thread waits here
        }
      } catch (...) {
        pipeline.fail(std::current_exception());
      }
    });
  }

  // Deliver in frame order on this thread.
  for (;;) {
    FrameCandidates next;
    {
      std::unique_lock lock(pipeline.mutex);
      pipeline.result_ready.wait(lock, [&] {
        return pipeline.error || pipeline.results.count(pipeline.delivered) > 0 ||
               (pipeline.decode_done && pipeline.delivered == pipeline.decoded);
      });
      if (pipeline.error) std::rethrow_exception(pipeline.error);
      const auto it = pipeline.results.find(pipeline.delivered);
      if (it == pipeline.results.end()) break;  // everything delivered
      next = std::move(it->second);
      pipeline.results.erase(it);
    }
    progress.checkCancelled();
    if (summary.frames == 0) summary.first_time_ms = next.time_ms;
    summary.last_time_ms = next.time_ms;
    ++summary.frames;
    summary.candidates += static_cast<std::int64_t>(next.candidates.size());
    if (next.candidates.empty()) ++summary.frames_without_candidates;
    on_frame(std::move(next));
    progress.report(summary.frames, total, "detect");
    {
      std::lock_guard lock(pipeline.mutex);
      ++pipeline.delivered;
    }
    pipeline.space_ready.notify_one();
  }
  for (std::thread& t : guard.threads) t.join();

  const media::DecodeSummary& decoded = source.summary();
  summary.decode_errors = decoded.decodeErrors();
  summary.truncated = decoded.truncated;
  if (decoded.truncated && !options.allow_truncated) {
    throw InputError(video.string() + ": the file ends early, after " +
                     std::to_string(summary.frames) + " frames (" +
                     std::to_string(summary.last_time_ms) + " ms; " + decoded.read_error +
                     "); it was probably cut short while copying. Copy it again, or pass "
                     "--allow-truncated to keep the frames before the cut");
  }
  if (summary.frames == 0) {
    throw InputError(video.string() + ": no frame could be decoded (" +
                     std::to_string(summary.decode_errors) +
                     " decode errors); the video stream is damaged");
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

DetectVideoSummary detectVideoToCsv(const fs::path& video, const fs::path& csv,
                                    const DetectVideoOptions& options, const Progress& progress) {
  DetectionsCsvWriter writer(csv);
  const DetectVideoSummary summary = detectVideo(
      video, options, [&](FrameCandidates&& frame) { writer.write(frame); }, progress);
  writer.commit();
  return summary;
}

}  // namespace ilme::markers
