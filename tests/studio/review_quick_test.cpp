// Review and correct, second pass (issue 14): a drag re-tracks from the candidates the Track pass
// kept (no decoding), the Track pane's review aids (trail, candidate scores, magnifier,
// confidence), and recovery of a project never saved.
#include <signal.h>

#include <QApplication>
#include <QListWidget>
#include <QMouseEvent>
#include <QProcess>
#include <QTabWidget>
#include <QTest>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "ilme/markers/corrections.hpp"
#include "ilme/model/clip_csv.hpp"
#include "ilme/model/track_states.hpp"
#include "ilme/pipeline/project.hpp"
#include "ilme/studio/frame_view.hpp"
#include "ilme/studio/main_window.hpp"
#include "ilme/studio/studio_document.hpp"
#include "ilme/studio/suspects.hpp"
#include "ilme/studio/table_models.hpp"
#include "ilme/studio/timeline_widget.hpp"
#include "ilme/studio/track_pane.hpp"
#include "studio_fixture.hpp"

using namespace ilme;
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kFrame = 40;  // a frame in the middle of the 90-frame capture
constexpr std::size_t kMarker = 5;  // a lower-face marker of the layout

using test::drag;
using test::markerAt;
using test::mouse;

// The test capture's project on a private copy of the video (so the test may delete it).
struct OwnVideoCapture : test::StudioCapture {
  fs::path own_video;
  OwnVideoCapture() {
    own_video = dir / "own.mp4";
    fs::copy_file(video, own_video);
    pipeline::Project p = pipeline::loadProject(project);
    p.sources.video = own_video;
    pipeline::saveProject(p, project);
  }
};

}  // namespace

TEST_CASE("a drag re-tracks from the candidates Track kept even with the video gone") {
  OwnVideoCapture capture;
  studio::MainWindow window;
  window.resize(1280, 800);
  window.show();
  REQUIRE(window.openProject(capture.project));
  studio::StudioDocument& doc = *window.document();
  for (markers::Expression e : markers::kExpressions) {
    doc.setExpressionTimeMs(e, capture.times_ms[static_cast<std::size_t>(e)]);
  }
  window.calibratePane()->calibrate();
  window.calibratePane()->job()->wait();
  REQUIRE(doc.calibration().has_value());
  REQUIRE(window.trackPane()->track());
  window.trackPane()->job()->wait();
  REQUIRE(doc.hasTracks());

  // One kept frame per video frame, and every found marker sits on a kept candidate: they are
  // the candidates the tracker chose from.
  const std::vector<markers::FrameCandidates>* kept = doc.keptCandidates();
  REQUIRE(kept != nullptr);
  REQUIRE(kept->size() == doc.tracks().size());
  const std::vector<std::string> ids = doc.calibration()->layout.ids();
  std::size_t found = 0;
  for (std::size_t f = 0; f < doc.tracks().size(); ++f) {
    CHECK((*kept)[f].time_ms == doc.tracks()[f].time_ms);
    for (std::size_t m = 0; m < ids.size(); ++m) {
      if (markerState(doc.tracks()[f], m) != ValueState::observed) continue;
      const QPointF p = markerAt(doc.tracks(), f, m);
      const bool on_one = std::any_of(
          (*kept)[f].candidates.begin(), (*kept)[f].candidates.end(),
          [&](const markers::Candidate& c) { return std::hypot(c.x - p.x(), c.y - p.y()) < 1e-6; });
      CHECK(on_one);
      ++found;
    }
  }
  CHECK(found > doc.tracks().size() * ids.size() / 2);

  // What `ilme track --corrections` gives for the same fix, made while the video is still there.
  window.panes()->setCurrentWidget(window.trackPane());
  doc.setTimeMs(doc.frameTimesMs()[kFrame]);
  QApplication::processEvents();
  studio::FrameView* view = window.trackPane()->frameView();
  const QPointF tracked = markerAt(doc.tracks(), kFrame, kMarker);
  const QPointF from = view->widgetPositionOf(tracked.x(), tracked.y());
  REQUIRE(view->markAt(from) == kMarker);
  const QPointF to = from + QPointF(12, -5);
  const std::optional<QPointF> dropped = view->framePixelAt(to);
  REQUIRE(dropped);
  markers::Corrections fixes;
  fixes.set({static_cast<std::int64_t>(kFrame), ids[kMarker], false, dropped->x(), dropped->y()});
  markers::TrackVideoOptions options = doc.trackVideoOptions();
  options.keep_candidates = true;
  const markers::CorrectedTrackResult batch =
      markers::trackVideoCorrected(capture.own_video, *doc.calibration(), options, fixes);
  REQUIRE(batch.corrections.applied == 1);

  fs::remove(capture.own_video);
  REQUIRE_FALSE(fs::exists(capture.own_video));
  drag(view, from, to, Qt::ShiftModifier);
  REQUIRE(doc.corrections().size() == 1);
  const QPointF corrected = markerAt(doc.tracks(), kFrame, kMarker);
  CHECK(corrected.x() == Approx(dropped->x()).margin(1e-9));
  CHECK(corrected.y() == Approx(dropped->y()).margin(1e-9));
  // Studio and batch agree on every marker-frame (values and states).
  REQUIRE(batch.tracked.tracks.size() == doc.tracks().size());
  for (std::size_t f = 0; f < doc.tracks().size(); ++f) {
    INFO("frame " << f);
    CHECK(doc.tracks()[f].values == batch.tracked.tracks[f].values);
    CHECK(doc.tracks()[f].states == batch.tracked.tracks[f].states);
  }
  // A second drag and its undo work without the video too.
  REQUIRE(window.trackPane()->correctAtCursor(ids[kMarker], tracked.x() - 4.0, tracked.y(), false));
  CHECK(markerAt(doc.tracks(), kFrame, kMarker).x() == Approx(tracked.x() - 4.0).margin(1e-9));
  window.undoAction()->trigger();
  CHECK(markerAt(doc.tracks(), kFrame, kMarker).x() == Approx(dropped->x()).margin(1e-9));
}

TEST_CASE("tracking again keeps the corrections made before") {
  test::TrackedStudio studio;
  studio::StudioDocument& doc = *studio.window.document();
  doc.setTimeMs(doc.frameTimesMs()[kFrame]);
  const std::string marker = doc.calibration()->layout.ids()[kMarker];
  const QPointF tracked = markerAt(doc.tracks(), kFrame, kMarker);
  REQUIRE(studio.window.trackPane()->correctAtCursor(marker, tracked.x() + 8.0, tracked.y() + 2.0,
                                                     false));
  REQUIRE(studio.window.trackPane()->track());
  studio.window.trackPane()->job()->wait();
  CHECK(doc.corrections().size() == 1);
  const QPointF again = markerAt(doc.tracks(), kFrame, kMarker);
  CHECK(again.x() == Approx(tracked.x() + 8.0).margin(1e-9));
  CHECK(again.y() == Approx(tracked.y() + 2.0).margin(1e-9));
}

TEST_CASE("the Track pane draws the focus marker's trail, the kept blobs and their scores") {
  test::TrackedStudio studio;
  studio::MainWindow& window = studio.window;
  window.resize(1280, 800);
  window.show();
  window.panes()->setCurrentWidget(window.trackPane());
  studio::StudioDocument& doc = *window.document();
  doc.setTimeMs(doc.frameTimesMs()[kFrame]);
  studio::TrackPane& pane = *window.trackPane();
  pane.setFocusMarker(kMarker);
  QApplication::processEvents();
  studio::FrameView* view = pane.frameView();
  const Clip& tracks = doc.tracks();

  // Trail: kFrame - 15 .. kFrame + 15, the marker's own positions, the cursor's frame marked.
  REQUIRE(view->trails().size() == 1);
  const studio::FrameTrail& trail = view->trails().front();
  REQUIRE(trail.points.size() == 31);
  CHECK(trail.current == 15);
  for (std::size_t i = 0; i < trail.points.size(); ++i) {
    const QPointF p = markerAt(tracks, kFrame - 15 + i, kMarker);
    CHECK(trail.points[i] == p);
  }
  // Blobs: exactly the kept candidates of this frame.
  const std::vector<markers::Candidate>& kept = (*doc.keptCandidates())[kFrame].candidates;
  REQUIRE(view->blobs().size() == kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) {
    CHECK(view->blobs()[i].x == kept[i].x);
    CHECK(view->blobs()[i].y == kept[i].y);
  }
  // Hover over the marker: its state and confidence, the blob under it, taken by it, its scores.
  const std::string marker = doc.calibration()->layout.ids()[kMarker];
  const QPointF at = markerAt(tracks, kFrame, kMarker);
  REQUIRE(markerState(tracks[kFrame], kMarker) == ValueState::observed);
  const QString text = pane.hoverText(kMarker, at.x() + 1.0, at.y());
  INFO(text.toStdString());
  CHECK(text.contains(QString::fromStdString(marker) + ": found"));
  CHECK(text.contains(QString("confidence %1").arg(tracks[kFrame].confidence[kMarker], 0, 'f', 2)));
  CHECK(text.contains(QString("taken by %1").arg(QString::fromStdString(marker))));
  CHECK(text.contains("rank "));
  CHECK(pane.hoverText(std::nullopt, -100.0, -100.0).isEmpty());
  // The scores by hand: the taken blob's distance from the previous frame's place.
  const int taken = studio::takenCandidate(tracks, kFrame, kMarker, kept);
  REQUIRE(taken >= 0);
  const QPointF previous = markerAt(tracks, kFrame - 1, kMarker);
  const std::vector<studio::CandidateScore> scores =
      studio::scoreCandidates(*doc.calibration(), kMarker, {previous.x(), previous.y()}, kept);
  const double moved = std::hypot(at.x() - previous.x(), at.y() - previous.y());
  CHECK(scores[static_cast<std::size_t>(taken)].distance_px == Approx(moved));
  CHECK(text.contains(QString("%1 px from its last place").arg(moved, 0, 'f', 1)));

  // The table's confidence column: the mean over the marker's found frames.
  double sum = 0.0;
  int n = 0;
  for (const Frame& frame : tracks.frames()) {
    if (markerState(frame, kMarker) == ValueState::observed) {
      sum += frame.confidence[kMarker];
      ++n;
    }
  }
  REQUIRE(n > 0);
  const auto* counts = pane.countsModel();
  CHECK(counts->headerData(4, Qt::Horizontal, Qt::ToolTipRole).toString().contains("confidence"));
  CHECK(counts->index(static_cast<int>(kMarker), 4).data().toString() ==
        QString::number(sum / n, 'f', 2));
  CHECK(counts->index(static_cast<int>(kMarker), 5).data().toString() ==
        QString::number(tracks[kFrame].confidence[kMarker], 'f', 2));
}

TEST_CASE("the magnifier shows the marker under the mouse, larger") {
  test::TrackedStudio studio;
  studio::MainWindow& window = studio.window;
  window.resize(1280, 800);
  window.show();
  window.panes()->setCurrentWidget(window.trackPane());
  studio::StudioDocument& doc = *window.document();
  doc.setTimeMs(doc.frameTimesMs()[kFrame]);
  QApplication::processEvents();
  studio::FrameView* view = window.trackPane()->frameView();
  const QPointF at = markerAt(doc.tracks(), kFrame, kMarker);
  const QPointF widget = view->widgetPositionOf(at.x(), at.y()) + QPointF(2, 1);
  mouse(view, QEvent::MouseMove, widget, Qt::NoButton, Qt::NoButton, Qt::NoModifier);
  CHECK_FALSE(view->magnifiedPixel());  // off by default
  const QImage plain = view->grab().toImage();
  view->setMagnifier(true);
  mouse(view, QEvent::MouseMove, widget, Qt::NoButton, Qt::NoButton, Qt::NoModifier);
  REQUIRE(view->magnifiedPixel());
  CHECK(*view->magnifiedPixel() == at);  // centred on the marker, not the mouse
  const QImage magnified = view->grab().toImage();
  CHECK(magnified != plain);
}

TEST_CASE("takes edited in the studio go back into the project's CSV cut list file") {
  test::StudioCapture capture;
  const fs::path cuts = capture.dir / "cuts.csv";
  test::writeText(cuts, "name,start,end\nfirst,0.5,1.5\n");
  pipeline::Project p = pipeline::loadProject(capture.project);
  p.cut_list_file = cuts;
  pipeline::saveProject(p, capture.project);
  studio::MainWindow window;
  REQUIRE(window.openProject(capture.project));
  studio::StudioDocument& doc = *window.document();
  doc.setTakes(pipeline::CutList{{{"first", 500, 1800}, {"second", 2000, 3000}}});
  CHECK(doc.project().cut_list_file == cuts);
  const pipeline::CutList back = pipeline::readCutList(cuts, 25.0);
  REQUIRE(back.takes.size() == 2);
  CHECK(back.takes[0].end_ms == 1800);
  CHECK(back.takes[1].name == "second");
  CHECK(back.takes[1].start_ms == 2000);
  REQUIRE(window.saveProjectAs(capture.project));
  CHECK(pipeline::loadProject(capture.project).cut_list_file == cuts);
  // Undo puts the file back byte for byte; a name CSV cannot hold is refused, file unchanged.
  window.undoAction()->trigger();
  CHECK(test::readText(cuts) == "name,start,end\nfirst,0.5,1.5\n");
  CHECK_THROWS_WITH(doc.setTakes(pipeline::CutList{{{"a,b", 0, 1000}}}),
                    Catch::Contains("rename the take"));
  CHECK(test::readText(cuts) == "name,start,end\nfirst,0.5,1.5\n");
}

namespace {

// Four markers drifting 1 px a frame, 50 px apart, all found with confidence 0.9.
Clip syntheticTracks(std::size_t frames) {
  std::vector<std::string> channels;
  for (const char* n : {"a", "b", "c", "d"}) {
    for (const char* axis : {".x", ".y", ".area"}) channels.push_back(std::string(n) + axis);
  }
  Clip tracks{ChannelLayout(channels)};
  for (std::size_t f = 0; f < frames; ++f) {
    Frame frame(static_cast<std::int64_t>(f) * 40, channels.size());
    for (std::size_t m = 0; m < 4; ++m) {
      frame.values[m * 3] = 100.0 + 50.0 * static_cast<double>(m) + static_cast<double>(f);
      frame.values[m * 3 + 1] = 200.0;
      frame.values[m * 3 + 2] = 30.0;
      for (std::size_t c = 0; c < 3; ++c) frame.states[m * 3 + c] = ValueState::observed;
      frame.confidence.push_back(0.9f);
    }
    tracks.append(frame);
  }
  return tracks;
}

std::vector<studio::SuspectSpan> ofReason(const std::vector<studio::SuspectSpan>& all,
                                          studio::SuspectReason reason) {
  std::vector<studio::SuspectSpan> some;
  for (const auto& s : all) {
    if (s.reason == reason) some.push_back(s);
  }
  return some;
}

}  // namespace

TEST_CASE("low confidence, a swap and a close second blob are suspects where they happen") {
  SECTION("low confidence on frames 10..12 of marker b") {
    Clip tracks = syntheticTracks(40);
    for (std::size_t f = 10; f <= 12; ++f) tracks.frameAt(f).confidence[1] = 0.3f;
    const auto low =
        ofReason(studio::findSuspects(tracks, nullptr), studio::SuspectReason::low_confidence);
    REQUIRE(low.size() == 1);
    CHECK(low[0].marker == 1);
    CHECK(low[0].first_frame == 10);
    CHECK(low[0].last_frame == 12);
  }
  SECTION("c and its neighbour d move down together (the jaw opening): no jump") {
    Clip tracks = syntheticTracks(40);
    for (std::size_t f = 15; f < 40; ++f) {
      tracks.frameAt(f).values[2 * 3 + 1] += 20.0;
      tracks.frameAt(f).values[3 * 3 + 1] += 20.0;
    }
    CHECK(ofReason(studio::findSuspects(tracks, nullptr), studio::SuspectReason::jump).empty());
    // c alone: a jump of c, and only of c.
    Clip alone = syntheticTracks(40);
    for (std::size_t f = 15; f < 40; ++f) alone.frameAt(f).values[2 * 3 + 1] += 20.0;
    const auto jumps = ofReason(studio::findSuspects(alone, nullptr), studio::SuspectReason::jump);
    REQUIRE(jumps.size() == 1);
    CHECK(jumps[0].marker == 2);
    CHECK(jumps[0].first_frame == 15);
  }
  SECTION("b and c exchange places on frames 20..24") {
    Clip tracks = syntheticTracks(40);
    for (std::size_t f = 20; f <= 24; ++f) {
      Frame& frame = tracks.frameAt(f);
      std::swap(frame.values[1 * 3], frame.values[2 * 3]);
    }
    const auto swaps = ofReason(studio::findSuspects(tracks, nullptr), studio::SuspectReason::swap);
    REQUIRE(swaps.size() == 2);
    CHECK(swaps[0].first_frame == 20);
    CHECK(swaps[0].last_frame == 24);
    CHECK(((swaps[0].marker == 1 && swaps[1].marker == 2) ||
           (swaps[0].marker == 2 && swaps[1].marker == 1)));
  }
  SECTION("an untaken blob as big and as near as marker a's on frames 5..7") {
    Clip tracks = syntheticTracks(20);
    std::vector<markers::FrameCandidates> frames(tracks.size());
    for (std::size_t f = 0; f < tracks.size(); ++f) {
      frames[f].frame = static_cast<std::int64_t>(f);
      frames[f].time_ms = tracks[f].time_ms;
      for (std::size_t m = 0; m < 4; ++m) {
        markers::Candidate c;
        c.x = tracks[f].values[m * 3];
        c.y = tracks[f].values[m * 3 + 1];
        c.area_px2 = 30.0;
        frames[f].candidates.push_back(c);
      }
      // A rival 2 px beside a on frames 5..7 (as near its last place as a's own blob), and a
      // far or small one elsewhere (not a rival).
      markers::Candidate rival;
      rival.x = tracks[f].values[0] + (f >= 5 && f <= 7 ? -1.0 : 0.0);
      rival.y = tracks[f].values[1] + (f >= 5 && f <= 7 ? 2.0 : 25.0);
      rival.area_px2 = f >= 5 && f <= 7 ? 28.0 : 30.0;
      frames[f].candidates.push_back(rival);
      markers::Candidate small;
      small.x = tracks[f].values[3 * 3] + 1.0;
      small.y = tracks[f].values[3 * 3 + 1];
      small.area_px2 = 5.0;
      frames[f].candidates.push_back(small);
    }
    const auto close = ofReason(studio::findSuspects(tracks, nullptr, {}, &frames),
                                studio::SuspectReason::close_second);
    REQUIRE(close.size() == 1);
    CHECK(close[0].marker == 0);
    CHECK(close[0].first_frame == 5);
    CHECK(close[0].last_frame == 7);
  }
}

TEST_CASE("a new project never saved, killed mid-edit, is offered again at the next start") {
  OwnVideoCapture capture;
  const fs::path recovery_dir = capture.dir / "recovery";
  // Calibration and tracks beside the video, as a new project on it makes them.
  std::string marker;
  QPointF tracked;
  {
    studio::MainWindow window;
    REQUIRE(window.newProjectFromVideo(capture.own_video));
    studio::StudioDocument& doc = *window.document();
    for (markers::Expression e : markers::kExpressions) {
      doc.setExpressionTimeMs(e, capture.times_ms[static_cast<std::size_t>(e)]);
    }
    window.calibratePane()->calibrate();
    window.calibratePane()->job()->wait();
    REQUIRE(window.trackPane()->track());
    window.trackPane()->job()->wait();
    REQUIRE(doc.hasTracks());
    marker = doc.calibration()->layout.ids()[kMarker];
    tracked = markerAt(doc.tracks(), kFrame, kMarker);
    doc.close();  // closed without saving: nothing left to recover
  }
  REQUIRE(fs::exists(capture.dir / "tracks.csv"));
  const QPointF moved = tracked + QPointF(-6.0, 4.0);

  QProcess child;
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert("QT_QPA_PLATFORM", "offscreen");
  env.insert("XDG_CONFIG_HOME", QString::fromStdString((capture.dir / "config").string()));
  env.insert("ILME_RECOVERY_DIR", QString::fromStdString(recovery_dir.string()));
  child.setProcessEnvironment(env);
  child.start(ILME_BINARY,
              {"studio", QString::fromStdString(capture.own_video.string()), "--test-correct",
               QString("%1,%2,%3,%4")
                   .arg(kFrame)
                   .arg(QString::fromStdString(marker))
                   .arg(moved.x(), 0, 'g', 17)
                   .arg(moved.y(), 0, 'g', 17)});
  REQUIRE(child.waitForStarted(10000));
  QByteArray said;
  while (!said.contains("edited") && child.state() == QProcess::Running) {
    child.waitForReadyRead(60000);
    said += child.readAllStandardOutput();
  }
  INFO(child.readAllStandardError().toStdString());
  REQUIRE(said.contains("edited"));
  ::kill(static_cast<pid_t>(child.processId()), SIGKILL);
  REQUIRE(child.waitForFinished(10000));
  CHECK(child.exitStatus() == QProcess::CrashExit);

  const QByteArray recovery_before = qgetenv("ILME_RECOVERY_DIR");
  qputenv("ILME_RECOVERY_DIR", QByteArray::fromStdString(recovery_dir.string()));
  REQUIRE(studio::StudioDocument::newestUnsavedRecovery().has_value());
  studio::MainWindow next;
  QString asked;
  next.setRecoveryPrompt([&](const QString& question) {
    asked = question;
    return QMessageBox::Yes;
  });
  REQUIRE(next.offerUnsavedRecovery());
  CHECK(asked.contains("never saved"));
  CHECK(asked.contains(QString::fromStdString(capture.own_video.filename().string())));
  studio::StudioDocument& doc = *next.document();
  CHECK_FALSE(doc.hasFile());
  CHECK(doc.isModified());
  REQUIRE(doc.corrections().size() == 1);
  CHECK(doc.corrections().items().front().marker == marker);
  const QPointF restored = markerAt(doc.tracks(), kFrame, kMarker);
  CHECK(restored.x() == Approx(moved.x()).margin(1e-9));
  CHECK(restored.y() == Approx(moved.y()).margin(1e-9));
  // Saving makes it a project and removes the recovery; nothing is offered again.
  REQUIRE(next.saveProjectAs(capture.dir / "rescued.json"));
  CHECK_FALSE(studio::StudioDocument::newestUnsavedRecovery().has_value());
  CHECK(pipeline::loadProject(capture.dir / "rescued.json").sources.corrections.has_value());
  studio::MainWindow third;
  CHECK_FALSE(third.offerUnsavedRecovery());
  qputenv("ILME_RECOVERY_DIR", recovery_before);
}

TEST_CASE("low-confidence frames are in the review list and marked on the timeline") {
  test::TrackedStudio studio;
  studio::StudioDocument& doc = *studio.window.document();
  Clip tracks = doc.tracks();
  // The tracker doubted nothing here; make it doubt the marker on frames 40..44.
  for (std::size_t f = 0; f < tracks.size(); ++f) {
    for (float& c : tracks.frameAt(f).confidence) c = std::max(c, 0.9f);
  }
  for (std::size_t f = kFrame; f < kFrame + 5; ++f) {
    REQUIRE(markerState(tracks[f], kMarker) == ValueState::observed);
    tracks.frameAt(f).confidence[kMarker] = 0.3f;
  }
  doc.setTracks(tracks, *doc.trackSummary());
  const auto& suspects = doc.suspects();
  const auto low = std::find_if(suspects.begin(), suspects.end(), [](const auto& s) {
    return s.reason == studio::SuspectReason::low_confidence;
  });
  REQUIRE(low != suspects.end());
  CHECK(low->marker == kMarker);
  CHECK(low->first_frame == kFrame);
  CHECK(low->last_frame == kFrame + 4);
  CHECK(std::count_if(suspects.begin(), suspects.end(), [](const auto& s) {
          return s.reason == studio::SuspectReason::low_confidence;
        }) == 1);
  const auto& marks = studio.window.timeline()->lowConfidenceSpans();
  REQUIRE(marks.size() == 1);
  CHECK(marks[0].start_ms == tracks[kFrame].time_ms);
  CHECK(marks[0].end_ms == tracks[kFrame + 4].time_ms);
  bool listed = false;
  for (int i = 0; i < studio.window.trackPane()->suspectList()->count(); ++i) {
    listed = listed ||
             studio.window.trackPane()->suspectList()->item(i)->text().contains("low tracking");
  }
  CHECK(listed);
}
