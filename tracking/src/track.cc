#include "regard/tracking/track.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>

#include "regard/core/files.h"

namespace regard::tracking {

std::string TrackOptions::Check() const {
  if (!IsMarkerFamily(family))
    return "family: unknown '" + family + "' (expected one of " + MarkerFamilyNames() + ")";
  if (std::string e = detect.Check(); !e.empty()) return "detect." + e;
  if (std::string e = pose.Check(); !e.empty()) return "pose." + e;
  if (!(ambiguity_window_s >= 0)) return "ambiguity_window_s: must be >= 0";
  if (!(ambiguity_margin_deg >= 0)) return "ambiguity_margin_deg: must be >= 0";
  if (std::string e = smooth.Check(); !e.empty()) return "smooth." + e;
  if (threads < 0) return "threads: must be >= 0";
  return "";
}

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// A decoded frame waiting for its marker search, and where its result goes.
struct Job {
  std::vector<std::uint8_t> pixels;
  int width = 0, height = 0;
  TrackedFrame* out = nullptr;
};

// A bounded queue of jobs between the decoder and the searchers.
class JobQueue {
 public:
  explicit JobQueue(std::size_t capacity) : capacity_(capacity) {}
  void Push(Job job) {
    std::unique_lock lock(m_);
    not_full_.wait(lock, [&] { return jobs_.size() < capacity_; });
    jobs_.push_back(std::move(job));
    not_empty_.notify_one();
  }
  // False once the queue is closed and empty.
  bool Pop(Job* job) {
    std::unique_lock lock(m_);
    not_empty_.wait(lock, [&] { return !jobs_.empty() || closed_; });
    if (jobs_.empty()) return false;
    *job = std::move(jobs_.front());
    jobs_.pop_front();
    not_full_.notify_one();
    return true;
  }
  void Close() {
    std::lock_guard lock(m_);
    closed_ = true;
    not_empty_.notify_all();
  }

 private:
  std::mutex m_;
  std::condition_variable not_full_, not_empty_;
  std::deque<Job> jobs_;
  std::size_t capacity_;
  bool closed_ = false;
};

// One frame's search and pose, timed into `detect_s` and `pose_s`.
void SearchFrame(const Job& job, const MarkerMap& map, const CameraIntrinsics& camera,
                 const TrackOptions& options, double* detect_s, double* pose_s) {
  const GrayImage image{job.width, job.height, static_cast<std::size_t>(job.width), job.pixels.data()};
  const Clock::time_point t0 = Clock::now();
  auto sightings = DetectMarkers(image, options.family, options.detect);  // options checked before
  const Clock::time_point t1 = Clock::now();
  *detect_s += std::chrono::duration<double>(t1 - t0).count();
  if (!sightings.ok()) return;
  job.out->seen = static_cast<int>(sightings->size());
  job.out->pose = EstimatePose(*sightings, options.family, map, camera, options.pose);
  job.out->single = job.out->pose.world_from_camera;
  for (const MarkerSighting& s : *sightings)
    if (map.Find(options.family, s.id)) job.out->sightings.push_back(s);
  *pose_s += Since(t1);
}

double AngleDeg(const Quatd& a, const Quatd& b) {
  const double d = std::min(1.0, std::abs(glm::dot(a, b)));
  return 2.0 * std::acos(d) * 180.0 / kPi;
}

}  // namespace

Result<std::vector<TrackedFrame>> TrackMarkers(SceneVideoReader& video, const MarkerMap& map,
                                               const CameraIntrinsics& camera, const TrackOptions& options,
                                               TrackStats* stats, const TrackProgress& progress) {
  if (std::string e = options.Check(); !e.empty()) return InvalidArgument("track markers: " + e);
  if (std::string e = camera.Check(); !e.empty()) return InvalidArgument("track markers: camera " + e);
  if (camera.width != video.width() || camera.height != video.height())
    return InvalidArgument("track markers: the camera's intrinsics are for " + std::to_string(camera.width) +
                           " x " + std::to_string(camera.height) + " pixels, the video is " +
                           std::to_string(video.width()) + " x " + std::to_string(video.height()));
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const std::size_t workers = static_cast<std::size_t>(options.threads > 0 ? options.threads : hw);
  std::deque<TrackedFrame> frames;  // elements stay in place as it grows: each job writes its own
  JobQueue queue(2 * workers);
  std::vector<double> detect_s(workers, 0), pose_s(workers, 0);
  std::vector<std::thread> threads;
  for (std::size_t w = 0; w < workers; ++w)
    threads.emplace_back([&, w] {
      Job job;
      while (queue.Pop(&job)) SearchFrame(job, map, camera, options, &detect_s[w], &pose_s[w]);
    });
  double decode_s = 0;
  Status failed;
  VideoFrame f;
  while (true) {
    const Clock::time_point t0 = Clock::now();
    auto more = video.Next(&f);
    if (!more.ok() || !*more) {
      if (!more.ok()) failed = more.status();
      break;
    }
    Job job;
    job.width = f.image.width, job.height = f.image.height;
    job.pixels.resize(static_cast<std::size_t>(f.image.width) * static_cast<std::size_t>(f.image.height));
    for (int y = 0; y < f.image.height; ++y)
      std::copy_n(f.image.pixels + static_cast<std::size_t>(y) * f.image.stride, f.image.width,
                  job.pixels.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(f.image.width));
    frames.push_back(TrackedFrame{});
    frames.back().index = f.index, frames.back().time = f.time;
    job.out = &frames.back();
    decode_s += Since(t0);
    queue.Push(std::move(job));
    if (progress && frames.size() % 30 == 0) progress(frames.size(), video.frame_count());
  }
  queue.Close();
  for (std::thread& t : threads) t.join();
  REGARD_RETURN_IF_ERROR(failed);
  std::vector<TrackedFrame> out(frames.begin(), frames.end());
  const std::size_t resolved = ResolveAmbiguities(&out, options);
  const Clock::time_point smooth_start = Clock::now();
  std::size_t smoothed = 0;
  if (options.smooth.enabled) {
    REGARD_ASSIGN_OR_RETURN(smoothed, SmoothTrack(&out, map, camera, options));
  }
  const double smooth_s = Since(smooth_start);
  if (progress) progress(out.size(), video.frame_count());
  if (stats) {
    *stats = TrackStats{};
    stats->frames = out.size();
    stats->resolved = resolved;
    for (const TrackedFrame& t : out) {
      stats->ok += t.pose.status == PoseStatus::kOk;
      stats->ambiguous += t.pose.status == PoseStatus::kAmbiguous;
      stats->rejected += t.pose.status == PoseStatus::kRejected;
      stats->no_markers += t.pose.status == PoseStatus::kNoMarkers;
    }
    stats->smoothed = smoothed;
    stats->decode_s = decode_s;
    stats->smooth_s = smooth_s;
    for (std::size_t w = 0; w < workers; ++w) stats->detect_s += detect_s[w], stats->pose_s += pose_s[w];
  }
  return out;
}

std::size_t ResolveAmbiguities(std::vector<TrackedFrame>* frames, const TrackOptions& options) {
  std::vector<TrackedFrame>& f = *frames;
  const Timestamp window = FromSeconds(options.ambiguity_window_s);
  // The nearest ok frame before and after each frame (indices; -1 none), from the frames as found,
  // so that a resolved frame does not vouch for the next.
  std::vector<std::ptrdiff_t> before(f.size(), -1), after(f.size(), -1);
  for (std::size_t i = 1; i < f.size(); ++i)
    before[i] = f[i - 1].pose.status == PoseStatus::kOk ? static_cast<std::ptrdiff_t>(i - 1) : before[i - 1];
  for (std::size_t i = f.size(); i-- > 1;)
    after[i - 1] = f[i].pose.status == PoseStatus::kOk ? static_cast<std::ptrdiff_t>(i) : after[i];
  std::size_t resolved = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    FramePose& p = f[i].pose;
    if (p.status != PoseStatus::kAmbiguous) continue;
    std::optional<std::size_t> near;
    Timestamp gap = window + 1;
    for (const std::ptrdiff_t j : {before[i], after[i]}) {
      if (j < 0) continue;
      const Timestamp d = std::abs(f[static_cast<std::size_t>(j)].time - f[i].time);
      if (d < gap) gap = d, near = static_cast<std::size_t>(j);
    }
    if (!near) continue;
    const Quatd& r = f[*near].pose.world_from_camera.rotation;
    const double best = AngleDeg(p.world_from_camera.rotation, r),
                 other = AngleDeg(p.alternative.rotation, r);
    if (std::abs(best - other) < options.ambiguity_margin_deg) continue;
    if (other < best) std::swap(p.world_from_camera, p.alternative);
    p.status = PoseStatus::kOk;
    f[i].resolved = true;
    ++resolved;
  }
  return resolved;
}

std::vector<PoseSample> HeadPoses(const std::vector<TrackedFrame>& frames) {
  const Rigid3d camera_from_head = HeadFromCamera().Inverse();
  std::vector<PoseSample> out;
  for (const TrackedFrame& f : frames)
    if (f.pose.status == PoseStatus::kOk)
      out.push_back({f.time, f.pose.world_from_camera * camera_from_head});
  return out;
}

namespace {
void AppendPose(const Rigid3d& p, std::string* out) {
  for (double v : {p.translation.x, p.translation.y, p.translation.z, p.rotation.x, p.rotation.y,
                   p.rotation.z, p.rotation.w})
    out->append(1, ',').append(ExactText(v));
}
}  // namespace

std::string HeadPoseFileText(const std::vector<TrackedFrame>& frames) {
  std::string out = "time_ns,node,px,py,pz,qx,qy,qz,qw\n";
  for (const PoseSample& p : HeadPoses(frames)) {
    out += std::to_string(p.time) + ",head";
    AppendPose(p.world_from_head, &out);
    out += '\n';
  }
  return out;
}

std::string FramesCsvText(const std::vector<TrackedFrame>& frames) {
  const Rigid3d camera_from_head = HeadFromCamera().Inverse();
  std::string out = "frame,time_ns,status,markers,seen,rms_px,smoothed,resolved,px,py,pz,qx,qy,qz,qw\n";
  char rms[32];
  for (const TrackedFrame& f : frames) {
    std::snprintf(rms, sizeof rms, "%.3f", f.pose.rms_px);
    out += std::to_string(f.index) + "," + std::to_string(f.time) + "," + ToString(f.pose.status) + "," +
           std::to_string(f.pose.markers) + "," + std::to_string(f.seen) + "," +
           (f.pose.status == PoseStatus::kNoMarkers ? std::string() : std::string(rms)) + "," +
           (f.smoothed ? "1" : "0") + "," + (f.resolved ? "1" : "0");
    if (f.pose.status == PoseStatus::kOk)
      AppendPose(f.pose.world_from_camera * camera_from_head, &out);
    else
      out += ",,,,,,,";
    out += '\n';
  }
  return out;
}

}  // namespace regard::tracking
