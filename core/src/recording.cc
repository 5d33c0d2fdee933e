#include "regard/core/recording.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace regard {

const char* ToString(Eye eye) {
  switch (eye) {
    case Eye::kLeft:
      return "left";
    case Eye::kRight:
      return "right";
    case Eye::kCombined:
      return "combined";
  }
  return "?";
}

const char* ToString(SampleStatus s) {
  switch (s) {
    case SampleStatus::kValid:
      return "valid";
    case SampleStatus::kNotRecorded:
      return "not recorded";
    case SampleStatus::kLoss:
      return "loss";
    case SampleStatus::kBlink:
      return "blink";
    case SampleStatus::kClosed:
      return "closed";
    case SampleStatus::kLowConfidence:
      return "low confidence";
    case SampleStatus::kOutOfRange:
      return "out of range";
    case SampleStatus::kNotWorn:
      return "not worn";
    case SampleStatus::kVendorInvalid:
      return "vendor invalid";
  }
  return "?";
}

const char* ToString(EventKind k) {
  switch (k) {
    case EventKind::kFixation:
      return "fixation";
    case EventKind::kSaccade:
      return "saccade";
    case EventKind::kBlink:
      return "blink";
    case EventKind::kPursuit:
      return "pursuit";
    case EventKind::kPso:
      return "pso";
  }
  return "?";
}

const char* ToString(PlaneKind k) {
  switch (k) {
    case PlaneKind::kNone:
      return "none";
    case PlaneKind::kScreenPixels:
      return "screen pixels";
    case PlaneKind::kSceneImageNormalized:
      return "scene image (normalized)";
    case PlaneKind::kSceneImagePixels:
      return "scene image (pixels)";
    case PlaneKind::kDegrees:
      return "degrees (azimuth, elevation)";
  }
  return "?";
}

Vec3f AzimuthElevationToDirection(double azimuth_deg, double elevation_deg) {
  const double a = DegToRad(azimuth_deg), e = DegToRad(elevation_deg);
  return Vec3f(Vec3d(std::sin(a) * std::cos(e), std::sin(e), -std::cos(a) * std::cos(e)));
}

Vec3f ScreenPixelToDirection(const ScreenGeometry& screen, Vec2f pixel) {
  const double x = (pixel.x - 0.5 * screen.width_px) * (screen.width_m / screen.width_px);
  const double y = (0.5 * screen.height_px - pixel.y) * (screen.height_m / screen.height_px);
  return Vec3f(glm::normalize(Vec3d(x, y, -screen.distance_m)));
}

}  // namespace regard

#include "regard/core/viewing_event.h"

namespace regard {

const char* ToString(GazeFrame f) { return f == GazeFrame::kHead ? "head" : "world"; }

namespace {
// Every PorStatus with its name, in the enum's order.
constexpr std::pair<PorStatus, const char*> kPorStatusNames[] = {
    {PorStatus::kNone, ""},
    {PorStatus::kRaycast, "raycast"},
    {PorStatus::kHybrid, "hybrid"},
    {PorStatus::kVergence, "vergence"},
    {PorStatus::kNoHit, "no hit"},
    {PorStatus::kBackFace, "back face"},
    {PorStatus::kNoHeadPose, "no head pose"},
    {PorStatus::kNoGazeRay, "no gaze ray"},
    {PorStatus::kNeedsBothEyes, "needs both eyes"},
    {PorStatus::kInvalid, "invalid"},
    {PorStatus::kParallel, "parallel"},
    {PorStatus::kDivergent, "divergent"},
    {PorStatus::kBehind, "behind"},
    {PorStatus::kTooFar, "too far"},
};
}  // namespace

const char* ToString(PorStatus s) {
  for (const auto& [status, name] : kPorStatusNames)
    if (status == s) return name;
  return "?";
}

bool ParsePorStatus(std::string_view name, PorStatus* out) {
  for (const auto& [status, n] : kPorStatusNames)
    if (name == n) return *out = status, true;
  return false;
}

std::string PorStatusNames() {
  std::string out;
  for (const auto& [status, name] : kPorStatusNames)
    if (status != PorStatus::kNone) out += (out.empty() ? "" : ", ") + std::string(name);
  return out;
}

std::optional<Rigid3d> HeadPoseAt(const std::vector<PoseSample>& poses, Timestamp t, Duration max_gap) {
  if (poses.empty() || t < poses.front().time || t > poses.back().time) return std::nullopt;
  auto it = std::lower_bound(poses.begin(), poses.end(), t,
                             [](const PoseSample& p, Timestamp x) { return p.time < x; });
  if (it->time == t) return it->world_from_head;
  const PoseSample& b = *it;
  const PoseSample& a = *(it - 1);
  if (b.time - a.time > max_gap) return std::nullopt;
  const double u = static_cast<double>(t - a.time) / static_cast<double>(b.time - a.time);
  return Interpolate(a.world_from_head, b.world_from_head, u);
}

std::vector<PoseSample> SortedHeadPoses(const Recording& rec) {
  std::vector<PoseSample> poses = rec.head_poses;
  std::stable_sort(poses.begin(), poses.end(),
                   [](const PoseSample& x, const PoseSample& y) { return x.time < y.time; });
  return poses;
}

}  // namespace regard
