// regard's vergence point against the vendors' own 3D gaze points, and world gaze rays of a VR
// recording against a 360° video sphere (docs/accuracy.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "regard/fixations/detect.h"
#include "regard/gaze/por.h"
#include "regard/gaze/vergence.h"
#include "regard/ingest/ingest.h"
#include "regard/scene/shapes.h"
#include "regard/testing/support.h"

namespace regard::gaze {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

struct Comparison {
  std::size_t both = 0, ok = 0;  // samples with both eyes and a vendor point; of those, vergence ok
  double median_angle_deg = kNaN, median_depth_diff_m = kNaN, median_abs_depth_diff_m = kNaN;
  double median_vendor_depth_m = kNaN;
};

// Per sample: regard's projection-method vergence point from the per-eye rays against the vendor's
// point, both in the head frame: the angle between them seen from the head frame's origin (the
// scene camera, where both vendors put their 3D gaze point's origin) and the depth difference.
Comparison Compare(const Recording& rec) {
  const GazeSamples& s = rec.samples;
  Comparison c;
  std::vector<double> angle, diff, abs_diff, depth;
  VergenceOptions o;
  o.max_depth_m = 1e3;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const GazeSample g = s[i];
    const EyeSample &l = g.eye(Eye::kLeft), &r = g.eye(Eye::kRight);
    if (l.status != SampleStatus::kValid || r.status != SampleStatus::kValid || !IsFinite(g.point_of_regard))
      continue;
    ++c.both;
    const VergenceEstimate v =
        Vergence(Vec3d(l.origin), Vec3d(l.direction), Vec3d(r.origin), Vec3d(r.direction), o);
    if (!v.ok()) continue;
    ++c.ok;
    const Vec3d por(g.point_of_regard);
    angle.push_back(RadToDeg(AngleBetween(v.point, por)));
    diff.push_back(glm::length(v.point) - glm::length(por));
    abs_diff.push_back(std::abs(diff.back()));
    depth.push_back(glm::length(por));
  }
  c.median_angle_deg = Median(angle);
  c.median_depth_diff_m = Median(diff);
  c.median_abs_depth_diff_m = Median(abs_diff);
  c.median_vendor_depth_m = Median(depth);
  return c;
}

void Print(const char* what, const Comparison& c) {
  std::printf(
      "%s: %zu samples with both eyes and a vendor point, vergence ok on %zu (%.1f %%); median angle %.3f "
      "deg, "
      "median depth difference %+.3f m (|.| %.3f m) at a median vendor depth of %.3f m\n",
      what, c.both, c.ok, 100.0 * static_cast<double>(c.ok) / static_cast<double>(c.both), c.median_angle_deg,
      c.median_depth_diff_m, c.median_abs_depth_diff_m, c.median_vendor_depth_m);
}

TEST(VendorPoints, PupilGazePoint3dIsReproduced) {
  REGARD_DATA_OR_SKIP(path, "pupil-core-tutorials/tutorial10_export/gaze_positions.csv");
  auto rec = ingest::ReadRecording(path.string());
  ASSERT_TRUE(rec.ok()) << rec.status().message();
  const Comparison c = Compare(*rec);
  Print("Pupil Core tutorial10", c);
  ASSERT_GT(c.both, 1000u);
  // Pupil's gaze_point_3d is its own nearest point of the two gaze normals: regard agrees closely.
  EXPECT_GT(c.ok, c.both * 99 / 100);
  EXPECT_LT(c.median_angle_deg, 0.01);
  EXPECT_LT(c.median_abs_depth_diff_m, 0.001);
}

TEST(VendorPoints, TobiiGlasses2Gp3) {
  REGARD_DATA_OR_SKIP(dir,
                      "tobii-glasses2-glassesviewer-demo/demo_data/projects/raoscyb/recordings/gzz7stc/"
                      "segments/1/livedata.json.gz");
  auto rec = ingest::ReadRecording(dir.string());
  ASSERT_TRUE(rec.ok()) << rec.status().message();
  const Comparison c = Compare(*rec);
  Print("Tobii Pro Glasses 2 demo", c);
  ASSERT_GT(c.both, 800u);
  // The directions agree to a tenth of a degree; Tobii's gp3 lies nearer than the rays' own
  // vergence point (0.26 m at a median 1.4 m, measured) and exists where the rays diverge
  // (22 % of the samples), so Tobii filters or models depth beyond plain vergence.
  EXPECT_LT(c.median_angle_deg, 0.2);
  EXPECT_GT(c.ok, c.both * 7 / 10);
  EXPECT_LT(c.median_abs_depth_diff_m, 0.35);
}

TEST(WorldRays, HtcVive360TrialHitsTheVideoSphere) {
  // A 360° video is a sphere around the viewer: every valid sample's world gaze ray, from the eyes
  // at the head pose, must hit a 10 m sphere centred on the mean head position.
  REGARD_DATA_OR_SKIP(path, "eyedentify3d/HTC_Vive_Pro/TESTNA01_360VR_Fist3.csv");
  auto rec = ingest::ReadRecording(path.string());
  ASSERT_TRUE(rec.ok()) << rec.status().message();
  ASSERT_FALSE(rec->head_poses.empty());
  Vec3d centre(0.0);
  for (const PoseSample& p : rec->head_poses) centre += p.world_from_head.translation;
  centre /= static_cast<double>(rec->head_poses.size());
  scene::Scene sphere;
  scene::AddNode(&sphere, scene::UvSphere(10.0, 96, 48, /*inward=*/true), "video", centre);
  auto rc = scene::RayCaster::Create(sphere);
  ASSERT_TRUE(rc.ok());
  fixations::AngleOptions ao;
  ao.frame = GazeFrame::kHead;
  auto angles = fixations::ComputeGazeAngles(*rec, ao);
  ASSERT_TRUE(angles.ok());
  std::vector<ViewingEvent> events = fixations::Dwell(*angles, *rec).events;
  SceneView view{&sphere, nullptr, &*rc, {}};
  const PorSummary sum = LocateEvents(&events, &view, PorOptions{});
  std::size_t valid = 0;
  for (std::size_t i = 0; i < angles->size(); ++i) valid += angles->valid(i);
  std::printf(
      "HTC Vive 360 trial: %zu valid samples, %zu events, %zu located on the sphere (%.1f %%), %zu without "
      "head pose\n",
      valid, sum.events, sum.on_object,
      100.0 * static_cast<double>(sum.on_object) / static_cast<double>(valid), sum.no_head_pose);
  ASSERT_GT(valid, 1000u);
  EXPECT_EQ(sum.events, valid);
  EXPECT_EQ(sum.on_object, valid - sum.no_head_pose);
  EXPECT_EQ(sum.no_head_pose, 0u);
  // Hits lie on the tessellated sphere (96 × 48 quads): between its facets' nearest points,
  // 10 m · cos²(π/96), and its vertices at 10 m from the centre.
  const double inner = 10.0 * std::cos(kPi / 96) * std::cos(kPi / 96);
  for (const ViewingEvent& e : events) {
    if (e.point_of_regard) {
      const double r = glm::distance(*e.point_of_regard, centre);
      ASSERT_GE(r, inner - 1e-4);
      ASSERT_LE(r, 10.0 + 1e-4);
    }
  }
}

}  // namespace
}  // namespace regard::gaze
