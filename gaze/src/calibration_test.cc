#include "regard/gaze/calibration.h"

#include <gtest/gtest.h>

#include <random>

#include "regard/testing/support.h"

namespace regard::gaze {
namespace {

constexpr double kIpd = 0.063;
const Vec3d kNominal[2] = {Vec3d(-kIpd / 2, 0, 0), Vec3d(kIpd / 2, 0, 0)};

struct Truth {
  Quatd rotation[2];  // what the fit must find: true direction = rotation · recorded direction
  Vec3d offset[2];    // true origin = recorded origin + offset
};

Truth Planted() {
  Truth t;
  // 2° yaw and 1° pitch per eye (opposite yaw for the right eye), and 4 mm position errors.
  t.rotation[0] = glm::angleAxis(DegToRad(2), Vec3d(0, 1, 0)) * glm::angleAxis(DegToRad(1), Vec3d(1, 0, 0));
  t.rotation[1] = glm::angleAxis(DegToRad(-2), Vec3d(0, 1, 0)) * glm::angleAxis(DegToRad(1), Vec3d(1, 0, 0));
  t.offset[0] = Vec3d(0.004, 0, 0);
  t.offset[1] = Vec3d(0, 0.0024, 0.0032);
  return t;
}

// Targets on a 3×3 grid (±15°) at each depth, fixated 300 ms each at 100 Hz, plus held-out ones;
// the recorded rays carry the planted errors and `noise_deg` per axis.
struct Session {
  Recording rec;
  std::vector<CalibrationTarget> targets;
};

Session Record(const Truth& truth, const std::vector<double>& depths, double noise_deg,
               const std::vector<Vec3d>& held_out = {}, double spread_deg = 15) {
  Session s;
  s.rec.samples.Configure(Eye::kLeft, field::kRay);
  s.rec.samples.Configure(Eye::kRight, field::kRay);
  std::mt19937 rng(17);
  std::normal_distribution<double> n(0.0, DegToRad(noise_deg));
  Timestamp t = 0;
  auto look = [&](const Vec3d& p, bool held) {
    CalibrationTarget target{"", p, t, t + FromMilliseconds(290), held};
    target.name = std::to_string(s.targets.size());
    for (int i = 0; i < 30; ++i) {
      GazeSample g;
      g.time = t;
      for (int k = 0; k < 2; ++k) {
        const Vec3d true_dir = glm::normalize(p - (kNominal[k] + truth.offset[k]));
        const Vec3d e1 = glm::normalize(glm::cross(true_dir, Vec3d(0, 1, 0))), e2 = glm::cross(e1, true_dir);
        const Vec3d noisy = glm::normalize(true_dir + std::tan(n(rng)) * e1 + std::tan(n(rng)) * e2);
        EyeSample& e = g.eye(static_cast<Eye>(k));
        e.origin = Vec3f(kNominal[k]);
        e.direction = Vec3f(glm::inverse(truth.rotation[k]) * noisy);
        e.status = SampleStatus::kValid;
      }
      s.rec.samples.Append(g);
      t += FromMilliseconds(10);
    }
    t += FromMilliseconds(500);
    s.targets.push_back(target);
  };
  for (double z : depths)
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b) {
        const double az = DegToRad(a * spread_deg), el = DegToRad(b * spread_deg);
        look(Vec3d(z * std::tan(az), z * std::tan(el), -z), false);
      }
  for (const Vec3d& p : held_out) look(p, true);
  return s;
}

double RotationErrorDeg(const Vec3d& aa, const Quatd& truth) {
  const double angle = glm::length(aa);
  const Quatd q = angle > 0 ? glm::angleAxis(angle, aa / angle) : Quatd(1, 0, 0, 0);
  return RadToDeg(2 * std::acos(std::min(1.0, std::abs(glm::dot(q, truth)))));
}

TEST(FitCalibration, RecoversPlantedOffsetsWithoutNoise) {
  const Truth truth = Planted();
  Session s = Record(truth, {0.5, 1.0, 2.0}, 0.0);
  CalibrationOptions o;
  o.fit_positions = true;
  o.fit_depth = true;
  auto r = FitCalibration(s.rec, s.targets, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE(r->summary.frozen.empty()) << r->summary.BriefReport();
  for (int k = 0; k < 2; ++k) {
    EXPECT_LT(RotationErrorDeg(r->calibration.eyes[k].rotation, truth.rotation[k]), 0.05)
        << r->summary.BriefReport();
    EXPECT_LT(glm::distance(r->calibration.eyes[k].position_offset_m, truth.offset[k]), 0.001)
        << r->summary.BriefReport();
  }
  EXPECT_LT(r->summary.fit_rms_deg, 0.05);
  // Corrected rays converge on the targets: the depth correction is nearly the identity (it takes
  // up what the position prior leaves, well under a millimetre of eye position).
  ASSERT_TRUE(r->calibration.has_depth_correction);
  for (double z : {0.5, 1.0, 2.0}) EXPECT_NEAR(r->calibration.CorrectDepth(z), z, 0.005 * z);
  for (const TargetResidual& t : r->summary.targets) EXPECT_LT(std::abs(t.depth_error_m), 0.005) << t.name;
}

TEST(FitCalibration, HeldOutResidualMatchesTheNoise) {
  // 0.5° per axis: a sample's angle from its target is Rayleigh distributed, mean σ·√(π/2) = 0.63°.
  const Truth truth = Planted();
  Session s = Record(truth, {0.5, 1.0, 2.0}, 0.5,
                     {Vec3d(0.1, 0.05, -0.75), Vec3d(-0.2, -0.1, -1.5), Vec3d(0, 0.3, -1.2)});
  CalibrationOptions o;
  o.fit_positions = true;
  auto r = FitCalibration(s.rec, s.targets, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  const double expected = 0.5 * std::sqrt(kPi / 2);
  EXPECT_NEAR(r->summary.held_out_mean_deg, expected, 0.1 * expected) << r->summary.BriefReport();
  EXPECT_NEAR(r->summary.held_out_rms_deg, 0.5 * std::sqrt(2.0), 0.1 * 0.5 * std::sqrt(2.0));
  // Under noise, rotation and eye position trade off a little (parallax over 0.5-2 m is small).
  for (int k = 0; k < 2; ++k)
    EXPECT_LT(RotationErrorDeg(r->calibration.eyes[k].rotation, truth.rotation[k]), 0.25);
  // Without the fit the held-out targets are ~2.2° off.
  Session raw = Record(truth, {0.5, 1.0, 2.0}, 0.5, {Vec3d(0.1, 0.05, -0.75)});
  CalibrationOptions none;
  none.fit_rotations = false;
  auto before = FitCalibration(raw.rec, raw.targets, none);
  ASSERT_TRUE(before.ok());
  EXPECT_GT(before->summary.held_out_mean_deg, 1.8);
}

TEST(FitCalibration, DegenerateSetupsFreezeWhatTheyCannotIdentify) {
  const Truth truth = Planted();
  CalibrationOptions o;
  o.fit_positions = true;
  o.fit_depth = true;
  // All targets at one depth: positions and depth frozen, rotations still recovered.
  Session one_depth = Record(truth, {1.0}, 0.0);
  auto r = FitCalibration(one_depth.rec, one_depth.targets, o);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->summary.frozen.size(), 2u) << r->summary.BriefReport();
  EXPECT_NE(r->summary.frozen[0].find("all fitted targets at one depth (1.00 m)"), std::string::npos);
  EXPECT_NE(r->summary.frozen[1].find("three or more depths, found 1"), std::string::npos);
  EXPECT_EQ(r->calibration.eyes[0].position_offset_m, Vec3d(0.0));
  EXPECT_FALSE(r->calibration.has_depth_correction);
  // Two depths: positions fitted, depth still frozen.
  auto two = FitCalibration(Record(truth, {0.5, 2.0}, 0.0).rec, Record(truth, {0.5, 2.0}, 0.0).targets, o);
  ASSERT_TRUE(two.ok());
  ASSERT_EQ(two->summary.frozen.size(), 1u) << two->summary.BriefReport();
  EXPECT_NE(two->summary.frozen[0].find("found 2"), std::string::npos);
  // Targets in a line through the eyes (one direction, several depths): roll and positions frozen.
  Session line = Record(truth, {0.5, 1.0, 2.0}, 0.0, {}, 0.0);
  auto l = FitCalibration(line.rec, line.targets, o);
  ASSERT_TRUE(l.ok());
  std::string frozen;
  for (const auto& f : l->summary.frozen) frozen += f + "\n";
  EXPECT_NE(frozen.find("roll cannot be told apart"), std::string::npos) << frozen;
  EXPECT_NE(frozen.find("in a line through them"), std::string::npos) << frozen;
  // Yaw and pitch still bring the rays onto the line's direction.
  EXPECT_LT(l->summary.fit_rms_deg, 0.5);
}

TEST(FitCalibration, BadInputIsNamed) {
  Session s = Record(Planted(), {1.0}, 0.0);
  std::vector<CalibrationTarget> late = {
      {"late", Vec3d(0, 0, -1), FromSeconds(100), FromSeconds(101), false}};
  auto r = FitCalibration(s.rec, late, {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("calibration target 'late': no valid eye samples"), std::string::npos);
  // World-frame positions read as head-frame ones (no head pose): refused, saying what to add.
  std::vector<CalibrationTarget> world = s.targets;
  for (auto& t : world) t.position = Vec3d(t.position.x, 1.6 + t.position.y, 2.0);  // 1.6 m up, 2 m behind
  auto behind = FitCalibration(s.rec, world, {});
  ASSERT_FALSE(behind.ok());
  EXPECT_NE(behind.status().message().find("in the head frame (x right, y up, −z forward): a calibration target lies "
                                           "in front of the eyes"),
            std::string::npos)
      << behind.status().message();
  EXPECT_NE(behind.status().message().find("° from straight ahead"), std::string::npos);
  EXPECT_NE(behind.status().message().find("--head-poses"), std::string::npos);
  // Ahead but 1.6 m up (38° and more): within the targets' allowed angle, so fitted — and the
  // fit's RMS, far above a tracker's error, is said.
  for (auto& t : world) t.position = Vec3d(t.position.x, t.position.y, -2.0);
  auto up = FitCalibration(s.rec, world, {});
  ASSERT_TRUE(up.ok()) << up.status().ToString();
  EXPECT_GT(up->summary.fit_rms_deg, CalibrationSummary::kSuspectFitRmsDeg);
  ASSERT_EQ(up->summary.warnings.size(), 1u);
  EXPECT_NE(up->summary.warnings[0].find("check that the targets are in the frame they are read in (the head's"),
            std::string::npos)
      << up->summary.warnings[0];
  EXPECT_NE(up->summary.BriefReport().find("  warning the fit leaves "), std::string::npos);
  auto good = FitCalibration(s.rec, s.targets, {});
  ASSERT_TRUE(good.ok());
  EXPECT_TRUE(good->summary.warnings.empty()) << good->summary.warnings[0];
  CalibrationOptions in_world;
  in_world.targets_frame = TargetsFrame::kWorld;
  auto no_poses = FitCalibration(s.rec, s.targets, in_world);
  ASSERT_FALSE(no_poses.ok());
  EXPECT_NE(no_poses.status().message().find("in the world frame need the head's pose over time, and the recording "
                                             "has none"),
            std::string::npos);
  CalibrationOptions in_head;
  in_head.targets_frame = TargetsFrame::kHead;
  EXPECT_TRUE(FitCalibration(s.rec, s.targets, in_head).ok());
  std::vector<CalibrationTarget> all_held = s.targets;
  for (auto& t : all_held) t.held_out = true;
  EXPECT_FALSE(FitCalibration(s.rec, all_held, {}).ok());

  const auto dir = testing::TempDir();
  testing::WriteFile(dir / "t.csv", "name,x,y,z,start_s,end_s\nA,0,0,-1,0.5,0.2\n");
  auto t = ReadCalibrationTargets((dir / "t.csv").string(), 0);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.status().message().find("t.csv:2: end_s must be after start_s"), std::string::npos);
  testing::WriteFile(dir / "u.csv", "name,x,y,z,start_s,end_s,held_out\nA,0,zero,-1,0,1,0\n");
  auto u = ReadCalibrationTargets((dir / "u.csv").string(), 0);
  ASSERT_FALSE(u.ok());
  EXPECT_NE(u.status().message().find("u.csv:2: field 3: expected a number, got 'zero'"), std::string::npos);
  testing::WriteFile(dir / "c.json", "{\"left\": {\"rotation_deg\": [1, 2]}}");
  auto c = ReadCalibration((dir / "c.json").string());
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("left.rotation_deg: expected an array of three numbers"),
            std::string::npos);
}

TEST(Calibration, FileRoundTripAndApply) {
  Calibration c;
  c.eyes[0].rotation = Vec3d(0, DegToRad(2), 0);
  c.eyes[1].position_offset_m = Vec3d(0.001, 0, 0);
  c.has_depth_correction = true;
  c.depth_alpha = 0.9;
  c.depth_beta = 0.05;
  const auto path = (testing::TempDir() / "cal.json").string();
  ASSERT_TRUE(WriteCalibration(c, path).ok());
  auto back = ReadCalibration(path);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_NEAR(back->eyes[0].rotation.y, DegToRad(2), 1e-12);
  EXPECT_EQ(back->eyes[1].position_offset_m, Vec3d(0.001, 0, 0));
  EXPECT_NEAR(back->CorrectDepth(2.0), 1.0 / (0.9 / 2.0 + 0.05), 1e-12);
  Session s = Record(Planted(), {1.0}, 0.0);
  const Vec3d before(s.rec.samples.eye(Eye::kLeft).direction[0]);
  ApplyCalibration(*back, &s.rec);
  const Vec3d after(s.rec.samples.eye(Eye::kLeft).direction[0]);
  EXPECT_NEAR(glm::distance(after, glm::angleAxis(DegToRad(2), Vec3d(0, 1, 0)) * before), 0, 1e-6);
}

}  // namespace
}  // namespace regard::gaze
