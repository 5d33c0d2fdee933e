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

// Salvucci & Goldberg's I-DT verbatim, with the maximum pairwise angle recomputed from scratch for
// every window: the reference the incremental version must reproduce sample for sample.
std::vector<char> BruteForceMaxAngleIdt(const std::vector<Vec3d>& d, const std::vector<double>& ms,
                                        double threshold_deg, double min_ms) {
  const std::size_t n = d.size();
  const double period = 2.0;  // the median step of the generator below
  auto dispersion_ok = [&](std::size_t i, std::size_t j) {
    for (std::size_t p = i; p <= j; ++p)
      for (std::size_t q = p + 1; q <= j; ++q)
        if (RadToDeg(std::acos(std::clamp(glm::dot(d[p], d[q]), -1.0, 1.0))) > threshold_deg) return false;
    return true;
  };
  std::vector<char> fixation(n, 0);
  std::size_t i = 0;
  while (i < n) {
    std::size_t j = i;
    while (j + 1 < n && ms[j] - ms[i] + period < min_ms) ++j;
    if (ms[j] - ms[i] + period < min_ms) break;
    if (!dispersion_ok(i, j)) {
      ++i;
      continue;
    }
    while (j + 1 < n && dispersion_ok(i, j + 1)) ++j;
    for (std::size_t k = i; k <= j; ++k) fixation[k] = 1;
    i = j + 1;
  }
  return fixation;
}

TEST(Idt, MaxAngleMatchesABruteForceReferenceSampleForSample) {
  // Fixations with 0.12° noise (their diameters straddle the thresholds, so the exact hull test
  // runs often), saccades of 2-30°, irregular 1-3 ms steps, gaze from 85° down to 60° up.
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.12);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Recording rec;
  rec.samples.Configure(Eye::kLeft, field::kRay);
  std::vector<Vec3d> dirs;
  std::vector<double> ms;
  double t = 0, az = 0, el = -85;
  while (dirs.size() < 6000) {
    const int samples = 20 + static_cast<int>(u(rng) * 200);
    for (int k = 0; k < samples; ++k) {
      // Noise on the tangent plane of the fixation centre, so it is isotropic near the pole too.
      const Vec3d c(AzimuthElevationToDirection(az, el));
      const Vec3d e1 = glm::normalize(glm::cross(c, Vec3d(0, 1, 0)));
      const Vec3d e2 = glm::cross(e1, c);
      dirs.push_back(glm::normalize(c + DegToRad(noise(rng)) * e1 + DegToRad(noise(rng)) * e2));
      ms.push_back(t);
      t += 1.0 + std::floor(u(rng) * 3.0);
    }
    az += (u(rng) - 0.5) * 40.0;
    el = std::clamp(el + (u(rng) - 0.3) * 30.0, -85.0, 60.0);
  }
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    GazeSample s;
    s.time = FromMilliseconds(ms[k]);
    s.eye(Eye::kLeft).direction = Vec3f(dirs[k]);
    s.eye(Eye::kLeft).status = SampleStatus::kValid;
    rec.samples.Append(s);
    dirs[k] = Vec3d(Vec3f(dirs[k]));  // the float directions the detector sees
  }
  auto a = ComputeGazeAngles(rec);
  ASSERT_TRUE(a.ok());
  ASSERT_DOUBLE_EQ(ToMilliseconds(a->sample_period), 2.0);
  for (auto [threshold, min_ms] : {std::pair{1.0, 100.0}, {1.5, 80.0}, {0.5, 40.0}}) {
    IdtOptions o;
    o.dispersion = Dispersion::kMaxAngle;
    o.max_dispersion_deg = threshold;
    o.min_duration_ms = min_ms;
    o.max_gap_ms = 10;
    const std::vector<char> want = BruteForceMaxAngleIdt(dirs, ms, threshold, min_ms);
    Detection d = DetectIdt(*a, rec, o);
    std::size_t differ = 0, fixated = 0;
    for (std::size_t k = 0; k < dirs.size(); ++k) {
      differ += (d.labels[k] == SampleClass::kFixation) != (want[k] == 1);
      fixated += want[k];
    }
    EXPECT_EQ(differ, 0u) << threshold << "° " << min_ms << " ms";
    EXPECT_GT(fixated, dirs.size() / 4) << "the reference must find fixations to compare";
  }
}

TEST(Idt, MaxAngleReadsADiagonalAsItsLength) {
  // A 0.9° drift along the diagonal: its x + y ranges sum to 0.9·√2 = 1.27°, its largest angle is
  // 0.9°. With a 1° threshold only the pairwise measure keeps it one fixation.
  Recording rec;
  rec.samples.Configure(Eye::kLeft, field::kRay);
  for (int i = 0; i < 50; ++i) {
    const double s = 0.9 * i / 49.0 / std::sqrt(2.0);
    GazeSample g;
    g.time = FromMilliseconds(i * 4.0);
    g.eye(Eye::kLeft).direction = AzimuthElevationToDirection(10 + s, 5 + s);
    g.eye(Eye::kLeft).status = SampleStatus::kValid;
    rec.samples.Append(g);
  }
  auto a = ComputeGazeAngles(rec);
  IdtOptions o;
  o.min_duration_ms = 100;
  o.dispersion = Dispersion::kMaxAngle;
  Detection pairwise = DetectIdt(*a, rec, o);
  ASSERT_EQ(pairwise.events.size(), 1u);
  EXPECT_EQ(pairwise.events[0].last_sample, 49);
  o.dispersion = Dispersion::kRanges;
  Detection ranges = DetectIdt(*a, rec, o);
  ASSERT_GE(ranges.events.size(), 1u);
  EXPECT_LT(ranges.events[0].last_sample, 49);
}

TEST(Idt, DispersionNamesRoundTrip) {
  for (Dispersion d : {Dispersion::kRanges, Dispersion::kMaxAngle}) {
    Dispersion back = d == Dispersion::kRanges ? Dispersion::kMaxAngle : Dispersion::kRanges;
    ASSERT_TRUE(ParseDispersion(DispersionName(d), &back));
    EXPECT_EQ(back, d);
  }
  Dispersion d = Dispersion::kRanges;
  EXPECT_FALSE(ParseDispersion("max_angle", &d));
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
