#include "regard/fixations/angles.h"

#include <algorithm>

namespace regard::fixations {

namespace {

Duration MedianStep(const std::vector<Timestamp>& t) {
  std::vector<Duration> d;
  d.reserve(t.size());
  for (std::size_t i = 1; i < t.size(); ++i)
    if (t[i] > t[i - 1]) d.push_back(t[i] - t[i - 1]);
  if (d.empty()) return 0;
  auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return *mid;
}

bool IsBlink(SampleStatus s) { return s == SampleStatus::kBlink || s == SampleStatus::kClosed; }

}  // namespace

Result<GazeAngles> ComputeGazeAngles(const Recording& rec, const AngleOptions& o) {
  const GazeSamples& s = rec.samples;
  const std::string& file = rec.info.source_file;
  auto has_dirs = [&](Eye e) { return s.has(e) && s.eye(e).has(field::kDirection); };
  std::vector<Eye> eyes;
  switch (o.eyes) {
    case EyeChoice::kMean:
      if (has_dirs(Eye::kLeft)) eyes.push_back(Eye::kLeft);
      if (has_dirs(Eye::kRight)) eyes.push_back(Eye::kRight);
      if (eyes.empty() && has_dirs(Eye::kCombined)) eyes.push_back(Eye::kCombined);
      break;
    case EyeChoice::kLeft:
      eyes = {Eye::kLeft};
      break;
    case EyeChoice::kRight:
      eyes = {Eye::kRight};
      break;
    case EyeChoice::kCombined:
      eyes = {Eye::kCombined};
      break;
  }
  for (Eye e : eyes)
    if (!has_dirs(e))
      return InvalidArgument(file + ": the " + ToString(e) + " signal has no gaze directions");
  if (eyes.empty()) {
    std::string why = rec.info.plane == PlaneKind::kScreenPixels
                          ? " (screen pixels need the screen geometry: --screen or the mapping's screen)"
                          : "";
    return InvalidArgument(file + ": no gaze directions to classify" + why);
  }
  GazeAngles a;
  a.frame = o.frame.value_or(rec.head_poses.empty() ? GazeFrame::kHead : GazeFrame::kWorld);
  if (a.frame == GazeFrame::kWorld && rec.head_poses.empty())
    return InvalidArgument(file + ": gaze in the world frame needs head poses, and this recording has none");
  const std::vector<PoseSample> poses = SortedHeadPoses(rec);

  const std::size_t n = s.size();
  a.time = s.time();
  a.direction.assign(n, kNaN3f);
  a.status.assign(n, SampleStatus::kLoss);
  a.sample_period = MedianStep(a.time);
  for (std::size_t i = 0; i < n; ++i) {
    Vec3f sum(0.0f);
    int valid = 0;
    bool blink = false;
    SampleStatus first = SampleStatus::kNotRecorded;
    for (Eye e : eyes) {
      const EyeColumns& c = s.eye(e);
      const SampleStatus st = c.status[i];
      if (st == SampleStatus::kValid && IsFinite(c.direction[i])) {
        sum += c.direction[i];
        ++valid;
      } else {
        blink = blink || IsBlink(st);
        if (first == SampleStatus::kNotRecorded) first = st;
      }
    }
    if (valid == 0) {
      a.status[i] =
          blink ? SampleStatus::kBlink : (first == SampleStatus::kValid ? SampleStatus::kLoss : first);
      continue;
    }
    Vec3d d = glm::normalize(Vec3d(sum));
    if (a.frame == GazeFrame::kWorld) {
      auto pose = HeadPoseAt(poses, a.time[i]);
      if (!pose) {
        a.status[i] = SampleStatus::kOutOfRange;  // no head pose at this time
        continue;
      }
      d = pose->Rotate(d);
    }
    a.direction[i] = Vec3f(d);
    a.status[i] = SampleStatus::kValid;
  }
  if (o.vendor_blinks) {
    const TimeIndex index(a.time);
    for (const VendorEvent& e : rec.events) {
      if (e.kind != EventKind::kBlink) continue;
      index.ForEachIn(e.start, e.end, [&](std::size_t i) {
        a.status[i] = SampleStatus::kBlink;
        a.direction[i] = kNaN3f;
      });
    }
  }
  return a;
}

}  // namespace regard::fixations
