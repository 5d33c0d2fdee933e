#include <gtest/gtest.h>

#include "regard/fixations/agreement.h"
#include "regard/fixations/detect.h"
#include "regard/ingest/synthetic.h"

namespace regard::fixations {
namespace {

// Per-sample truth of a simulation: planted fixations, blinks, the rest saccades.
std::vector<SampleClass> Truth(const ingest::Simulation& sim) {
  const auto& t = sim.recording.samples.time();
  std::vector<SampleClass> c(t.size(), SampleClass::kSaccade);
  for (const auto& f : sim.fixations)
    for (std::size_t i = 0; i < t.size(); ++i)
      if (t[i] >= f.start && t[i] <= f.end) c[i] = SampleClass::kFixation;
  const auto& st = sim.recording.samples.eye(Eye::kLeft).status;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (st[i] == SampleStatus::kBlink) c[i] = SampleClass::kBlink;
  return c;
}

ingest::Simulation Sim(double rate, double noise, std::uint32_t seed = 5) {
  ingest::SimulationOptions o;
  o.duration_s = 30;
  o.rate_hz = rate;
  o.noise_deg = noise;
  o.seed = seed;
  return ingest::Simulate(o);
}

TEST(Ivt, FindsPlantedFixationsAtTobiiDefaults) {
  auto sim = Sim(300, 0.05);
  auto a = ComputeGazeAngles(sim.recording);
  ASSERT_TRUE(a.ok());
  Detection d = DetectIvt(*a, sim.recording, IvtOptions{});
  auto truth = Truth(sim);
  // The 20 ms velocity window reaches up to 10 ms (3 samples at 300 Hz) into each neighbouring
  // saccade, so fixations may lose a few samples at each end, which bounds the sample kappa.
  EXPECT_GT(CohensKappa(truth, d.labels, SampleClass::kFixation), 0.8);
  EXPECT_GT(CohensKappa(truth, d.labels, SampleClass::kBlink), 0.95);
  EventMatch m = MatchEvents(RunsOf(truth, SampleClass::kFixation), RunsOf(d.labels, SampleClass::kFixation));
  EXPECT_GT(m.f1, 0.95) << m.matched << " of " << m.reference << " planted, " << m.detected << " detected";
  EXPECT_LT(m.onset_rms_samples, 4.5);
  // Events carry the planted direction and the eyes.
  for (const ViewingEvent& e : d.events) {
    if (e.type != EventKind::kFixation) continue;
    EXPECT_TRUE(std::isfinite(e.eye_origin[0].x));
    EXPECT_LT(e.dispersion_deg, 0.5);
  }
}

TEST(Ivt, WindowedVelocitySurvivesNoiseThatBreaksSampleToSampleVelocity) {
  // 1000 Hz with 0.3° noise per axis: sample-to-sample velocities of ~600°/s in every fixation.
  auto sim = Sim(1000, 0.3);
  auto a = ComputeGazeAngles(sim.recording);
  ASSERT_TRUE(a.ok());
  auto truth = Truth(sim);
  // The textbook I-VT: adjacent-sample velocity, no smoothing, no merging. Noise alone moves the
  // gaze ~0.4° between i-1 and i+1, i.e. ~200°/s, far above 50°/s.
  IvtOptions raw;
  raw.noise_reduction = false;
  raw.merge = false;
  raw.velocity_window_ms = 1.0;  // adjacent samples only
  raw.threshold_deg_s = 50;
  const double k_raw = CohensKappa(truth, DetectIvt(*a, sim.recording, raw).labels, SampleClass::kFixation);
  IvtOptions windowed;  // Tobii's filter at 50°/s
  windowed.threshold_deg_s = 50;
  const double k_win =
      CohensKappa(truth, DetectIvt(*a, sim.recording, windowed).labels, SampleClass::kFixation);
  EXPECT_LT(k_raw, 0.3);
  EXPECT_GT(k_win, 0.8);
}

TEST(Ivt, HeadTurnWithSteadyWorldGazeIsOneFixationInTheWorldFrame) {
  Recording rec;
  rec.samples.Configure(Eye::kLeft, field::kRay);
  for (int i = 0; i < 300; ++i) {  // 1 s at 300 Hz, head turning at 60°/s, eyes counter-rotating
    const double t = i / 300.0, yaw = DegToRad(60 * t);
    GazeSample s;
    s.time = FromSeconds(t);
    s.eye(Eye::kLeft).direction = Vec3f(glm::angleAxis(-yaw, Vec3d(0, 1, 0)) * Vec3d(0, 0, -1));
    s.eye(Eye::kLeft).status = SampleStatus::kValid;
    rec.samples.Append(s);
    rec.head_poses.push_back({s.time, Rigid3d{glm::angleAxis(yaw, Vec3d(0, 1, 0)), Vec3d(0)}});
  }
  auto world = ComputeGazeAngles(rec);
  Detection dw = DetectIvt(*world, rec, IvtOptions{});
  ASSERT_EQ(dw.events.size(), 1u);
  EXPECT_EQ(dw.events[0].type, EventKind::kFixation);
  EXPECT_EQ(dw.events[0].last_sample - dw.events[0].first_sample + 1, 300);
  ASSERT_TRUE(dw.events[0].world_from_head.has_value());
  AngleOptions head;
  head.frame = GazeFrame::kHead;
  auto in_head = ComputeGazeAngles(rec, head);
  Detection dh = DetectIvt(*in_head, rec, IvtOptions{});
  for (const ViewingEvent& e : dh.events) EXPECT_NE(e.type, EventKind::kFixation);  // 60°/s > 30°/s
}

TEST(Ivt, GapFillJoinsAFixationAcrossShortLossButNotAcrossABlink) {
  Recording rec;
  rec.samples.Configure(Eye::kLeft, field::kRay);
  for (int i = 0; i < 200; ++i) {  // 200 Hz, one steady gaze; samples 90..99 (50 ms) lost
    GazeSample s;
    s.time = i * 5 * kNanosecondsPerMillisecond;
    s.eye(Eye::kLeft).direction = Vec3f(0, 0, -1);
    s.eye(Eye::kLeft).status = (i >= 90 && i < 100) ? SampleStatus::kLoss : SampleStatus::kValid;
    rec.samples.Append(s);
  }
  auto a = ComputeGazeAngles(rec);
  IvtOptions o;
  o.merge = false;
  auto count = [&](const Detection& d) {
    int n = 0;
    for (const ViewingEvent& e : d.events) n += e.type == EventKind::kFixation;
    return n;
  };
  EXPECT_EQ(count(DetectIvt(*a, rec, o)), 1);
  o.gap_fill = false;
  EXPECT_EQ(count(DetectIvt(*a, rec, o)), 2);
  // The same 50 ms as a blink: never filled, never merged across.
  for (int i = 90; i < 100; ++i)
    rec.samples.SetStatus(static_cast<std::size_t>(i), Eye::kLeft, SampleStatus::kBlink);
  auto b = ComputeGazeAngles(rec);
  IvtOptions fill;
  Detection d = DetectIvt(*b, rec, fill);
  EXPECT_EQ(count(d), 2);
  EXPECT_EQ(d.labels[95], SampleClass::kBlink);
  // The fixation means never see the lost samples: each is exactly straight ahead.
  for (const ViewingEvent& e : d.events) {
    if (e.type == EventKind::kFixation) {
      EXPECT_EQ(e.direction, Vec3d(0, 0, -1));
    }
  }
}

TEST(Ivt, DiscardShortAndDegenerateInputs) {
  Recording rec;
  rec.samples.Configure(Eye::kLeft, field::kRay);
  GazeSample s;
  s.eye(Eye::kLeft).direction = Vec3f(0, 0, -1);
  s.eye(Eye::kLeft).status = SampleStatus::kValid;
  rec.samples.Append(s);
  auto one = ComputeGazeAngles(rec);
  Detection d1 = DetectIvt(*one, rec, IvtOptions{});
  EXPECT_EQ(d1.labels[0], SampleClass::kUnclassified);  // a single sample has no velocity
  EXPECT_TRUE(d1.events.empty());
  for (int i = 1; i < 10; ++i) {  // 45 ms of fixation at 200 Hz: shorter than 60 ms
    s.time = i * 5 * kNanosecondsPerMillisecond;
    rec.samples.Append(s);
  }
  auto a = ComputeGazeAngles(rec);
  EXPECT_TRUE(DetectIvt(*a, rec, IvtOptions{}).events.empty());
  IvtOptions keep;
  keep.discard_short = false;
  EXPECT_EQ(DetectIvt(*a, rec, keep).events.size(), 1u);
  IvtOptions bad;
  bad.median_samples = 4;
  EXPECT_EQ(bad.Check(), "median_samples: must be odd, between 1 and 31");
}

TEST(Ivt, TinyAnglesUseAtan2) {
  // 0.005° steps at 1000 Hz = 5°/s: a fixation; acos(dot) would round the steps to 0 or jitter.
  Recording rec;
  rec.samples.Configure(Eye::kLeft, field::kRay);
  for (int i = 0; i < 100; ++i) {
    GazeSample s;
    s.time = i * kNanosecondsPerMillisecond;
    s.eye(Eye::kLeft).direction =
        Vec3f(glm::angleAxis(DegToRad(0.005 * i), Vec3d(0, 1, 0)) * Vec3d(0, 0, -1));
    s.eye(Eye::kLeft).status = SampleStatus::kValid;
    rec.samples.Append(s);
  }
  auto a = ComputeGazeAngles(rec);
  Detection d = DetectIvt(*a, rec, IvtOptions{});
  ASSERT_EQ(d.events.size(), 1u);
  EXPECT_NEAR(d.events[0].dispersion_deg, 0.25, 0.01);
}

TEST(Dwell, EveryValidSampleIsAnEventOfOneSamplePeriod) {
  auto sim = Sim(100, 0.05);
  auto a = ComputeGazeAngles(sim.recording);
  Detection d = Dwell(*a, sim.recording);
  EXPECT_EQ(d.events.size(), sim.recording.samples.size() - static_cast<std::size_t>(sim.blink_samples));
  EXPECT_EQ(d.events[0].duration, 10 * kNanosecondsPerMillisecond);
  EXPECT_EQ(d.events[0].first_sample, d.events[0].last_sample);
}

TEST(Presets, NamesSourcesAndOverrides) {
  auto p = FindPreset("pupil-3d");
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->config.method, "idt");
  EXPECT_EQ(p->config.idt.max_dispersion_deg, 1.5);
  EXPECT_EQ(p->config.idt.max_duration_ms, 220.0);
  EXPECT_EQ(FindPreset("tobii-glasses")->config.ivt.threshold_deg_s, 100.0);
  EXPECT_NE(FindPreset("tobi").status().message().find(
                "expected one of: tobii-ivt, tobii-glasses, pupil-3d, vr-idt, salvucci, ivdt, ivdt-pursuit"),
            std::string::npos);
  auto c = MakeDetectorConfig("", "tobii-ivt", {"threshold_deg_s=45", "gap_fill=false"});
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->ivt.threshold_deg_s, 45.0);
  EXPECT_FALSE(c->ivt.gap_fill);
  DetectorConfig q = *c;
  EXPECT_NE(SetOption("treshold_deg_s=45", &q)
                .message()
                .find("--set treshold_deg_s: unknown option for ivt (expected one of:"),
            std::string::npos);
  EXPECT_EQ(SetOption("threshold_deg_s=fast", &q).message(),
            "--set threshold_deg_s: expected a number, got 'fast'");
  EXPECT_EQ(SetOption("threshold_deg_s=-1", &q).message(),
            "--set threshold_deg_s: threshold_deg_s: must be > 0");
  EXPECT_EQ(MakeDetectorConfig("idt", "tobii-ivt", {}).status().message(),
            "--method idt: preset 'tobii-ivt' is an ivt preset");
  // Keys follow the method: max_dispersion_deg belongs to I-DT and I-VDT, not I-VT.
  EXPECT_FALSE(SetOption("max_dispersion_deg=2", &q).ok());
  auto v = MakeDetectorConfig("", "ivdt", {"max_dispersion_deg=2", "saccade_threshold_deg_s=80"});
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v->ivdt.idt.max_dispersion_deg, 2.0);
  EXPECT_EQ(v->ivdt.saccade_threshold_deg_s, 80.0);
}

}  // namespace
}  // namespace regard::fixations
