// The head pose over a video with planted truth: a walk through the marker room with head turns up to
// 120°/s and a stretch looking where no marker hangs, rendered frame by frame (motion blur
// included), written as a video and tracked back.
#include "regard/tracking/track.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <opencv2/videoio.hpp>

#include "regard/testing/support.h"
#include "regard/tracking/map_builder.h"
#include "test_frames.h"

namespace regard::tracking {
namespace {

namespace fs = std::filesystem;
using test_frames::Hd720;
using test_frames::MarkerRoomAround;

constexpr double kFps = 30;

// The planted head at time t (s): walking forward 15 cm/s while swaying and bobbing, the head
// nodding, glancing 15° left and back (1.5 s), then turning right to −110° (away from every marker)
// with a smooth velocity profile that peaks at 120°/s (206°/s² at most), holding 0.4 s, and turning
// back the same way.
constexpr double kGlanceS = 1.5, kAwayDeg = -110, kPeakDegS = 120, kHoldS = 0.4;
constexpr double kTurnS = 2 * -kAwayDeg / kPeakDegS;  // a sin² profile's mean is half its peak
constexpr double kWalkS = kGlanceS + 2 * kTurnS + kHoldS + 0.3;

// The part of a sin²-profile turn done after `tau` of `duration` seconds (0 to 1).
double TurnDone(double tau, double duration) {
  const double x = std::clamp(tau / duration, 0.0, 1.0);
  return x - std::sin(2 * kPi * x) / (2 * kPi);
}

Rigid3d WorldFromHead(double t) {
  const Vec3d p(0.3 * std::sin(2 * kPi * t / 4), 1.6 + 0.02 * std::sin(4 * kPi * t), 0.3 - 0.15 * t);
  double yaw = 0;
  if (t < kGlanceS)
    yaw = 7.5 * (1 - std::cos(2 * kPi * t / kGlanceS));
  else if (t < kGlanceS + kTurnS + kHoldS)
    yaw = kAwayDeg * TurnDone(t - kGlanceS, kTurnS);
  else
    yaw = kAwayDeg * (1 - TurnDone(t - kGlanceS - kTurnS - kHoldS, kTurnS));
  const double pitch = 3 * std::sin(2 * kPi * t / 2.2);
  const Quatd r =
      glm::angleAxis(DegToRad(yaw), Vec3d(0, 1, 0)) * glm::angleAxis(DegToRad(pitch), Vec3d(1, 0, 0));
  return Rigid3d{r, p};
}

// Whether a whole marker of `map` lies in the frame (every corner in front and inside the image).
bool MarkerInView(const MarkerMap& map, const CameraIntrinsics& cam, const Rigid3d& world_from_camera) {
  const Rigid3d camera_from_world = world_from_camera.Inverse();
  for (const Marker& m : map.markers) {
    bool all = true;
    for (const Vec3d& c : m.corners) {
      const Vec3d q = camera_from_world * c;
      const Vec2d px = q.z > 0.05 ? Project(cam, q) : Vec2d(-1);
      all = all && px.x >= 0 && px.y >= 0 && px.x <= cam.width - 1 && px.y <= cam.height - 1;
    }
    if (all) return true;
  }
  return false;
}

// The frame at time t exposed for 2 ms (1/500 s, a bright room): the mean of five renders across the
// exposure. At 120°/s that smears an edge over 3.8 pixels — most of a code cell of a 15 cm marker
// 3.5 m away (4.8 px). With 4 ms (7.5 px) no marker was read during the turns: the cells blur
// together, whatever the detector (docs/tracking.md).
constexpr double kExposureS = 0.002;
cv::Mat BlurredFrame(const MarkerMap& map, const CameraIntrinsics& cam, double t) {
  static cv::Mat sum, f;  // kept from frame to frame (fresh memory is slow under the sanitizers)
  sum.create(cam.height, cam.width, CV_32FC1);
  sum.setTo(cv::Scalar(0));
  for (const double dt : {-0.5, -0.25, 0.0, 0.25, 0.5}) {
    const std::vector<std::uint8_t> px =
        test_frames::Render(map, cam, WorldFromHead(t + dt * kExposureS) * HeadFromCamera());
    cv::Mat(cam.height, cam.width, CV_8UC1, const_cast<std::uint8_t*>(px.data())).convertTo(f, CV_32FC1);
    sum += f;
  }
  cv::Mat out;
  sum.convertTo(out, CV_8UC1, 1.0 / 5);
  return out;
}

struct Walk {
  fs::path video;
  int frames = 0;
};

// The walk as a lossless video (FFV1), written once for the tests below.
const Walk& TheWalk() {
  static Walk walk = [] {
    Walk w;
    w.video = regard::testing::TempDir() / "walk.mkv";
    const CameraIntrinsics cam = Hd720();
    const MarkerMap map = *MarkerMapFromScene(MarkerRoomAround());
    cv::VideoWriter out(w.video.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), kFps,
                        cv::Size(cam.width, cam.height), false);
    if (!out.isOpened()) return w;
    w.frames = static_cast<int>(kWalkS * kFps);
    for (int i = 0; i < w.frames; ++i) out.write(BlurredFrame(map, cam, i / kFps));
    return w;
  }();
  return walk;
}

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

double AngleDeg(const Quatd& a, const Quatd& b) {
  return RadToDeg(2 * std::acos(std::min(1.0, std::abs(glm::dot(a, b)))));
}

// Head pose errors against the planted truth over the ok frames with `min_markers` or more.
struct Errors {
  std::vector<double> mm, deg;
  double Mm(double q) const { return Percentile(mm, q); }
  double Deg(double q) const { return Percentile(deg, q); }
};
Errors ErrorsOf(const std::vector<TrackedFrame>& track, bool single, int min_markers = 1) {
  Errors e;
  for (const TrackedFrame& f : track) {
    if (f.pose.status != PoseStatus::kOk || f.pose.markers < min_markers) continue;
    // The truth at the frame's index (the video's times are whole milliseconds).
    const Rigid3d truth = WorldFromHead(static_cast<double>(f.index) / kFps);
    const Rigid3d head = (single ? f.single : f.pose.world_from_camera) * HeadFromCamera().Inverse();
    e.mm.push_back(1e3 * glm::distance(head.translation, truth.translation));
    e.deg.push_back(AngleDeg(head.rotation, truth.rotation));
  }
  return e;
}

void Print(const char* what, const Errors& e) {
  std::printf(
      "%-28s %3zu frames: position median %.2f mm, 95th %.2f mm, worst %.1f mm; rotation median %.3f°, 95th "
      "%.3f°, worst %.2f°\n",
      what, e.mm.size(), e.Mm(0.5), e.Mm(0.95), e.Mm(1), e.Deg(0.5), e.Deg(0.95), e.Deg(1));
}

struct Tracked {
  std::vector<TrackedFrame> frames;
  TrackStats stats;
  std::size_t last_progress = 0;
};
Tracked TrackTheWalk(const TrackOptions& options) {
  Tracked t;
  auto video = FindSceneVideo(TheWalk().video);
  EXPECT_TRUE(video.ok()) << video.status().message();
  if (!video.ok()) return t;
  auto reader = SceneVideoReader::Open(*video);
  EXPECT_TRUE(reader.ok()) << reader.status().message();
  if (!reader.ok()) return t;
  auto track = TrackMarkers(*reader, *MarkerMapFromScene(MarkerRoomAround()), Hd720(), options, &t.stats,
                            [&](std::size_t done, std::size_t) { t.last_progress = done; });
  EXPECT_TRUE(track.ok()) << track.status().message();
  if (track.ok()) t.frames = std::move(*track);
  return t;
}

// Every frame with a marker wholly in view gets a pose; those without any stay without; the head
// poses are the ok frames' at the video's times.
void PosesEveryFrameWithMarkersAndInventsNone(const Tracked& t) {
  const Walk& walk = TheWalk();
  ASSERT_EQ(t.frames.size(), static_cast<std::size_t>(walk.frames));
  EXPECT_EQ(t.last_progress, t.frames.size());
  const CameraIntrinsics cam = Hd720();
  const MarkerMap map = *MarkerMapFromScene(MarkerRoomAround());
  std::size_t in_view = 0, posed_in_view = 0, out_of_view = 0;
  for (const TrackedFrame& f : t.frames) {
    const double s = static_cast<double>(f.index) / kFps;
    EXPECT_NEAR(static_cast<double>(f.time), s * 1e9, 1e6) << f.index;  // the video's own times
    if (!MarkerInView(map, cam, WorldFromHead(s) * HeadFromCamera())) {
      ++out_of_view;
      // Nothing in view: flagged, not invented (a marker cut by the frame's edge may still be found).
      if (f.seen == 0) {
        EXPECT_EQ(f.pose.status, PoseStatus::kNoMarkers) << f.index;
      }
      continue;
    }
    ++in_view;
    posed_in_view += f.pose.status == PoseStatus::kOk;
  }
  std::printf(
      "frames %d: %zu with a marker in view (%zu posed), %zu without; ok %zu, smoothed %zu, resolved %zu, "
      "ambiguous %zu, rejected %zu, no markers %zu\n",
      walk.frames, in_view, posed_in_view, out_of_view, t.stats.ok, t.stats.smoothed, t.stats.resolved,
      t.stats.ambiguous, t.stats.rejected, t.stats.no_markers);
  EXPECT_GT(out_of_view, 30u);  // the walk has its stretch looking back
  EXPECT_GE(static_cast<double>(posed_in_view), 0.9 * static_cast<double>(in_view));
  EXPECT_EQ(t.stats.frames, t.frames.size());
  EXPECT_EQ(t.stats.ok + t.stats.ambiguous + t.stats.rejected + t.stats.no_markers, t.stats.frames);
  const std::vector<PoseSample> head = HeadPoses(t.frames);
  EXPECT_EQ(head.size(), t.stats.ok);
  for (std::size_t k = 1; k < head.size(); ++k) EXPECT_GT(head[k].time, head[k - 1].time);
}

// The smoother against each frame's own solvePnP, side by side on the same frames: it must earn its
// place. Frames with a single marker 1.5–2 m away are the weak ones (a 15 cm square fixes the
// distance poorly); with three markers or more in view the pose is within a few millimetres.
void TheSmootherIsNeverWorseThanEachFrameAlone(const Tracked& t) {
  const Errors smooth = ErrorsOf(t.frames, false), single = ErrorsOf(t.frames, true);
  const Errors smooth3 = ErrorsOf(t.frames, false, 3), single3 = ErrorsOf(t.frames, true, 3);
  Print("each frame alone", single);
  Print("smoothed", smooth);
  Print("each frame alone, 3+ markers", single3);
  Print("smoothed, 3+ markers", smooth3);
  EXPECT_EQ(t.stats.smoothed, smooth.mm.size());
  EXPECT_LE(smooth.Mm(0.5), single.Mm(0.5));
  EXPECT_LE(smooth.Mm(0.95), single.Mm(0.95));
  EXPECT_LE(smooth.Mm(1), single.Mm(1));
  EXPECT_LE(smooth.Deg(0.5), single.Deg(0.5));
  EXPECT_LE(smooth.Deg(0.95), single.Deg(0.95));
  EXPECT_LE(smooth3.Mm(0.5), single3.Mm(0.5));
  EXPECT_LE(smooth3.Mm(0.95), single3.Mm(0.95));
  // As measured (docs/tracking.md), with a little room.
  EXPECT_LT(smooth.Mm(0.5), 2.0);
  EXPECT_LT(smooth.Deg(0.5), 0.035);
  EXPECT_LT(smooth3.Mm(0.95), 8.0);
  // Without the smoother the poses are each frame's own.
  TrackOptions off;
  off.smooth.enabled = false;
  const Tracked raw = TrackTheWalk(off);
  EXPECT_EQ(raw.stats.smoothed, 0u);
  const Errors raw_errors = ErrorsOf(raw.frames, false);
  EXPECT_EQ(raw_errors.mm, single.mm);
}

// The overlay for checking by eye: the map's corners reprojected through each ok frame's pose are
// red crosses on the frame, frames without markers are left as they were.
void TheOverlayDrawsEachPosedFramesReprojectedCorners(const Tracked& t) {
  const fs::path path = regard::testing::TempDir() / "overlay.mkv";
  const MarkerMap map = *MarkerMapFromScene(MarkerRoomAround());
  const CameraIntrinsics cam = Hd720();
  ASSERT_TRUE(
      WriteOverlayVideo(*FindSceneVideo(TheWalk().video), t.frames, map, "apriltag36h11", cam, path.string())
          .ok());
  cv::VideoCapture in(path.string(), cv::CAP_FFMPEG);
  cv::Mat bgr;
  std::size_t frame = 0, crosses = 0, red = 0;
  while (in.read(bgr)) {
    const TrackedFrame& f = t.frames[frame++];
    if (f.pose.status != PoseStatus::kOk || frame % 10 != 1) continue;
    const Rigid3d camera_from_world = f.pose.world_from_camera.Inverse();
    for (const Marker& m : map.markers)
      for (const Vec3d& c : m.corners) {
        const Vec3d q = camera_from_world * c;
        const Vec2d px = q.z > 0.05 ? Project(cam, q) : Vec2d(-1);
        if (px.x < 40 || px.y < 40 || px.x > cam.width - 2 || px.y > cam.height - 2) continue;
        const cv::Vec3b v = bgr.at<cv::Vec3b>(static_cast<int>(px.y + 0.5), static_cast<int>(px.x + 0.5));
        ++crosses;
        red += v[2] > 200 && v[1] < 100 && v[0] < 100;
      }
  }
  EXPECT_EQ(frame, t.frames.size());
  EXPECT_GT(crosses, 100u);
  EXPECT_EQ(red, crosses);
  EXPECT_FALSE(WriteOverlayVideo(*FindSceneVideo(TheWalk().video), t.frames, map, "apriltag36h11", cam,
                                 (regard::testing::TempDir() / "overlay.gif").string())
                   .ok());
}

// The map built from the walk's video: the far wall's six markers known, the others (side walls and
// table) placed by the bundle adjustment, against their planted corners.
void BuildsTheMapOfTheMarkersNobodyMeasured() {
  const MarkerMap truth = *MarkerMapFromScene(MarkerRoomAround());
  MarkerMap known;
  for (const Marker& m : truth.markers)
    if (m.id < 6) known.markers.push_back(m);
  auto video = FindSceneVideo(TheWalk().video);
  auto reader = SceneVideoReader::Open(*video);
  ASSERT_TRUE(reader.ok());
  MapBuildStats st;
  auto built = BuildMarkerMap(*reader, known, Hd720(), {}, &st);
  ASSERT_TRUE(built.ok()) << built.status().message();
  std::printf("map: %zu known seen, %zu placed, %zu left out, %zu frames adjusted, RMS %.3f px\n",
              st.known_seen, st.placed.size(), st.left_out.size(), st.adjusted_frames, st.rms_px);
  double worst = 0;
  for (int id : st.placed) {
    const Marker* b = built->Find("apriltag36h11", id);
    const Marker* t = truth.Find("apriltag36h11", id);
    ASSERT_TRUE(b && t) << id;
    double err = 0;
    for (std::size_t k = 0; k < 4; ++k) err = std::max(err, glm::distance(b->corners[k], t->corners[k]));
    std::printf("  marker %d: corners within %.1f mm\n", id, 1e3 * err);
    worst = std::max(worst, err);
  }
  EXPECT_GE(st.placed.size(), 4u);
  EXPECT_LT(worst, 0.01);
  EXPECT_LT(st.rms_px, 0.5);
  EXPECT_EQ(built->markers.size(), known.markers.size() + st.placed.size());
  // Written as a marker map file, read back to the same corners.
  const fs::path file = regard::testing::TempDir() / "built.yaml";
  regard::testing::WriteFile(file, MarkerMapYaml(*built));
  auto back = ReadMarkerMap(file.string());
  ASSERT_TRUE(back.ok()) << back.status().message();
  ASSERT_EQ(back->markers.size(), built->markers.size());
  for (std::size_t i = 0; i < back->markers.size(); ++i)
    EXPECT_EQ(back->markers[i].corners[2], built->markers[i].corners[2]);
  // Two anchors are not enough.
  known.markers.resize(2);
  auto again = SceneVideoReader::Open(*video);
  auto refused = BuildMarkerMap(*again, known, Hd720());
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find(
                "2 of the map's apriltag36h11 markers are seen in the video; three or more"),
            std::string::npos)
      << refused.status().message();
}

// The walk is rendered and tracked once for these (each test is a process of its own under ctest).
TEST(TrackMarkers, AWalkWithFastTurnsAndAStretchWithoutMarkers) {
  const Walk& walk = TheWalk();
  ASSERT_GT(walk.frames, 0) << "FFmpeg could not write " << walk.video;
  const Tracked t = TrackTheWalk({});
  ASSERT_EQ(t.frames.size(), static_cast<std::size_t>(walk.frames));
  {
    SCOPED_TRACE("every frame with markers posed, none invented");
    PosesEveryFrameWithMarkersAndInventsNone(t);
  }
  {
    SCOPED_TRACE("the smoother against each frame alone");
    TheSmootherIsNeverWorseThanEachFrameAlone(t);
  }
  {
    SCOPED_TRACE("the overlay");
    TheOverlayDrawsEachPosedFramesReprojectedCorners(t);
  }
  {
    SCOPED_TRACE("the map built from the video");
    BuildsTheMapOfTheMarkersNobodyMeasured();
  }
}

// A single marker's two mirror poses: the one whose rotation is near the nearest ok frame's is taken,
// where the other is clearly further; too close to call, or too far in time, it stays ambiguous.
TEST(TrackMarkers, AmbiguousFramesTakeTheMirrorPoseTheirNeighbourAgreesWith) {
  const auto turned = [](double yaw_deg) {
    return Rigid3d{glm::angleAxis(DegToRad(yaw_deg), Vec3d(0, 1, 0)), Vec3d(0, 1.6, 0)};
  };
  std::vector<TrackedFrame> f(5);
  for (std::size_t i = 0; i < f.size(); ++i)
    f[i].index = i, f[i].time = FromSeconds(0.1 * static_cast<double>(i));
  f[0].pose.status = PoseStatus::kOk, f[0].pose.world_from_camera = turned(10);
  // Frame 1: its better fit is the mirror (40° off), the alternative agrees with frame 0 (1° off).
  f[1].pose.status = PoseStatus::kAmbiguous, f[1].pose.world_from_camera = turned(50);
  f[1].pose.alternative = turned(11);
  // Frame 2: both candidates 2° and 4° from frame 0 — within the 5° margin, not resolved.
  f[2].pose.status = PoseStatus::kAmbiguous, f[2].pose.world_from_camera = turned(12);
  f[2].pose.alternative = turned(14);
  // Frame 4: 0.4 s from frame 0, the better fit already agrees.
  f[4].pose.status = PoseStatus::kAmbiguous, f[4].pose.world_from_camera = turned(10.5);
  f[4].pose.alternative = turned(-30);
  TrackOptions options;
  EXPECT_EQ(ResolveAmbiguities(&f, options), 2u);
  EXPECT_EQ(f[1].pose.status, PoseStatus::kOk);
  EXPECT_TRUE(f[1].resolved);
  EXPECT_NEAR(AngleDeg(f[1].pose.world_from_camera.rotation, turned(11).rotation), 0, 1e-9);
  EXPECT_EQ(f[2].pose.status, PoseStatus::kAmbiguous);
  EXPECT_EQ(f[4].pose.status, PoseStatus::kOk);
  EXPECT_NEAR(AngleDeg(f[4].pose.world_from_camera.rotation, turned(10.5).rotation), 0, 1e-9);
  // A window shorter than the gap to the nearest ok frame (now frame 1, 0.3 s before) leaves frame 4
  // as it was found.
  f[4].pose.status = PoseStatus::kAmbiguous, f[4].resolved = false;
  options.ambiguity_window_s = 0.25;
  EXPECT_EQ(ResolveAmbiguities(&f, options), 0u);
  EXPECT_EQ(f[4].pose.status, PoseStatus::kAmbiguous);
}

}  // namespace
}  // namespace regard::tracking
