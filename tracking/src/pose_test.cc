#include "regard/tracking/pose.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <set>

#include "regard/core/random.h"
#include "test_frames.h"

namespace regard::tracking {
namespace {

using test_frames::CameraAt;
using test_frames::Hd720;
using test_frames::MarkerRoom;
using test_frames::Render;
using test_frames::View;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}
double AngleDeg(const Quatd& a, const Quatd& b) {
  return RadToDeg(2 * std::acos(std::min(1.0, std::abs(glm::dot(a, b)))));
}

TEST(Camera, ChecksItsFieldsAndProjectsThroughItsLens) {
  CameraIntrinsics c = Hd720();
  EXPECT_EQ(c.Check(), "");
  // The principal point's ray lands on the principal point; one 10 % off axis at fx · 0.1.
  const Vec2d centre = Project(c, Vec3d(0, 0, 2));
  EXPECT_NEAR(centre.x, 639.5, 1e-9);
  EXPECT_NEAR(centre.y, 359.5, 1e-9);
  EXPECT_NEAR(Project(c, Vec3d(0.2, -0.1, 2)).x, 639.5 + 90, 1e-9);
  EXPECT_NEAR(Project(c, Vec3d(0.2, -0.1, 2)).y, 359.5 - 45, 1e-9);
  // Barrel distortion pulls an off-axis point toward the centre: x_d = x (1 + k1 r²).
  c.distortion = {-0.2, 0, 0, 0};
  const double x = 0.1, r2 = 0.1 * 0.1 + 0.05 * 0.05;
  EXPECT_NEAR(Project(c, Vec3d(0.2, 0.1, 2)).x, 639.5 + 900 * x * (1 - 0.2 * r2), 1e-9);
  c.distortion = {-0.2, 0, 0};
  EXPECT_NE(c.Check().find("distortion: the radial-tangential model takes 4, 5 or 8"), std::string::npos);
  c.distortion.clear();
  c.fx = 0;
  EXPECT_EQ(c.Check().substr(0, 7), "fx, fy:");
  // regard's head frame looks along −Z with +Y up; the camera's along +Z with +Y down.
  EXPECT_NEAR(glm::distance(HeadFromCamera() * Vec3d(0, 0, 1), Vec3d(0, 0, -1)), 0, 1e-12);
  EXPECT_NEAR(glm::distance(HeadFromCamera() * Vec3d(0, 1, 0), Vec3d(0, -1, 0)), 0, 1e-12);
}

TEST(Markers, EveryMarkerInViewIsFoundWithItsCornersWithinAThirdOfAPixel) {
  const scene::Scene room = MarkerRoom();
  const MarkerMap map = *MarkerMapFromScene(room);
  const CameraIntrinsics cam = Hd720();
  const Rigid3d pose = CameraAt(Vec3d(0.1, 1.6, 0.3), 8, -3);
  const std::vector<std::uint8_t> frame = Render(map, cam, pose);
  auto seen = DetectMarkers(View(frame, cam), "apriltag36h11");
  ASSERT_TRUE(seen.ok()) << seen.status().message();
  std::set<int> ids;
  double worst = 0;
  const Rigid3d camera_from_world = pose.Inverse();
  for (const MarkerSighting& s : *seen) {
    ids.insert(s.id);
    const Marker* m = map.Find("apriltag36h11", s.id);
    ASSERT_NE(m, nullptr) << s.id;
    for (std::size_t k = 0; k < 4; ++k)
      worst = std::max(worst, glm::distance(s.corners[k], Project(cam, camera_from_world * m->corners[k])));
  }
  // Ids 0–5 on the far wall and 6 on the left wall are in view; 7, nearer on the left wall, lies
  // outside the 71° view at this yaw.
  EXPECT_EQ(ids, (std::set<int>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_LT(worst, 0.35);
  std::printf("corners: largest error %.3f px\n", worst);
  // Another family finds nothing on the same frame; an unknown one is an error.
  EXPECT_TRUE(DetectMarkers(View(frame, cam), "aruco4x4_50")->empty());
  EXPECT_FALSE(DetectMarkers(View(frame, cam), "qr").ok());
  EXPECT_FALSE(DrawMarker("apriltag36h11", 587, 80).ok());  // the family's ids end at 586
}

TEST(Pose, FromTheMarkersInViewTheCameraIsWhereItWasWithinMillimetres) {
  // 24 head poses 3–4 m from the far wall, turned up to ±20° and tilted up to ±8°: the pose from
  // every marker in view (15 cm, 35–45 pixels wide) against the planted one, frame by frame (no
  // smoothing over a track). Measured: median 3.3 mm and 0.049°, worst 7.2 mm and 0.11°; corners
  // fit to 0.21 px RMS at most.
  const scene::Scene room = MarkerRoom();
  const MarkerMap map = *MarkerMapFromScene(room);
  const CameraIntrinsics cam = Hd720();
  std::mt19937_64 rng(7);
  std::vector<double> position_mm, rotation_deg;
  int ok = 0;
  for (int i = 0; i < 24; ++i) {
    const Vec3d at(Uniform(rng, -0.5, 0.5), Uniform(rng, 1.4, 1.8), Uniform(rng, -0.5, 0.5));
    const Rigid3d truth = CameraAt(at, Uniform(rng, -20, 20), Uniform(rng, -8, 8));
    const std::vector<std::uint8_t> frame = Render(map, cam, truth);
    auto seen = DetectMarkers(View(frame, cam), "apriltag36h11");
    ASSERT_TRUE(seen.ok());
    const FramePose p = EstimatePose(*seen, "apriltag36h11", map, cam);
    if (p.status != PoseStatus::kOk) continue;
    ++ok;
    EXPECT_GE(p.markers, 2);
    EXPECT_LT(p.rms_px, 0.3);
    position_mm.push_back(1000 * glm::distance(p.world_from_camera.translation, truth.translation));
    rotation_deg.push_back(AngleDeg(p.world_from_camera.rotation, truth.rotation));
  }
  std::sort(position_mm.begin(), position_mm.end());
  std::sort(rotation_deg.begin(), rotation_deg.end());
  std::printf("%d of 24 ok; position median %.2f mm, worst %.2f mm; rotation median %.4f°, worst %.4f°\n", ok,
              Median(position_mm), position_mm.empty() ? 0 : position_mm.back(), Median(rotation_deg),
              rotation_deg.empty() ? 0 : rotation_deg.back());
  EXPECT_EQ(ok, 24);
  EXPECT_LT(Median(position_mm), 5.0);
  EXPECT_LT(Median(rotation_deg), 0.08);
  EXPECT_LT(position_mm.back(), 12.0);
  EXPECT_LT(rotation_deg.back(), 0.2);
}

// A fisheye lens (OpenCV's equidistant model, a wide scene camera): the corners undistorted through
// it give the pose as the pinhole does. The frames warp each marker's inside by a homography between
// its corners, which the fisheye bends a little: corners land right, the code cells nearly so.
TEST(Pose, AFisheyeLensGivesThePoseToo) {
  const MarkerMap map = *MarkerMapFromScene(MarkerRoom());
  CameraIntrinsics cam = Hd720();
  cam.model = LensModel::kFisheye;
  cam.fx = cam.fy = 700;
  cam.distortion = {0.05, -0.02, 0.01, -0.003};
  ASSERT_EQ(cam.Check(), "");
  int ok = 0;
  double worst_mm = 0;
  for (const double yaw : {-15.0, 0.0, 15.0}) {
    const Rigid3d truth = CameraAt(Vec3d(0.1, 1.6, 0.2), yaw, 2);
    const std::vector<std::uint8_t> frame = Render(map, cam, truth);
    auto seen = DetectMarkers(View(frame, cam), "apriltag36h11");
    ASSERT_TRUE(seen.ok());
    const FramePose p = EstimatePose(*seen, "apriltag36h11", map, cam);
    if (p.status != PoseStatus::kOk) continue;
    ++ok;
    worst_mm = std::max(worst_mm, 1000 * glm::distance(p.world_from_camera.translation, truth.translation));
    EXPECT_LT(AngleDeg(p.world_from_camera.rotation, truth.rotation), 0.3) << yaw;
  }
  std::printf("fisheye: %d of 3 ok, position worst %.2f mm\n", ok, worst_mm);
  EXPECT_EQ(ok, 3);
  EXPECT_LT(worst_mm, 20.0);
}

TEST(Pose, OneMarkerFacedSquarelyIsAmbiguousAndNoMarkerGivesNoPose) {
  // Only marker 1 in the map, the camera straight in front of it: its two mirror-image poses fit
  // the corners about as well, so the frame says so rather than pick one.
  const scene::Scene room = MarkerRoom(0.15);
  MarkerMap one = *MarkerMapFromScene(room);
  std::erase_if(one.markers, [](const Marker& m) { return m.id != 1; });
  const CameraIntrinsics cam = Hd720();
  const Rigid3d truth = CameraAt(Vec3d(0, 1.3, -1.5), 0, 0);
  const std::vector<std::uint8_t> frame = Render(one, cam, truth);
  auto seen = DetectMarkers(View(frame, cam), "apriltag36h11");
  ASSERT_TRUE(seen.ok());
  ASSERT_EQ(seen->size(), 1u);
  const FramePose p = EstimatePose(*seen, "apriltag36h11", one, cam);
  EXPECT_EQ(p.status, PoseStatus::kAmbiguous) << ToString(p.status) << " rms " << p.rms_px;
  EXPECT_EQ(p.markers, 1);
  // Seen at a slant (40° to one side), the mirror pose no longer fits: ok, and close to the truth.
  const Rigid3d slanted = CameraAt(Vec3d(-1.0, 1.3, -2.3), -40, 0);
  const std::vector<std::uint8_t> side = Render(one, cam, slanted);
  auto seen_side = DetectMarkers(View(side, cam), "apriltag36h11");
  ASSERT_TRUE(seen_side.ok());
  ASSERT_EQ(seen_side->size(), 1u);
  const FramePose q = EstimatePose(*seen_side, "apriltag36h11", one, cam);
  EXPECT_EQ(q.status, PoseStatus::kOk) << ToString(q.status);
  EXPECT_LT(glm::distance(q.world_from_camera.translation, slanted.translation), 0.02);
  // Markers the map does not hold count for nothing: no pose, none invented.
  MarkerMap other = one;
  other.markers[0].id = 40;
  const FramePose none = EstimatePose(*seen, "apriltag36h11", other, cam);
  EXPECT_EQ(none.status, PoseStatus::kNoMarkers);
  EXPECT_EQ(none.markers, 0);
}

TEST(Pose, CornersThatFitNoPoseAreRejected) {
  const scene::Scene room = MarkerRoom();
  const MarkerMap map = *MarkerMapFromScene(room);
  const CameraIntrinsics cam = Hd720();
  const Rigid3d truth = CameraAt(Vec3d(0, 1.6, 0), 0, 0);
  const std::vector<std::uint8_t> frame = Render(map, cam, truth);
  auto seen = DetectMarkers(View(frame, cam), "apriltag36h11");
  ASSERT_TRUE(seen.ok());
  ASSERT_GE(seen->size(), 4u);
  // A marker moved on the wall since the map was made: its corners disagree with the others by 25 px.
  std::vector<MarkerSighting> moved = *seen;
  for (Vec2d& c : moved[0].corners) c += Vec2d(25, 0);
  EXPECT_EQ(EstimatePose(*seen, "apriltag36h11", map, cam).status, PoseStatus::kOk);
  const FramePose p = EstimatePose(moved, "apriltag36h11", map, cam);
  EXPECT_EQ(p.status, PoseStatus::kRejected) << p.rms_px;
  EXPECT_GT(p.rms_px, 2.0);
}

}  // namespace
}  // namespace regard::tracking
