// The head pose from markers at 1080p on this machine's cores:
//   build/bench/tracking_bench
// A 1920 × 1080 scene video (H.264 or lossless FFV1) of 120 frames, rendered once from a walk past a
// wall of eight 15 cm AprilTag 36h11 markers 3.5 m away, in front of a room's clutter (400
// rectangles of random greys) with sensor noise:
//  - BM_Decode/<codec>: decoding and the grey conversion alone (the baseline, in the same run);
//  - BM_Track/<codec>/<smooth>: the whole of regard track-markers' work — decoding on one thread,
//    marker search and pose on the others, the smoother over the track where smooth is 1;
//    frames/s, and the share of the summed thread time that each step took;
//  - BM_DetectOneFrame: the marker search on one frame, one thread.
// codec 0: H.264 (what scene cameras record), 1: FFV1.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "regard/tracking/synth.h"
#include "regard/tracking/track.h"

namespace {

namespace fs = std::filesystem;
namespace tr = regard::tracking;
using regard::Rigid3d;
using regard::Vec3d;

constexpr int kFrames = 120;

tr::CameraIntrinsics Hd1080() {
  tr::CameraIntrinsics c;
  c.width = 1920, c.height = 1080, c.fx = c.fy = 1350, c.cx = 959.5, c.cy = 539.5;
  return c;
}

// Eight markers on the far wall (z = −3.5 m), two rows of four.
tr::MarkerMap Wall() {
  tr::MarkerMap map;
  int id = 0;
  for (double y : {1.3, 1.9})
    for (double x : {-1.2, -0.4, 0.4, 1.2}) {
      tr::Marker m;
      m.family = "apriltag36h11", m.id = id++, m.side_m = 0.15;
      const double h = 0.075;
      m.corners = {Vec3d(x - h, y + h, -3.5), Vec3d(x + h, y + h, -3.5), Vec3d(x + h, y - h, -3.5),
                   Vec3d(x - h, y - h, -3.5)};
      map.markers.push_back(m);
    }
  return map;
}

// The walk's camera poses: sideways along the wall 0.4 m/s, turning ±15°.
std::vector<Rigid3d> Walk() {
  std::vector<Rigid3d> out;
  for (int i = 0; i < kFrames; ++i) {
    const double t = i / 30.0;
    const Rigid3d head{
        glm::angleAxis(regard::DegToRad(15 * std::sin(2 * regard::kPi * t / 4)), Vec3d(0, 1, 0)),
        Vec3d(-0.8 + 0.4 * t, 1.6, 0.0)};
    out.push_back(head * tr::HeadFromCamera());
  }
  return out;
}

// A room's clutter for the detector to sift (edges everywhere, as furniture and shelves leave): 400
// rectangles of random greys and sizes, softened by the lens.
cv::Mat Clutter(const tr::CameraIntrinsics& cam) {
  cv::Mat c(cam.height, cam.width, CV_8UC1, cv::Scalar(150));
  cv::RNG rng(3);
  for (int i = 0; i < 400; ++i) {
    const int w = rng.uniform(10, 300), h = rng.uniform(10, 300);
    const cv::Point p(rng.uniform(0, cam.width), rng.uniform(0, cam.height));
    cv::rectangle(c, cv::Rect(p.x, p.y, w, h), cv::Scalar(rng.uniform(40, 230)), cv::FILLED);
  }
  cv::GaussianBlur(c, c, cv::Size(5, 5), 1.2);
  return c;
}

// The walk's video, written once per codec, the markers in front of the room's clutter.
const fs::path& Video(int codec) {
  static fs::path paths[2];
  fs::path& p = paths[codec];
  if (!p.empty()) return p;
  p = fs::temp_directory_path() / (codec == 0 ? "regard-bench-walk.mp4" : "regard-bench-walk.mkv");
  const tr::CameraIntrinsics cam = Hd1080();
  const tr::MarkerMap map = Wall();
  cv::VideoWriter out(
      p.string(), cv::CAP_FFMPEG,
      codec == 0 ? cv::VideoWriter::fourcc('a', 'v', 'c', '1') : cv::VideoWriter::fourcc('F', 'F', 'V', '1'),
      30, cv::Size(cam.width, cam.height), false);
  const cv::Mat clutter = Clutter(cam);
  cv::RNG rng(7);
  for (const Rigid3d& pose : Walk()) {
    std::vector<std::uint8_t> frame = tr::RenderMarkers(map, cam, pose);
    cv::Mat f(cam.height, cam.width, CV_8UC1, frame.data()), noise(cam.height, cam.width, CV_16SC1);
    clutter.copyTo(f, f == 150);             // the room behind the markers' paper
    rng.fill(noise, cv::RNG::NORMAL, 0, 3);  // sensor noise
    cv::Mat noisy;
    cv::add(f, noise, noisy, cv::noArray(), CV_8U);
    out.write(noisy);
  }
  return p;
}

void BM_Decode(benchmark::State& state) {
  const tr::SceneVideo video = *tr::FindSceneVideo(Video(static_cast<int>(state.range(0))));
  std::size_t frames = 0;
  for (auto _ : state) {
    auto reader = tr::SceneVideoReader::Open(video);
    tr::VideoFrame f;
    while (*reader->Next(&f)) ++frames;
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Decode)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Track(benchmark::State& state) {
  const tr::SceneVideo video = *tr::FindSceneVideo(Video(static_cast<int>(state.range(0))));
  const tr::MarkerMap map = Wall();
  tr::TrackOptions options;
  options.smooth.enabled = state.range(1) != 0;
  tr::TrackStats stats, sum;
  std::size_t frames = 0, ok = 0;
  for (auto _ : state) {
    auto reader = tr::SceneVideoReader::Open(video);
    auto track = tr::TrackMarkers(*reader, map, Hd1080(), options, &stats);
    if (!track.ok()) {
      state.SkipWithError(track.status().message().c_str());
      return;
    }
    frames += stats.frames, ok += stats.ok;
    sum.decode_s += stats.decode_s, sum.detect_s += stats.detect_s, sum.pose_s += stats.pose_s;
    sum.smooth_s += stats.smooth_s;
  }
  const double work = sum.decode_s + sum.detect_s + sum.pose_s + sum.smooth_s;
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["ok"] = static_cast<double>(ok) / static_cast<double>(frames);
  state.counters["decode%"] = 100 * sum.decode_s / work;
  state.counters["markers%"] = 100 * sum.detect_s / work;
  state.counters["pose%"] = 100 * sum.pose_s / work;
  state.counters["smooth%"] = 100 * sum.smooth_s / work;
}
BENCHMARK(BM_Track)->Args({0, 1})->Args({0, 0})->Args({1, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_DetectOneFrame(benchmark::State& state) {
  const tr::CameraIntrinsics cam = Hd1080();
  std::vector<std::uint8_t> frame = tr::RenderMarkers(Wall(), cam, Walk()[kFrames / 2]);
  cv::Mat f(cam.height, cam.width, CV_8UC1, frame.data());
  Clutter(cam).copyTo(f, f == 150);
  const tr::GrayImage image{cam.width, cam.height, static_cast<std::size_t>(cam.width), frame.data()};
  std::size_t found = 0;
  for (auto _ : state) found = tr::DetectMarkers(image, "apriltag36h11")->size();
  state.counters["markers"] = static_cast<double>(found);
}
BENCHMARK(BM_DetectOneFrame)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
