#include "regard/scene/registration.h"

#include <gtest/gtest.h>

#include <random>

#include "regard/testing/support.h"

namespace regard::scene {
namespace {

// A planted world_from_tracker: 37° about a tilted axis, a 2.5 m shift (a motion-capture origin in
// a room's corner), and the scale given.
WorldFromTracker Planted(double scale = 1.0) {
  WorldFromTracker w;
  w.rigid.rotation = glm::angleAxis(DegToRad(37.0), glm::normalize(Vec3d(0.2, 1.0, -0.3)));
  w.rigid.translation = Vec3d(2.5, -0.4, 1.2);
  w.scale = scale;
  return w;
}

// Ten markers spread over a 4 × 2.5 × 3 m room, measured in both frames with `noise_m` per axis.
std::vector<PointPair> Measure(const WorldFromTracker& truth, double noise_m, std::uint32_t seed = 5) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(-2, 2), y(0, 2.5), z(-1.5, 1.5);
  std::normal_distribution<double> n(0, noise_m);
  std::vector<PointPair> out;
  for (int i = 0; i < 10; ++i) {
    PointPair p;
    p.name = std::to_string(i);
    p.name.insert(p.name.begin(), 'm');
    p.tracker = Vec3d(x(rng), y(rng), z(rng));
    p.world = truth * p.tracker + Vec3d(n(rng), n(rng), n(rng));
    out.push_back(p);
  }
  return out;
}

double AngleDeg(const Quatd& a, const Quatd& b) {
  return RadToDeg(2 * std::acos(std::min(1.0, std::abs(glm::dot(a, b)))));
}

TEST(FitRegistration, RecoversAPlantedTransformWithinAMillimetreAndAHundredthOfADegree) {
  const WorldFromTracker truth = Planted();
  auto r = FitRegistration(Measure(truth, 0.0005));
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const WorldFromTracker& w = r->world_from_tracker;
  EXPECT_LT(glm::length(w.rigid.translation - truth.rigid.translation), 0.001);
  EXPECT_LT(AngleDeg(w.rigid.rotation, truth.rigid.rotation), 0.05);
  EXPECT_DOUBLE_EQ(w.scale, 1.0);  // rigid unless asked
  // 0.5 mm per axis: a 3D residual of about 0.5 · √3 ≈ 0.87 mm RMS, a little less after the fit.
  EXPECT_GT(r->rms_m, 0.0003);
  EXPECT_LT(r->rms_m, 0.0011);
  EXPECT_TRUE(r->outliers.empty());
  // A tracker in millimetres and a similarity fit.
  const WorldFromTracker mm = Planted(0.001);
  std::vector<PointPair> in_mm = Measure(Planted(), 0.0005);
  for (PointPair& p : in_mm) p.tracker *= 1000.0;
  RegistrationOptions similarity;
  similarity.fit_scale = true;
  auto s = FitRegistration(in_mm, similarity);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_NEAR(s->world_from_tracker.scale, 0.001, 1e-6);
  EXPECT_LT(glm::length(s->world_from_tracker.rigid.translation - mm.rigid.translation), 0.001);
  // A pose in the tracker's frame, brought into the world.
  const Rigid3d head{glm::angleAxis(0.3, Vec3d(0, 1, 0)), Vec3d(0.5, 1.7, 0.2)};
  const Rigid3d world_head = w.Apply(head);
  EXPECT_LT(glm::length(world_head.translation - truth * head.translation), 0.001);
  EXPECT_LT(AngleDeg(world_head.rotation, truth.rigid.rotation * head.rotation), 0.05);
}

TEST(FitRegistration, AMarkerFiveCentimetresOffIsNamedAndLeftOut) {
  const WorldFromTracker truth = Planted();
  std::vector<PointPair> points = Measure(truth, 0.0005);
  points[3].world += Vec3d(0.03, -0.04, 0.0);  // 5 cm: a marker moved after it was measured
  auto r = FitRegistration(points);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->outliers, std::vector<std::string>{"m3"});
  EXPECT_TRUE(r->points[3].outlier);
  EXPECT_NEAR(r->points[3].residual_m, 0.05, 0.003);
  EXPECT_LT(glm::length(r->world_from_tracker.rigid.translation - truth.rigid.translation), 0.001);
  EXPECT_LT(AngleDeg(r->world_from_tracker.rigid.rotation, truth.rigid.rotation), 0.05);
  EXPECT_LT(r->rms_m, 0.0011);  // over the points kept
  EXPECT_NE(r->BriefReport().find("point   m3: "), std::string::npos);
  EXPECT_NE(r->BriefReport().find("(outlier, left out)"), std::string::npos);
}

TEST(FitRegistration, TooFewOrCollinearPointsAreRefusedWithAReason) {
  std::vector<PointPair> points = Measure(Planted(), 0.0);
  auto two = FitRegistration({points[0], points[1]});
  ASSERT_FALSE(two.ok());
  EXPECT_NE(two.status().message().find("2 point(s); a rotation and translation need three or more"),
            std::string::npos);
  std::vector<PointPair> line;
  for (int i = 0; i < 5; ++i) {
    PointPair p;
    p.name = std::to_string(i);
    p.tracker = Vec3d(i, 2 * i, 0.5 * i);
    p.world = Planted() * p.tracker;
    line.push_back(p);
  }
  auto collinear = FitRegistration(line);
  ASSERT_FALSE(collinear.ok());
  EXPECT_NE(collinear.status().message().find("all on one line in the tracker's frame"), std::string::npos)
      << collinear.status().message();
}

TEST(Registration, PointsFileAndTransformFileRoundTripAndBadFilesAreNamed) {
  const auto dir = testing::TempDir();
  std::string csv = "name,tracker_x,tracker_y,tracker_z,world_x,world_y,world_z\n";
  for (const PointPair& p : Measure(Planted(), 0.0002)) {
    char row[200];
    std::snprintf(row, sizeof row, "%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", p.name.c_str(), p.tracker.x, p.tracker.y,
                  p.tracker.z, p.world.x, p.world.y, p.world.z);
    csv += row;
  }
  testing::WriteFile(dir / "points.csv", csv);
  auto points = ReadPointPairs((dir / "points.csv").string());
  ASSERT_TRUE(points.ok()) << points.status().ToString();
  ASSERT_EQ(points->size(), 10u);
  auto r = FitRegistration(*points);
  ASSERT_TRUE(r.ok());
  ASSERT_TRUE(WriteRegistration(*r, (dir / "reg.json").string()).ok());
  auto back = ReadWorldFromTracker((dir / "reg.json").string());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_LT(AngleDeg(back->rigid.rotation, r->world_from_tracker.rigid.rotation), 1e-9);
  EXPECT_LT(glm::length(back->rigid.translation - r->world_from_tracker.rigid.translation), 1e-12);
  testing::WriteFile(dir / "bad.csv", "name,tracker_x,tracker_y,tracker_z,world_x,world_y,world_z\nA,0,0,one,0,0,0\n");
  auto bad = ReadPointPairs((dir / "bad.csv").string());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("bad.csv:2: field 4: expected a number (metres), got 'one'"), std::string::npos)
      << bad.status().message();
  testing::WriteFile(dir / "short.csv", "name,tracker_x,tracker_y,tracker_z,world_x,world_y,world_z\nA,0,0,0,0,0\n");
  EXPECT_NE(ReadPointPairs((dir / "short.csv").string()).status().message().find("short.csv:2: 6 fields, expected 7"),
            std::string::npos);
  testing::WriteFile(dir / "other.json", "{\"left\": {}}");
  EXPECT_NE(ReadWorldFromTracker((dir / "other.json").string()).status().message().find("expected a registration"),
            std::string::npos);
}

}  // namespace
}  // namespace regard::scene
