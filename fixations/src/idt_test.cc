#include <gtest/gtest.h>

#include <random>

#include "regard/fixations/agreement.h"
#include "regard/fixations/detect.h"
#include "regard/ingest/synthetic.h"

namespace regard::fixations {
namespace {

Recording Steps(const std::vector<std::pair<double, double>>& ms_and_deg) {  // (time ms, azimuth deg)
  Recording rec;
  rec.samples.Configure(Eye::kLeft, field::kRay);
  for (auto [ms, az] : ms_and_deg) {
    GazeSample s;
    s.time = FromMilliseconds(ms);
    s.eye(Eye::kLeft).direction = AzimuthElevationToDirection(az, 0);
    s.eye(Eye::kLeft).status = SampleStatus::kValid;
    rec.samples.Append(s);
  }
  return rec;
}

TEST(Idt, FindsPlantedFixations) {
  ingest::SimulationOptions o;
  o.duration_s = 30;
  o.rate_hz = 250;
  o.noise_deg = 0.05;
  auto sim = ingest::Simulate(o);
  auto a = ComputeGazeAngles(sim.recording);
  ASSERT_TRUE(a.ok());
  IdtOptions idt;  // Salvucci: 1°, 100 ms
  Detection d = DetectIdt(*a, sim.recording, idt);
  std::vector<Interval> planted;
  for (const auto& f : sim.fixations) {
    const auto& t = sim.recording.samples.time();
    planted.push_back({std::lower_bound(t.begin(), t.end(), f.start) - t.begin(),
                       std::upper_bound(t.begin(), t.end(), f.end) - t.begin() - 1});
  }
  EventMatch m = MatchEvents(planted, RunsOf(d.labels, SampleClass::kFixation));
  EXPECT_GT(m.f1, 0.95) << m.matched << "/" << m.reference << " vs " << m.detected;
  EXPECT_LT(m.onset_rms_samples, 3.0);
}

TEST(Idt, NeverIncludesTheSampleThatBrokeTheThreshold) {
  // 40 samples at 0° then a jump to 0.9° at 10 ms steps: with a 1° sum-of-ranges threshold the
  // sample at 0.9° fits and the next one at 1.2° does not.
  std::vector<std::pair<double, double>> p;
  for (int i = 0; i < 40; ++i) p.push_back({i * 10.0, 0.0});
  p.push_back({400, 0.9});
  p.push_back({410, 1.2});
  for (int i = 0; i < 5; ++i) p.push_back({420 + i * 10.0, 5.0});
  Recording rec = Steps(p);
  auto a = ComputeGazeAngles(rec);
  Detection d = DetectIdt(*a, rec, IdtOptions{});
  ASSERT_GE(d.events.size(), 1u);
  EXPECT_EQ(d.events[0].first_sample, 0);
  EXPECT_EQ(d.events[0].last_sample, 40);  // includes 0.9°, stops before 1.2°
  EXPECT_EQ(d.labels[41], SampleClass::kUnclassified);
}

TEST(Idt, MaximumDurationSplitsAndIrregularSamplingWorks) {
  std::vector<std::pair<double, double>> p;
  double t = 0;
  for (int i = 0; i < 100; ++i) {
    p.push_back({t, 0.0});
    t += (i % 3 == 0) ? 7.0 : 2.0;  // irregular steps (Pupil Core-like)
  }
  Recording rec = Steps(p);
  auto a = ComputeGazeAngles(rec);
  IdtOptions o;
  o.min_duration_ms = 80;
  o.max_duration_ms = 220;
  Detection d = DetectIdt(*a, rec, o);
  ASSERT_GE(d.events.size(), 2u);
  for (const ViewingEvent& e : d.events) EXPECT_LE(ToMilliseconds(e.duration), 220.0 + 7.0);
  o.max_duration_ms = 0;
  EXPECT_EQ(DetectIdt(*a, rec, o).events.size(), 1u);
}

TEST(Idt, AllInvalidAndGapsLongerThanAllowed) {
  Recording rec = Steps({{0, 0}, {10, 0}, {20, 0}});
  for (std::size_t i = 0; i < 3; ++i) rec.samples.SetStatus(i, Eye::kLeft, SampleStatus::kLoss);
  auto a = ComputeGazeAngles(rec);
  Detection d = DetectIdt(*a, rec, IdtOptions{});
  EXPECT_TRUE(d.events.empty() || d.events[0].type == EventKind::kBlink);
  // Two 60 ms halves separated by a 100 ms gap: neither half alone reaches 100 ms.
  std::vector<std::pair<double, double>> p;
  for (int i = 0; i < 6; ++i) p.push_back({i * 10.0, 0.0});
  for (int i = 0; i < 6; ++i) p.push_back({150 + i * 10.0, 0.0});
  Recording gap = Steps(p);
  auto g = ComputeGazeAngles(gap);
  EXPECT_TRUE(DetectIdt(*g, gap, IdtOptions{}).events.empty());
  IdtOptions lenient;
  lenient.max_gap_ms = 100;
  EXPECT_EQ(DetectIdt(*g, gap, lenient).events.size(), 1u);
}

TEST(Idt, WorldDirectionsTowardTheFloorKeepTheirDispersion) {
  // Looking 80° down (a kitchen counter): a 0.6° horizontal spread must read as about 0.6°, not the
  // ~3.5° an azimuth/elevation range would give near the pole.
  Recording rec;
  rec.samples.Configure(Eye::kLeft, field::kRay);
  const Vec3d down = glm::normalize(Vec3d(0, -std::sin(DegToRad(80)), -std::cos(DegToRad(80))));
  const Vec3d side = glm::normalize(glm::cross(down, Vec3d(0, 1, 0)));
  for (int i = 0; i < 30; ++i) {
    GazeSample s;
    s.time = i * 10 * kNanosecondsPerMillisecond;
    const double off = DegToRad(0.6) * ((i % 2) ? 0.5 : -0.5);
    s.eye(Eye::kLeft).direction = Vec3f(glm::angleAxis(off, glm::cross(side, down)) * down);
    s.eye(Eye::kLeft).status = SampleStatus::kValid;
    rec.samples.Append(s);
  }
  auto a = ComputeGazeAngles(rec);
  IdtOptions o;
  o.max_dispersion_deg = 0.7;
  Detection d = DetectIdt(*a, rec, o);
  ASSERT_EQ(d.events.size(), 1u);
  EXPECT_EQ(d.events[0].last_sample, 29);
}

}  // namespace
}  // namespace regard::fixations

namespace regard::fixations {
namespace {

TEST(Ivdt, LabelsSmoothPursuitThatIvtCallsFixation) {
  // 500 Hz: 300 ms fixation at 0°, 600 ms pursuit at 20°/s (to 12°), a 30 ms saccade to 20°, 300 ms
  // fixation. (At 10°/s the gaze moves 1.1° in I-VDT's 110 ms window, inside its 1.35° dispersion:
  // the published defaults call such slow pursuit fixation.)
  std::vector<std::pair<double, double>> p;
  std::vector<SampleClass> truth;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.03);
  auto add = [&](double ms, double az, SampleClass c) {
    p.push_back({ms, az + noise(rng)});
    truth.push_back(c);
  };
  double t = 0;
  for (; t < 300; t += 2) add(t, 0, SampleClass::kFixation);
  for (double u = 0; u < 600; u += 2, t += 2) add(t, 20 * u / 1000, SampleClass::kPursuit);
  for (double u = 0; u < 30; u += 2, t += 2) add(t, 12 + 8 * u / 30, SampleClass::kSaccade);
  for (double u = 0; u < 300; u += 2, t += 2) add(t, 20, SampleClass::kFixation);
  Recording rec = Steps(p);
  auto a = ComputeGazeAngles(rec);
  Detection v = DetectIvdt(*a, rec, IvdtOptions{});
  EXPECT_GT(CohensKappa(truth, v.labels, SampleClass::kPursuit), 0.8);
  EXPECT_GT(CohensKappa(truth, v.labels, SampleClass::kFixation), 0.8);
  int pursuits = 0;
  for (const ViewingEvent& e : v.events) pursuits += e.type == EventKind::kPursuit;
  EXPECT_EQ(pursuits, 1);
  // A velocity threshold alone (30°/s) sees 20°/s pursuit as fixation.
  Detection i = DetectIvt(*a, rec, IvtOptions{});
  EXPECT_LT(CohensKappa(truth, i.labels, SampleClass::kFixation), 0.3);
}

}  // namespace
}  // namespace regard::fixations

namespace regard::fixations {
namespace {

TEST(NoEventSpansAPause, RecordingBlocksAndBackwardStepsSplitEvents) {
  // Two 300 ms blocks of steady gaze at 500 Hz, 5 s apart (EyeLink START/END), then a block whose
  // clock stepped back.
  std::vector<std::pair<double, double>> p;
  for (int i = 0; i < 150; ++i) p.push_back({i * 2.0, 0.0});
  for (int i = 0; i < 150; ++i) p.push_back({5300 + i * 2.0, 0.0});
  for (int i = 0; i < 150; ++i) p.push_back({1000 + i * 2.0, 0.0});
  Recording rec = Steps(p);
  auto a = ComputeGazeAngles(rec);
  for (const Detection& d : {DetectIvt(*a, rec, IvtOptions{}), DetectIdt(*a, rec, IdtOptions{}),
                             DetectIvdt(*a, rec, IvdtOptions{})}) {
    int fixations = 0;
    for (const ViewingEvent& e : d.events) {
      fixations += e.type == EventKind::kFixation;
      EXPECT_GT(e.duration, 0) << d.method;
      EXPECT_LT(ToMilliseconds(e.duration), 400.0) << d.method;
    }
    EXPECT_EQ(fixations, 3) << d.method;
  }
}

}  // namespace
}  // namespace regard::fixations
