// The stability suite (`ctest -L stability`): each method pushed past its limits must degrade with
// a flag a person can read — a status, a warning, a count — never with garbage (a NaN, a point off
// the surface, an event across a clock jump, attention where no eye could see). docs/accuracy.md
// ("At the limits") says what each method does there. The limits that the layers' own unit tests
// already push (parallel rays, calibration on one depth or one line, ten million events on one
// texel, pauses and steps back in the clock) run under this label too (tests/CMakeLists.txt).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>

#include "regard/fixations/detect.h"
#include "regard/gaze/calibration.h"
#include "regard/gaze/por.h"
#include "regard/gaze/vergence.h"
#include "regard/heatmap/bake.h"
#include "regard/heatmap/cpu_baker.h"
#include "regard/ingest/synthetic.h"
#include "regard/scene/raycast.h"
#include "regard/scene/shapes.h"
#include "regard/scene/targets.h"
#include "test_scenes.h"

namespace regard {
namespace {

using heatmap::test_scenes::Bench;
using heatmap::test_scenes::Look;

bool Contains(const std::vector<std::string>& lines, const std::string& part) {
  return std::any_of(lines.begin(), lines.end(),
                     [&](const std::string& l) { return l.find(part) != std::string::npos; });
}

std::string Lines(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

// ---------------------------------------------------------------------------------------------
// Vergence beyond 3 m: the depth's spread grows with the square of distance; the estimate must say
// so (depth_sigma_m) and flag what it cannot place, never return a negative or a huge depth.

TEST(VergenceAtItsLimits, TheReportedUncertaintyFollowsTheSpreadAndFarLooksAreFlagged) {
  constexpr double kIpd = 0.063, kNoiseDeg = 0.5;
  const Vec3d left(-kIpd / 2, 0, 0), right(kIpd / 2, 0, 0);
  gaze::VergenceOptions o;
  o.precision_deg = kNoiseDeg;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, DegToRad(kNoiseDeg));
  auto perturb = [&](const Vec3d& d) {
    const Vec3d e1 = glm::normalize(glm::cross(d, Vec3d(0, 1, 0))), e2 = glm::cross(e1, d);
    return glm::normalize(d + std::tan(noise(rng)) * e1 + std::tan(noise(rng)) * e2);
  };
  double last_flagged = -1;
  for (double z : {0.5, 1.0, 3.0, 6.0, 12.0}) {
    SCOPED_TRACE("at " + std::to_string(z) + " m");
    const Vec3d target(0, 0, -z);
    const gaze::VergenceEstimate exact =
        gaze::Vergence(left, glm::normalize(target - left), right, glm::normalize(target - right), o);
    const double predicted = z * z * std::sqrt(2.0) * DegToRad(kNoiseDeg) / kIpd;
    if (z > o.max_depth_m) {
      // Beyond max_depth_m even the noiseless rays are flagged, with no depth or σ to misread.
      EXPECT_EQ(exact.status, gaze::DepthStatus::kTooFar);
      EXPECT_FALSE(IsFinite(exact.point));
    } else {
      EXPECT_NEAR(exact.depth_sigma_m, predicted, 1e-6 * predicted);
    }
    std::vector<double> depths;
    int flagged = 0;
    constexpr int kTrials = 4000;
    for (int i = 0; i < kTrials; ++i) {
      const gaze::VergenceEstimate v = gaze::Vergence(left, perturb(glm::normalize(target - left)), right,
                                                      perturb(glm::normalize(target - right)), o);
      if (!v.ok()) {
        ++flagged;
        ASSERT_FALSE(IsFinite(v.point)) << gaze::ToString(v.status);
        continue;
      }
      ASSERT_GT(v.depth_m, 0.0);
      ASSERT_LE(v.depth_m, o.max_depth_m);
      ASSERT_TRUE(IsFinite(v.point));
      depths.push_back(v.depth_m);
    }
    const double share = static_cast<double>(flagged) / kTrials;
    EXPECT_GE(share, last_flagged) << "farther looks are flagged at least as often";
    last_flagged = share;
    if (z <= 1.0) {
      // Within reach of vergence: the spread (half the 16th-84th percentile range) is the reported σ.
      std::sort(depths.begin(), depths.end());
      const double spread = 0.5 * (depths[depths.size() * 84 / 100] - depths[depths.size() * 16 / 100]);
      EXPECT_NEAR(spread, predicted, 0.2 * predicted);
      EXPECT_LT(share, 0.01);
    } else if (z <= o.max_depth_m) {
      // From 3 m on the reported σ is more than half the depth itself: the number says it is a guess.
      EXPECT_GT(exact.depth_sigma_m, 0.5 * z);
    }
    if (z >= 6.0) {
      EXPECT_GT(share, 0.25);
    }
  }
}

// One look with both eyes' rays in the head frame (head at the world origin, identity pose).
ViewingEvent Binocular(const Vec3d& left_dir, const Vec3d& right_dir, const Vec3d& origin = Vec3d(0.0)) {
  ViewingEvent e;
  e.type = EventKind::kFixation;
  e.duration = FromMilliseconds(200);
  e.world_from_head = Rigid3d{};
  e.world_from_head->translation = origin;
  e.eye_origin = {Vec3d(-0.0315, 0, 0), Vec3d(0.0315, 0, 0)};
  e.eye_direction = {glm::normalize(left_dir), glm::normalize(right_dir)};
  return e;
}

// Points of regard of `events` in the bench's scene.
gaze::PorSummary Locate(Bench& b, std::vector<ViewingEvent>* events, const gaze::PorOptions& o = {}) {
  gaze::SceneView view;
  view.scene = &b.scene;
  view.caster = &*b.caster;
  return gaze::LocateEvents(events, &view, o);
}

TEST(VergenceAtItsLimits, ParallelRaysAreFlaggedAndHybridFallsBackToTheFirstSurface) {
  Bench b;
  scene::AddNode(&b.scene, scene::Rectangle(4, 4), "wall", Vec3d(0, 0, -2));
  b.Finish({"wall"});
  std::vector<ViewingEvent> events = {Binocular(Vec3d(0, 0, -1), Vec3d(0, 0, -1)),
                                      Binocular(Vec3d(-0.01, 0, -1), Vec3d(0.01, 0, -1))};  // diverging
  gaze::PorOptions vergence;
  vergence.method = gaze::PorMethod::kVergence;
  const gaze::PorSummary v = gaze::LocateEvents(&events, nullptr, vergence);
  EXPECT_EQ(v.depth_flagged, 2u);
  EXPECT_EQ(v.located, 0u);
  EXPECT_EQ(events[0].por_status, PorStatus::kParallel);
  EXPECT_EQ(events[1].por_status, PorStatus::kDivergent);
  EXPECT_FALSE(events[0].point_of_regard.has_value());
  // Hybrid: no vergence depth to choose with, so the first surface along the ray, as ray casting.
  gaze::PorOptions hybrid;
  hybrid.method = gaze::PorMethod::kHybrid;
  const gaze::PorSummary h = Locate(b, &events, hybrid);
  EXPECT_EQ(h.depth_flagged, 2u);
  EXPECT_EQ(h.located, 2u);
  for (const ViewingEvent& e : events) {
    EXPECT_EQ(e.por_status, PorStatus::kRaycast);
    ASSERT_TRUE(e.point_of_regard.has_value());
    EXPECT_NEAR(e.point_of_regard->z, -2.0, 1e-6);
    EXPECT_EQ(e.object, "wall");
  }
}

// ---------------------------------------------------------------------------------------------
// Calibration with too few targets: what one or two targets cannot tell apart is frozen, with the
// reason, and what they can is fitted.

// 30 samples at 100 Hz on each target, both eyes' recorded directions turned by 2° of yaw (left)
// and −2° (right) from the true ones, no noise.
struct CalibrationSession {
  Recording rec;
  std::vector<gaze::CalibrationTarget> targets;
};
CalibrationSession LookAt(const std::vector<Vec3d>& points) {
  CalibrationSession s;
  s.rec.samples.Configure(Eye::kLeft, field::kRay);
  s.rec.samples.Configure(Eye::kRight, field::kRay);
  const Vec3d origin[2] = {Vec3d(-0.0315, 0, 0), Vec3d(0.0315, 0, 0)};
  const Quatd error[2] = {glm::angleAxis(DegToRad(2), Vec3d(0, 1, 0)),
                          glm::angleAxis(DegToRad(-2), Vec3d(0, 1, 0))};
  Timestamp t = 0;
  for (const Vec3d& p : points) {
    s.targets.push_back({std::to_string(s.targets.size()), p, t, t + FromMilliseconds(290), false});
    for (int i = 0; i < 30; ++i, t += FromMilliseconds(10)) {
      GazeSample g;
      g.time = t;
      for (int k = 0; k < 2; ++k) {
        EyeSample& e = g.eye(static_cast<Eye>(k));
        e.origin = Vec3f(origin[k]);
        e.direction = Vec3f(glm::inverse(error[k]) * glm::normalize(p - origin[k]));
        e.status = SampleStatus::kValid;
      }
      s.rec.samples.Append(g);
    }
    t += FromMilliseconds(500);
  }
  return s;
}

TEST(CalibrationAtItsLimits, OneOrTwoTargetsFitWhatTheyCanAndFreezeTheRestWithTheReason) {
  gaze::CalibrationOptions o;
  o.fit_positions = true;
  o.fit_depth = true;
  // One target: yaw and pitch bring both eyes onto it; roll, positions and depth are frozen.
  const CalibrationSession one = LookAt({Vec3d(0, 0, -1)});
  auto r = gaze::FitCalibration(one.rec, one.targets, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const std::string frozen = Lines(r->summary.frozen);
  EXPECT_NE(frozen.find("roll cannot be told apart"), std::string::npos) << frozen;
  EXPECT_NE(frozen.find("all fitted targets at one depth"), std::string::npos) << frozen;
  EXPECT_NE(frozen.find("three or more depths, found 1"), std::string::npos) << frozen;
  EXPECT_LT(r->summary.fit_rms_deg, 0.01);  // from 2° before the fit
  for (const gaze::EyeCorrection& e : r->calibration.eyes) {
    EXPECT_TRUE(IsFinite(e.rotation));
    EXPECT_EQ(e.position_offset_m, Vec3d(0.0));
  }
  EXPECT_FALSE(r->calibration.has_depth_correction);
  // Two targets 20° apart at one depth: roll is fitted now; positions and depth still frozen.
  const CalibrationSession two = LookAt({Vec3d(-0.18, 0, -1), Vec3d(0.18, 0, -1)});
  auto r2 = gaze::FitCalibration(two.rec, two.targets, o);
  ASSERT_TRUE(r2.ok()) << r2.status().ToString();
  const std::string frozen2 = Lines(r2->summary.frozen);
  EXPECT_EQ(frozen2.find("roll"), std::string::npos) << frozen2;
  EXPECT_NE(frozen2.find("all fitted targets at one depth"), std::string::npos) << frozen2;
  EXPECT_LT(r2->summary.fit_rms_deg, 0.01);
  // The fitted rotation is the planted one: 2° of yaw each, to a hundredth of a degree.
  for (int k = 0; k < 2; ++k)
    EXPECT_NEAR(RadToDeg(glm::length(r2->calibration.eyes[static_cast<std::size_t>(k)].rotation)), 2.0, 0.01);
  // No target at all to fit: an error, not an identity calibration.
  std::vector<gaze::CalibrationTarget> none = two.targets;
  for (gaze::CalibrationTarget& t : none) t.held_out = true;
  EXPECT_FALSE(gaze::FitCalibration(two.rec, none, o).ok());
}

// ---------------------------------------------------------------------------------------------
// Ray casting at grazing angles, from inside geometry and into empty space.

TEST(RayCastingAtItsLimits, GrazingRaysHitOnTheSurfaceOrMissNeverElsewhere) {
  Bench b;
  scene::AddNode(&b.scene, scene::Rectangle(1, 1), "plane", Vec3d(0, 0, -1));
  b.Finish({"plane"});
  // Ever flatter rays aimed at the point 0.4 m ahead on the plane (y = 0.2), down to a ray in its plane.
  int hits = 0;
  for (double angle_deg : {5.0, 1.0, 0.1, 0.01, 0.001, 0.0}) {
    SCOPED_TRACE(angle_deg);
    const double a = DegToRad(angle_deg);
    const Vec3d origin(0, -0.2, -1 + 0.4 * std::tan(a));
    const scene::Hit h = b.caster->Cast({origin, glm::normalize(Vec3d(0, std::cos(a), -std::sin(a)))});
    if (!h.hit()) {
      EXPECT_EQ(h.distance, std::numeric_limits<double>::infinity());
      EXPECT_FALSE(IsFinite(h.point));
      continue;
    }
    ++hits;
    EXPECT_FALSE(h.back_face);
    EXPECT_NEAR(h.point.z, -1.0, 1e-4);
    EXPECT_LE(std::abs(h.point.x), 0.5 + 1e-6);
    EXPECT_LE(std::abs(h.point.y), 0.5 + 1e-6);
    EXPECT_GE(h.uv.x, -1e-6f);
    EXPECT_LE(h.uv.x, 1 + 1e-6f);
    EXPECT_GE(h.uv.y, -1e-6f);
    EXPECT_LE(h.uv.y, 1 + 1e-6f);
    // Where it hits, it hits where the line meets the plane (up to float precision).
    if (a > 0) {
      EXPECT_NEAR(h.distance, 0.4 / std::cos(a), 1e-3);
    }
  }
  EXPECT_GE(hits, 4);  // down to 0.01° at least, the point 0.4 m ahead is found
}

TEST(RayCastingAtItsLimits, FromInsideAnObjectTheLookMeetsABackFaceAndIsFlagged) {
  // A head inside a closed object (a tracking error, a model placed badly) sees its inside.
  Bench b;
  scene::AddNode(&b.scene, scene::UvSphere(0.5), "ball", Vec3d(0.0));
  scene::AddNode(&b.scene, scene::UvSphere(5.0, 96, 48, /*inward=*/true), "video", Vec3d(0.0));
  b.Finish({"ball", "video"});
  const scene::Hit inside = b.caster->Cast({Vec3d(0.0), Vec3d(0, 0, -1)});
  ASSERT_TRUE(inside.hit());
  EXPECT_TRUE(inside.back_face);
  EXPECT_NEAR(inside.distance, 0.5, 1e-3);
  std::vector<ViewingEvent> events = {Binocular(Vec3d(0.03, 0, -1), Vec3d(-0.03, 0, -1))};
  const gaze::PorSummary s = Locate(b, &events);
  EXPECT_EQ(s.back_face, 1u);
  EXPECT_EQ(s.located, 0u);
  EXPECT_EQ(events[0].por_status, PorStatus::kBackFace);
  EXPECT_TRUE(events[0].object.empty());
  // A double-sided ball (glTF doubleSided) has no inside: the same look lands on it.
  b.scene.materials.push_back(scene::Material{});
  b.scene.materials.back().double_sided = true;
  std::vector<scene::Primitive>& ball =
      b.scene.meshes[static_cast<std::size_t>(b.scene.nodes[0].mesh)].primitives;
  for (scene::Primitive& p : ball) p.material = static_cast<int>(b.scene.materials.size()) - 1;
  std::vector<ViewingEvent> two_sided = events;
  Locate(b, &two_sided);
  EXPECT_EQ(two_sided[0].por_status, PorStatus::kRaycast);
  EXPECT_EQ(two_sided[0].object, "ball");
  for (scene::Primitive& p : ball) p.material = -1;
  // Outside the ball, the same look lands on the inward sphere's front (the inside of a 360° video).
  std::vector<ViewingEvent> outside = {Binocular(Vec3d(0, 0, -1), Vec3d(0, 0, -1), Vec3d(0, 0, -1))};
  Locate(b, &outside);
  EXPECT_EQ(outside[0].por_status, PorStatus::kRaycast);
  EXPECT_EQ(outside[0].object, "video");
  // And a bake from inside the ball paints nothing on it: every point the eyes see is a back face.
  auto baker = heatmap::CpuBaker::Create(b.scene, b.targets, &*b.caster, nullptr, heatmap::BakeOptions{});
  ASSERT_TRUE(baker.ok()) << baker.status().message();
  heatmap::AttentionSet set;
  const heatmap::BakeStats st = baker->Bake({Look(Vec3d(0, 0, -0.5))}, &set);
  EXPECT_EQ(st.texel_updates, 0u);
  EXPECT_EQ(set.textures[0].Sum(), 0.0);
}

TEST(RayCastingAtItsLimits, HybridChoosesAmongFrontFacesNotWhereTheRayLeavesAnObject) {
  // A 0.2 m ball 1 m ahead: the ray enters it at 0.8 m (its front) and leaves at 1.2 m (the inside
  // of its back). Eyes converging at 1.25 m pick the front at 0.8 m, the only surface one can see.
  Bench b;
  scene::AddNode(&b.scene, scene::UvSphere(0.2), "ball", Vec3d(0, 0, -1));
  b.Finish({"ball"});
  const Vec3d p(0, 0, -1.25);
  std::vector<ViewingEvent> events = {Binocular(p - Vec3d(-0.0315, 0, 0), p - Vec3d(0.0315, 0, 0))};
  gaze::PorOptions hybrid;
  hybrid.method = gaze::PorMethod::kHybrid;
  const gaze::PorSummary s = Locate(b, &events, hybrid);
  EXPECT_EQ(s.located, 1u);
  EXPECT_EQ(events[0].por_status, PorStatus::kHybrid);
  ASSERT_TRUE(events[0].point_of_regard.has_value());
  EXPECT_NEAR(events[0].point_of_regard->z, -0.8, 2e-3);
}

TEST(RayCastingAtItsLimits, IntoEmptySpaceNothingIsHitAndTheLookIsCounted) {
  Bench b;
  scene::AddNode(&b.scene, scene::Rectangle(1, 1), "plane", Vec3d(0, 0, -1));
  b.Finish({"plane"});
  const scene::Hit h = b.caster->Cast({Vec3d(0.0), Vec3d(0, 0, 1)});  // away from the plane
  EXPECT_FALSE(h.hit());
  EXPECT_FALSE(IsFinite(h.point));
  EXPECT_TRUE(b.caster->CastAll({Vec3d(0.0), Vec3d(0, 0, 1)}, 8).empty());
  std::vector<ViewingEvent> events = {Binocular(Vec3d(0, 0, 1), Vec3d(0, 0, 1)),
                                      Binocular(Vec3d(0.03, 0, -1), Vec3d(-0.03, 0, -1))};
  const gaze::PorSummary s = Locate(b, &events);
  EXPECT_EQ(s.no_hit, 1u);
  EXPECT_EQ(s.located, 1u);
  EXPECT_EQ(events[0].por_status, PorStatus::kNoHit);
  EXPECT_FALSE(events[0].point_of_regard.has_value());
  EXPECT_EQ(events[1].object, "plane");
}

// ---------------------------------------------------------------------------------------------
// Fixation detection at 30 Hz and 2000 Hz, with 40 % loss, with clock jumps.

// The share of planted fixations whose middle sample lies inside a detected fixation.
double FoundShare(const ingest::Simulation& sim, const fixations::Detection& d) {
  std::size_t found = 0;
  for (const ingest::PlantedFixation& f : sim.fixations) {
    const Timestamp mid = f.start + (f.end - f.start) / 2;
    found += std::any_of(d.events.begin(), d.events.end(), [&](const ViewingEvent& e) {
      return e.type == EventKind::kFixation && e.start <= mid && mid < e.start + e.duration;
    });
  }
  return static_cast<double>(found) / static_cast<double>(sim.fixations.size());
}

std::size_t Fixations(const fixations::Detection& d) {
  return static_cast<std::size_t>(std::count_if(d.events.begin(), d.events.end(), [](const ViewingEvent& e) {
    return e.type == EventKind::kFixation;
  }));
}

fixations::Detection Detect(const Recording& rec, const std::string& preset) {
  auto config = fixations::MakeDetectorConfig("", preset, {});
  EXPECT_TRUE(config.ok());
  auto d = fixations::Detect(rec, *config);
  EXPECT_TRUE(d.ok()) << d.status().message();
  return *d;
}

TEST(FixationsAtTheirLimits, At30HzFixationsAreFoundAndTheDetectorsSayWhatTheRateCosts) {
  ingest::SimulationOptions o;
  o.rate_hz = 30;
  o.duration_s = 60;
  const ingest::Simulation sim = ingest::Simulate(o);
  const fixations::Detection ivt = Detect(sim.recording, "tobii-ivt");
  EXPECT_GT(FoundShare(sim, ivt), 0.8);
  EXPECT_TRUE(Contains(ivt.warnings, "velocity window holds no neighbour")) << Lines(ivt.warnings);
  EXPECT_TRUE(Contains(ivt.warnings, "moving median over 3 samples spans 100 ms")) << Lines(ivt.warnings);
  EXPECT_TRUE(Contains(ivt.warnings, "min_fixation_ms 60 ms is shorter than 2 samples"))
      << Lines(ivt.warnings);
  // Every duration is a whole number of sample periods: nothing finer than the rate comes out.
  const Duration period = FromSeconds(1.0 / 30);
  for (const ViewingEvent& e : ivt.events) {
    const double periods = static_cast<double>(e.duration) / static_cast<double>(period);
    EXPECT_NEAR(periods, std::round(periods), 0.01);
  }
  const fixations::Detection idt = Detect(sim.recording, "pupil-3d");  // 80–220 ms
  EXPECT_GT(FoundShare(sim, idt), 0.8);
  EXPECT_TRUE(Contains(idt.warnings, "min_duration_ms 80 ms is shorter than 3 samples"))
      << Lines(idt.warnings);
  // At the rate the presets were made for, none of this is said.
  o.rate_hz = 100;
  EXPECT_TRUE(Detect(ingest::Simulate(o).recording, "tobii-ivt").warnings.empty());
}

TEST(FixationsAtTheirLimits, At2000HzTheVelocityWindowKeepsNoiseFromBreakingFixations) {
  ingest::SimulationOptions o;
  o.rate_hz = 2000;
  o.duration_s = 20;
  o.noise_deg = 0.1;  // sample to sample: 0.28° in 0.5 ms, 570°/s — far over any threshold
  const ingest::Simulation sim = ingest::Simulate(o);
  const fixations::Detection d = Detect(sim.recording, "tobii-ivt");
  EXPECT_TRUE(d.warnings.empty()) << Lines(d.warnings);
  EXPECT_GT(FoundShare(sim, d), 0.95);
  // Not broken into pieces: about one detected fixation per planted one.
  EXPECT_LT(static_cast<double>(Fixations(d)), 1.15 * static_cast<double>(sim.fixations.size()));
}

TEST(FixationsAtTheirLimits, WithFortyPercentLossGapsAreFilledAndTheLossIsSaid) {
  ingest::SimulationOptions o;
  o.duration_s = 60;
  ingest::Simulation sim = ingest::Simulate(o);
  std::mt19937 rng(11);
  std::bernoulli_distribution lose(0.4);
  GazeSamples& s = sim.recording.samples;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!lose(rng)) continue;
    for (Eye e : {Eye::kLeft, Eye::kRight, Eye::kCombined})
      if (s.has(e) && s.eye(e).status[i] == SampleStatus::kValid) s.SetStatus(i, e, SampleStatus::kLoss);
  }
  const fixations::Detection d = Detect(sim.recording, "tobii-ivt");
  EXPECT_TRUE(Contains(d.warnings, "% of the samples carry no valid gaze")) << Lines(d.warnings);
  EXPECT_GT(FoundShare(sim, d), 0.8);
  // No event spans a run of lost samples longer than the gap fill-in allows (75 ms).
  const std::vector<Timestamp>& t = s.time();
  for (const ViewingEvent& e : d.events) {
    if (e.type != EventKind::kFixation) continue;
    std::int64_t run = 0;
    for (std::int64_t k = e.first_sample; k <= e.last_sample; ++k) {
      const bool valid = s.eye(Eye::kLeft).valid(static_cast<std::size_t>(k)) ||
                         s.eye(Eye::kRight).valid(static_cast<std::size_t>(k));
      run = valid ? 0 : run + 1;
      ASSERT_LE(static_cast<double>(run) * 10.0, 75.0) << "fixation at " << ToSeconds(e.start - t[0]) << " s";
    }
  }
}

// The recording with its clock jumped forward by 5 s after sample `jump` and set back by 0.3 s after
// sample `back`.
Recording WithClockJumps(const Recording& in, std::size_t jump, std::size_t back) {
  Recording out = in;
  out.samples = GazeSamples();
  for (Eye e : {Eye::kLeft, Eye::kRight, Eye::kCombined})
    if (in.samples.has(e)) out.samples.Configure(e, in.samples.eye(e).fields);
  out.samples.ConfigureExtras(in.samples.has_point_of_regard(), !in.samples.confidence().empty());
  for (std::size_t i = 0; i < in.samples.size(); ++i) {
    GazeSample g = in.samples[i];
    if (i > jump) g.time += FromSeconds(5.0);
    if (i > back) g.time -= FromSeconds(0.3);
    out.samples.Append(g);
  }
  return out;
}

TEST(FixationsAtTheirLimits, ClockJumpsSplitEventsAndAreCounted) {
  ingest::SimulationOptions o;
  o.blink_every_s = 0;
  o.fixation_min_ms = o.fixation_max_ms = 1500;  // long fixations, so that each jump falls inside one
  const ingest::Simulation sim = ingest::Simulate(o);
  const std::size_t jump = 700, back = 1300;
  const Recording rec = WithClockJumps(sim.recording, jump, back);
  for (const char* preset : {"tobii-ivt", "salvucci", "ivdt", "remodnav", "adaptive-moving"}) {
    SCOPED_TRACE(preset);
    const fixations::Detection d = Detect(rec, preset);
    EXPECT_TRUE(Contains(d.warnings, "1 time step(s) back")) << Lines(d.warnings);
    EXPECT_TRUE(Contains(d.warnings, "1 pause(s) of more than")) << Lines(d.warnings);
    for (const ViewingEvent& e : d.events) {
      EXPECT_FALSE(e.first_sample <= static_cast<std::int64_t>(jump) &&
                   e.last_sample > static_cast<std::int64_t>(jump))
          << "an event spans the jump";
      EXPECT_FALSE(e.first_sample <= static_cast<std::int64_t>(back) &&
                   e.last_sample > static_cast<std::int64_t>(back))
          << "an event spans the step back";
      EXPECT_GT(e.duration, 0);
      EXPECT_LT(ToSeconds(e.duration), 2.0);
    }
    // The samples around each jump still belong to fixations on both sides.
    auto in_fixation = [&](std::size_t i) { return d.labels[i] == fixations::SampleClass::kFixation; };
    EXPECT_TRUE(in_fixation(jump) || in_fixation(jump - 5));
    EXPECT_TRUE(in_fixation(jump + 1) || in_fixation(jump + 6));
  }
}

// ---------------------------------------------------------------------------------------------
// Baking with overlapping UVs, degenerate triangles, a target seen only edge-on, a point of regard
// far outside the scene.

// Two 1 m squares side by side (x in [-1, 0] and [0, 1], at z = -1), both mapped onto the whole UV
// square: the second one's texels are the first one's.
scene::Mesh TwoSquaresOnOneUvSquare() {
  scene::Mesh m = scene::Rectangle(1, 1);
  const scene::Mesh second = m;
  const auto base = static_cast<std::uint32_t>(m.positions.size());
  for (Vec3f& p : m.positions) p.x -= 0.5f;
  for (Vec3f p : second.positions) m.positions.push_back(p + Vec3f(0.5f, 0, 0));
  m.uv[0].insert(m.uv[0].end(), second.uv[0].begin(), second.uv[0].end());
  for (std::uint32_t i : second.indices) m.indices.push_back(base + i);
  m.primitives[0].triangle_count = static_cast<std::uint32_t>(m.triangle_count());
  return m;
}

// One target `name` showing `mesh` 1 m ahead of the viewer, and a cpu baker at resolution² over it
// (built in place: the baker keeps pointers into the bench).
struct OneTarget {
  Bench bench;
  std::optional<heatmap::CpuBaker> baker;
  OneTarget(const scene::Mesh& mesh, const std::string& name, int resolution) {
    scene::AddNode(&bench.scene, mesh, name, Vec3d(0, 0, -1));
    bench.Finish({name});
    heatmap::BakeOptions o;
    o.resolution = resolution;
    auto made = heatmap::CpuBaker::Create(bench.scene, bench.targets, &*bench.caster, nullptr, o);
    EXPECT_TRUE(made.ok()) << made.status().message();
    if (made.ok()) baker.emplace(std::move(*made));
  }
};

TEST(BakingAtItsLimits, OverlappingUvsAreReportedAndTheLaterSurfaceGetsNothingRatherThanAMix) {
  const scene::Mesh mesh = TwoSquaresOnOneUvSquare();
  const scene::UvReport uv = scene::CheckUvs(mesh, {});
  EXPECT_TRUE(uv.warn);
  EXPECT_NEAR(uv.overlap_share, 1.0, 0.01);  // every texel is claimed by both squares
  OneTarget t(mesh, "shelf label", 128);
  ASSERT_TRUE(t.baker);
  heatmap::CpuBaker* baker = &*t.baker;
  EXPECT_TRUE(
      Contains(baker->warnings(), "shelf label: 50.0 % of the texels its triangles cover are covered twice"))
      << Lines(baker->warnings());
  // A look at the first square paints its texels; the same look at the second paints none (its
  // texels hold the first square's surface), instead of mixing the two squares' attention.
  heatmap::AttentionSet first, second;
  EXPECT_GT(baker->Bake({Look(Vec3d(-0.5, 0, -1))}, &first).texel_updates, 10u);
  EXPECT_EQ(baker->Bake({Look(Vec3d(0.5, 0, -1))}, &second).texel_updates, 0u);
  EXPECT_GT(first.textures[0].Sum(), 0.0);
  EXPECT_EQ(second.textures[0].Sum(), 0.0);
}

TEST(BakingAtItsLimits, DegenerateTrianglesAreLeftOutAndChangeNothing) {
  scene::Mesh clean = scene::Rectangle(1, 1), broken = clean;
  // A triangle with a repeated vertex, one with three collinear vertices (zero area in space but
  // not in UV), and one with no area anywhere.
  const auto n = static_cast<std::uint32_t>(broken.positions.size());
  broken.positions.push_back(Vec3f(-0.5f, -0.5f, 0));
  broken.positions.push_back(Vec3f(0, 0, 0));
  broken.positions.push_back(Vec3f(0.5f, 0.5f, 0));
  broken.uv[0].push_back(Vec2f(0.1f, 0.9f));
  broken.uv[0].push_back(Vec2f(0.2f, 0.2f));
  broken.uv[0].push_back(Vec2f(0.9f, 0.1f));
  for (std::uint32_t i : {0u, 0u, 1u, n, n + 1, n + 2, 2u, 2u, 2u}) broken.indices.push_back(i);
  broken.primitives[0].triangle_count = static_cast<std::uint32_t>(broken.triangle_count());
  auto bake = [](const scene::Mesh& m, std::vector<std::string>* warnings) {
    OneTarget t(m, "plane", 128);
    *warnings = t.baker->warnings();
    heatmap::AttentionSet set;
    t.baker->Bake({Look(Vec3d(0.05, 0.02, -1)), Look(Vec3d(-0.2, 0.1, -1))}, &set);
    return set.textures[0].ToFloat();
  };
  std::vector<std::string> clean_warnings, broken_warnings;
  const std::vector<float> a = bake(clean, &clean_warnings), c = bake(broken, &broken_warnings);
  EXPECT_TRUE(clean_warnings.empty()) << Lines(clean_warnings);
  EXPECT_TRUE(Contains(broken_warnings, "plane: 3 triangle(s) of zero area are left out"))
      << Lines(broken_warnings);
  ASSERT_EQ(a.size(), c.size());
  double sum = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_TRUE(std::isfinite(c[k]));
    ASSERT_EQ(a[k], c[k]) << "texel " << k;
    sum += a[k];
  }
  EXPECT_GT(sum, 0.0);
}

TEST(BakingAtItsLimits, ATargetSeenOnlyEdgeOnGetsNothingAndAtAGrazingAngleNoMoreThanFaceOn) {
  // A 1 m square 1 m ahead, its centre at the point of regard: facing the viewer, or turned a
  // quarter round to face +X — in the plane x = 0 exactly (vertices written so, not rotated, whose
  // rounding would tilt it by 1e-16 and let one side count as seen).
  auto bake = [](bool edge_on, bool binocular) {
    scene::Mesh m = scene::Rectangle(1, 1);
    if (edge_on)
      for (Vec3f& v : m.positions) v = Vec3f(v.z, v.y, -v.x);  // (x, y, z) turned 90° about +Y
    OneTarget t(m, "sign", 256);
    heatmap::AttentionSet set;
    t.baker->Bake({Look(Vec3d(0, 0, -1), 0.2, binocular)}, &set);
    for (float v : set.textures[0].ToFloat()) EXPECT_TRUE(std::isfinite(v));
    return set.textures[0].Sum();
  };
  const double face_on = bake(false, true);
  EXPECT_GT(face_on, 0.0);
  // One eye at the head's origin, exactly in the square's plane: edge-on, nothing is seen.
  EXPECT_EQ(bake(true, false), 0.0);
  // Both eyes, 31.5 mm either side of the plane: one sees the front at 1.8°, the other the back.
  const double grazing = bake(true, true);
  EXPECT_GE(grazing, 0.0);
  EXPECT_LE(grazing, face_on * (1 + 1e-9));
}

TEST(BakingAtItsLimits, APointOfRegardFarOutsideTheSceneOrNotFinitePaintsNothing) {
  OneTarget t(scene::Rectangle(1, 1), "plane", heatmap::BakeOptions{}.resolution);
  ASSERT_TRUE(t.baker);
  heatmap::CpuBaker* baker = &*t.baker;
  // 10 km and 10,000 km away (σ 175 m and 175 km: the plane lies far outside 3σ), and NaN.
  std::vector<ViewingEvent> events = {Look(Vec3d(0, 0, -1e4)), Look(Vec3d(3, 0, -1e7)),
                                      Look(Vec3d(kNaN, 0, -1)), Look(Vec3d(0, 0, -1))};
  heatmap::AttentionSet set;
  const heatmap::BakeStats st = baker->Bake(events, &set);
  EXPECT_EQ(st.events, 4u);
  EXPECT_EQ(st.baked, 1u);  // only the look at the plane; the others are counted, not painted
  heatmap::AttentionSet alone;
  baker->Bake({events.back()}, &alone);
  EXPECT_EQ(set.textures[0].Sum(), alone.textures[0].Sum());
}

}  // namespace
}  // namespace regard
