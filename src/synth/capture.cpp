#include "ilme/synth/capture.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <opencv2/core.hpp>
#include <sstream>

#include "ilme/media/video_writer.hpp"
#include "ilme/model/assets.hpp"
#include "ilme/model/atomic_file.hpp"
#include "ilme/model/clip_csv.hpp"
#include "ilme/model/csv.hpp"
#include "ilme/model/rotation.hpp"
#include "ilme/sensors/head_csv.hpp"
#include "ilme/sensors/readers.hpp"
#include "ilme/synth/speech_audio.hpp"
#include "random.hpp"

namespace ilme::synth {

namespace {

constexpr int kAudioRateHz = 48000;
constexpr double kSensorRateHz = 100.0;

std::string jsonString(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string fixed(double value, int decimals) { return formatFixed(value, decimals); }

// The frame whose time is nearest t.
std::size_t nearestFrame(const std::vector<std::int64_t>& times, double t_s) {
  const auto t_ms = static_cast<std::int64_t>(std::lround(t_s * 1000.0));
  auto it = std::lower_bound(times.begin(), times.end(), t_ms);
  if (it == times.end()) return times.size() - 1;
  if (it != times.begin() && (t_ms - *(it - 1)) <= (*it - t_ms)) --it;
  return static_cast<std::size_t>(it - times.begin());
}

// Head truth per video frame: slerp of the per-sample quaternions, Euler angles from the result.
Clip headAtFrames(const Clip& head, const std::vector<std::int64_t>& times) {
  Clip out(head.channels());
  const std::size_t qw = head.channels().index("qw");
  for (std::int64_t t : times) {
    Frame frame(t, head.channelCount());
    const auto before = head.indexAtOrBefore(t);
    std::size_t i0 = before ? *before : 0;
    std::size_t i1 = std::min(i0 + 1, head.size() - 1);
    const Frame& a = head[i0];
    const Frame& b = head[i1];
    double f = 0.0;
    if (before && i1 != i0 && b.time_ms > a.time_ms) {
      f = std::clamp(
          static_cast<double>(t - a.time_ms) / static_cast<double>(b.time_ms - a.time_ms), 0.0,
          1.0);
    }
    const glm::dquat qa(a.values[qw], a.values[qw + 1], a.values[qw + 2], a.values[qw + 3]);
    const glm::dquat qb(b.values[qw], b.values[qw + 1], b.values[qw + 2], b.values[qw + 3]);
    const glm::dquat q = slerpShortest(qa, qb, f);
    const EulerDeg e = eulerFromQuat(q);
    const char* names[7] = {"yaw_deg", "pitch_deg", "roll_deg", "qw", "qx", "qy", "qz"};
    const double values[7] = {e.yaw_deg, e.pitch_deg, e.roll_deg, q.w, q.x, q.y, q.z};
    for (std::size_t c = 0; c < 7; ++c) frame.set(head.channels().index(names[c]), values[c]);
    out.append(std::move(frame));
  }
  return out;
}

}  // namespace

Status CaptureOptions::validate() const {
  if (!(duration_s >= 0.5 && duration_s <= 4.0 * 3600.0)) {
    return Status::invalid("duration " + fixed(duration_s, 3) + " s must be 0.5 s .. 4 h");
  }
  if (width < 64 || height < 64 || width % 2 != 0 || height % 2 != 0 || width > 7680 ||
      height > 7680) {
    return Status::invalid("size " + std::to_string(width) + "x" + std::to_string(height) +
                           " must be even, 64..7680 on each side");
  }
  if (!(fps >= 5.0 && fps <= 120.0)) {
    return Status::invalid("fps " + fixed(fps, 3) + " must be 5..120");
  }
  if (rotation_deg != 0 && rotation_deg != 90 && rotation_deg != 180 && rotation_deg != 270) {
    return Status::invalid("rotation " + std::to_string(rotation_deg) +
                           " must be 0, 90, 180 or 270 degrees");
  }
  if (crf < 0 || crf > 51) return Status::invalid("crf must be 0..51");
  if (b_frames < 0 || b_frames > 4) return Status::invalid("b_frames must be 0..4");
  if (sensor_lead_ms < 0 || sensor_lead_ms > 10000) {
    return Status::invalid("sensor lead must be 0..10000 ms");
  }
  FaceRenderOptions face_check = face;
  face_check.width = width;
  face_check.height = height;
  if (Status s = face_check.validate(); !s) return s;
  return Status::ok();
}

void applyHazardPreset(CaptureOptions& options, Hazards hazards) {
  options.face.hazards = hazards;
  if (hazards == Hazards::none) return;
  const bool hard = hazards == Hazards::hard;
  options.face.wobble_px = hard ? 8.0 : 4.0;
  options.face.wobble_deg = hard ? 4.0 : 2.5;
  options.face.noise_luma = hard ? 5.0 : 3.0;
  options.face.exposure_ms = hard ? 16.0 : 12.0;
  options.face.face_luma = hard ? 95.0 : 80.0;
  options.face.lighting_gradient = hard ? 0.6 : 0.4;
  options.crf = hard ? 26 : 23;
}

std::optional<Hazards> hazardsFromString(const std::string& word) {
  if (word == "none") return Hazards::none;
  if (word == "normal") return Hazards::normal;
  if (word == "hard") return Hazards::hard;
  return std::nullopt;
}

std::vector<std::int64_t> captureFrameTimes(const CaptureOptions& options) {
  std::vector<std::int64_t> times;
  const auto end_ms = static_cast<std::int64_t>(std::llround(options.duration_s * 1000.0));
  const double interval_ms = 1000.0 / options.fps;
  if (!options.vfr) {
    for (std::int64_t i = 0;; ++i) {
      const auto t = static_cast<std::int64_t>(std::llround(i * interval_ms));
      if (t >= end_ms) break;
      times.push_back(t);
    }
    return times;
  }
  Random random = Random(options.seed).fork(21);
  double t = 0.0;
  while (true) {
    auto t_ms = static_cast<std::int64_t>(std::llround(t));
    if (!times.empty() && t_ms <= times.back()) t_ms = times.back() + 1;
    if (t_ms >= end_ms) break;
    times.push_back(t_ms);
    double step = interval_ms * random.uniform(0.8, 1.2);
    if (random.chance(0.03)) step += interval_ms;  // a dropped frame
    t += step;
  }
  return times;
}

markers::MarkerLayout captureLayout(const CaptureOptions& options) {
  if (options.layout_file.empty()) return markers::defaultMarkerLayout();
  return markers::loadMarkerLayout(options.layout_file);
}

std::string CaptureSummary::brief() const {
  std::ostringstream out;
  out << frames << " frames " << displayed_width << "x" << displayed_height << " ("
      << formatFixed(static_cast<double>(duration_ms) / 1000.0, 2) << " s), layout " << layout_name
      << ", " << hidden_observations << " hidden marker-frames";
  if (sensor_samples > 0) out << ", " << sensor_samples << " sensor samples";
  out << ", rendered in " << formatFixed(seconds, 1) << " s";
  return out.str();
}

CaptureSummary generateCapture(const CaptureOptions& options, const std::filesystem::path& folder,
                               const Progress& progress) {
  const auto started = std::chrono::steady_clock::now();
  throwIfInvalid(options.validate(), "synthetic capture");
  const markers::MarkerLayout layout = captureLayout(options);
  throwIfInvalid(layout.validate(), "marker layout '" + layout.name + "'");
  ensureDirectory(folder);
  ensureDirectory(folder / "truth");

  const CaptureScript script(options.seed, options.duration_s);
  const std::vector<std::int64_t> times = captureFrameTimes(options);
  const bool sideways = options.rotation_deg == 90 || options.rotation_deg == 270;
  const int shown_w = sideways ? options.height : options.width;
  const int shown_h = sideways ? options.width : options.height;

  FaceRenderOptions face = options.face;
  face.width = shown_w;
  face.height = shown_h;
  face.seed = options.seed;
  FaceRenderer renderer(face, layout, script);

  media::VideoWriterOptions video;
  video.width = options.width;
  video.height = options.height;
  video.fps = options.fps;
  video.rotation_deg = options.rotation_deg;
  video.crf = options.crf;
  video.preset = options.preset;
  video.b_frames = options.b_frames;
  video.gop_frames = std::max(1, static_cast<int>(std::lround(options.fps)));
  video.audio_channels = options.audio ? 1 : 0;
  video.audio_rate_hz = kAudioRateHz;
  media::VideoWriter writer(folder / "capture.mp4", video);

  std::vector<float> pcm;
  if (options.audio) {
    SpeechAudioOptions audio;
    audio.rate_hz = kAudioRateHz;
    audio.seed = options.seed;
    pcm = synthesizeSpeechAudio(script, audio);
  }
  std::size_t audio_written = 0;

  // Chroma in the coded orientation (static).
  cv::Mat u_shown(shown_h / 2, shown_w / 2, CV_8UC1,
                  const_cast<std::uint8_t*>(renderer.chromaU().data()));
  cv::Mat v_shown(shown_h / 2, shown_w / 2, CV_8UC1,
                  const_cast<std::uint8_t*>(renderer.chromaV().data()));
  cv::Mat u_coded, v_coded;
  auto toCoded = [&](const cv::Mat& shown, cv::Mat& coded) {
    switch (options.rotation_deg) {
      case 90:
        cv::rotate(shown, coded, cv::ROTATE_90_COUNTERCLOCKWISE);
        break;
      case 180:
        cv::rotate(shown, coded, cv::ROTATE_180);
        break;
      case 270:
        cv::rotate(shown, coded, cv::ROTATE_90_CLOCKWISE);
        break;
      default:
        coded = shown;
        break;
    }
  };
  toCoded(u_shown, u_coded);
  toCoded(v_shown, v_coded);
  u_coded = u_coded.clone();
  v_coded = v_coded.clone();

  Clip tracks(tracksLayout(layout.ids()));
  tracks.reserve(times.size());
  CaptureSummary summary;
  // Rendering runs one frame ahead on a second thread while the encoder works on the current
  // one (each frame depends only on its time and index, so the output does not change).
  struct Rendered {
    cv::Mat coded;
    std::vector<MarkerTruth> truth;
  };
  cv::Mat shown(shown_h, shown_w, CV_8UC1);
  auto renderFrame = [&](std::size_t f) {
    Rendered out;
    renderer.render(static_cast<double>(times[f]) / 1000.0, static_cast<std::int64_t>(f),
                    shown.ptr<std::uint8_t>(), out.truth);
    toCoded(shown, out.coded);
    if (out.coded.data == shown.data || !out.coded.isContinuous()) out.coded = out.coded.clone();
    return out;
  };
  std::future<Rendered> ahead = std::async(std::launch::async, renderFrame, std::size_t{0});
  struct JoinOnExit {  // never leave the render thread running past an exception
    std::future<Rendered>& future;
    ~JoinOnExit() {
      if (future.valid()) future.wait();
    }
  } join_on_exit{ahead};
  for (std::size_t f = 0; f < times.size(); ++f) {
    Rendered current = ahead.get();
    progress.checkCancelled();
    if (f + 1 < times.size()) ahead = std::async(std::launch::async, renderFrame, f + 1);
    const std::int64_t t_ms = times[f];
    const cv::Mat& coded = current.coded;
    const std::vector<MarkerTruth>& truth = current.truth;

    media::ImageView view;
    view.format = media::PixelFormat::yuv420p;
    view.width = options.width;
    view.height = options.height;
    view.planes[0] = coded.ptr<std::uint8_t>();
    view.strides[0] = options.width;
    view.planes[1] = u_coded.ptr<std::uint8_t>();
    view.strides[1] = options.width / 2;
    view.planes[2] = v_coded.ptr<std::uint8_t>();
    view.strides[2] = options.width / 2;
    writer.writeFrame(view, t_ms);

    // Audio up to the end of this frame.
    if (options.audio) {
      const std::int64_t next_ms =
          f + 1 < times.size() ? times[f + 1]
                               : static_cast<std::int64_t>(std::llround(options.duration_s * 1000));
      const auto until =
          std::min(pcm.size(), static_cast<std::size_t>(next_ms) * kAudioRateHz / 1000);
      if (until > audio_written) {
        writer.writeAudio(pcm.data() + audio_written, until - audio_written);
        audio_written = until;
      }
    }

    Frame frame(t_ms, tracks.channelCount());
    for (std::size_t m = 0; m < truth.size(); ++m) {
      const ValueState state = truth[m].hidden ? ValueState::hidden : ValueState::observed;
      frame.set(3 * m, truth[m].x, state);
      frame.set(3 * m + 1, truth[m].y, state);
      frame.set(3 * m + 2, truth[m].area_px2, state);
      if (truth[m].hidden) ++summary.hidden_observations;
    }
    tracks.append(std::move(frame));
    progress.report(static_cast<std::int64_t>(f + 1), static_cast<std::int64_t>(times.size()),
                    "synth");
  }
  if (options.audio && audio_written < pcm.size()) {
    writer.writeAudio(pcm.data() + audio_written, pcm.size() - audio_written);
  }
  progress.checkCancelled();

  // Sensors and head truth.
  SensorLog log;
  if (options.sensors) {
    SensorLogOptions sensor_options;
    sensor_options.seed = options.seed;
    sensor_options.duration_s = options.duration_s;
    sensor_options.rate_hz = kSensorRateHz;
    sensor_options.sensor_lead_ms = options.sensor_lead_ms;
    sensor_options.tap_times_s = script.tapTimes();
    sensor_options.motion = options.head_motion;
    log = simulateSensorLog(sensor_options);
    summary.sensor_samples = static_cast<std::int64_t>(log.samples.size());
  }

  const media::VideoWriteSummary video_summary = writer.finish();
  writeTracksCsv(tracks, folder / "truth" / "markers.csv");
  if (options.sensors) {
    sensors::ImuRecording recording;
    recording.samples = log.samples;
    recording.format = "generic-csv";
    writeGenericCsv(recording, folder / "sensors.csv");
    sensors::writeHeadCsv(log.head_truth, folder / "truth" / "head.csv");
    sensors::writeHeadCsv(headAtFrames(log.head_truth, times),
                          folder / "truth" / "head_frames.csv");
  }

  // capture.json: what a test or the demo needs to know about this capture.
  std::ostringstream json;
  json << "{\n  \"format\": \"ilme-synth-capture\",\n  \"version\": 1,\n";
  json << "  \"seed\": " << options.seed << ",\n";
  json << "  \"duration_s\": " << formatNumber(options.duration_s) << ",\n";
  json << "  \"frames\": " << times.size() << ",\n";
  json << "  \"fps\": " << formatNumber(options.fps) << ",\n";
  json << "  \"vfr\": " << (options.vfr ? "true" : "false") << ",\n";
  json << "  \"coded_size\": [" << options.width << ", " << options.height << "],\n";
  json << "  \"displayed_size\": [" << shown_w << ", " << shown_h << "],\n";
  json << "  \"rotation_deg\": " << options.rotation_deg << ",\n";
  json << "  \"hazards\": \""
       << (options.face.hazards == Hazards::none
               ? "none"
               : (options.face.hazards == Hazards::hard ? "hard" : "normal"))
       << "\",\n";
  json << "  \"layout\": " << jsonString(layout.name) << ",\n";
  json << "  \"layout_file\": "
       << jsonString(options.layout_file.empty() ? "" : options.layout_file.string()) << ",\n";
  json << "  \"pixels_per_face_unit\": " << formatNumber(renderer.pixelsPerFaceUnit()) << ",\n";
  json << "  \"calibration\": {\n";
  for (std::size_t i = 0; i < script.calibration().size(); ++i) {
    const CalibrationPose& pose = script.calibration()[i];
    const std::size_t frame = nearestFrame(times, pose.time_s);
    json << "    " << jsonString(pose.name) << ": {\"time_s\": " << formatNumber(pose.time_s)
         << ", \"hold_s\": [" << formatNumber(pose.hold.start_s) << ", "
         << formatNumber(pose.hold.end_s) << "], \"frame\": " << frame
         << ", \"frame_time_ms\": " << times[frame] << "}"
         << (i + 1 < script.calibration().size() ? ",\n" : "\n");
  }
  json << "  },\n  \"taps_s\": [";
  for (std::size_t i = 0; i < script.tapTimes().size(); ++i) {
    json << (i ? ", " : "") << formatNumber(script.tapTimes()[i]);
  }
  json << "],\n  \"lower_lip_hidden_s\": [";
  bool first = true;
  for (const TimeSpan& span : script.lowerLipHidden()) {
    if (span.start_s >= options.duration_s) break;
    json << (first ? "" : ", ") << "[" << formatNumber(span.start_s) << ", "
         << formatNumber(span.end_s) << "]";
    first = false;
  }
  json << "],\n";
  json << "  \"audio\": {\"present\": " << (options.audio ? "true" : "false")
       << ", \"rate_hz\": " << kAudioRateHz << ", \"channels\": 1},\n";
  json << "  \"sensors\": {\"present\": " << (options.sensors ? "true" : "false")
       << ", \"file\": \"sensors.csv\", \"rate_hz\": " << formatNumber(kSensorRateHz)
       << ", \"lead_ms\": " << options.sensor_lead_ms
       << ", \"video_time_ms\": \"sensor time_ms - lead_ms\"},\n";
  json << "  \"files\": {\"video\": \"capture.mp4\", \"markers\": \"truth/markers.csv\", "
          "\"head\": \"truth/head.csv\", \"head_frames\": \"truth/head_frames.csv\"}\n}\n";
  const std::string json_text = json.str();
  writeFileAtomically(folder / "truth" / "capture.json",
                      [&](std::ostream& out) { out << json_text; });

  summary.folder = folder;
  summary.frames = static_cast<std::int64_t>(times.size());
  summary.duration_ms = static_cast<std::int64_t>(std::llround(options.duration_s * 1000.0));
  summary.video_bytes = video_summary.bytes;
  summary.displayed_width = shown_w;
  summary.displayed_height = shown_h;
  summary.calibration = script.calibration();
  summary.tap_times_s = script.tapTimes();
  summary.layout_name = layout.name;
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace ilme::synth
