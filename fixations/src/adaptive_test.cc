#include <gtest/gtest.h>

#include <random>

#include "internal.h"
#include "regard/fixations/agreement.h"
#include "regard/fixations/detect.h"

namespace regard::fixations {
namespace {

// A planted recording: fixations, main-sequence saccades each ending in a damped oscillation (a
// PSO), and smooth pursuits, with white noise whose level may change over time; truth per sample.
struct Planted {
  Recording recording;
  std::vector<SampleClass> truth;
};

struct Piece {
  SampleClass kind;
  double start_s, end_s;
  double az0, el0, az1, el1;  // degrees at start and end (fixation: the same)
};

struct PlantOptions {
  double rate_hz = 500;
  double duration_s = 30;
  double jitter = 0;           // sample times off their grid by up to ± jitter/2 periods
  double noise_deg = 0.03;     // per axis, σ
  double noisy_after_s = 1e9;  // from this time on the noise is `noisy_deg`
  double noisy_deg = 0.03;
  bool pursuit = true;
  double blink_every_s = 0;  // a 150 ms loss (a blink) at the start of each such interval
  double drift_deg_s = 0;    // fixations drift at this speed in a random direction
  double pursuit_min_deg_s = 8, pursuit_max_deg_s = 20;
  int pursuit_every = 3;  // a pursuit after every n-th saccade
  std::uint32_t seed = 3;
};

// The script of pieces: fixation, saccade + PSO, and (with pursuit) every third movement a pursuit.
std::vector<Piece> Script(const PlantOptions& o) {
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Piece> s;
  double t = 0, az = 0, el = 0;
  int k = 0;
  while (t < o.duration_s) {
    const double fix = 0.18 + 0.25 * u(rng), drift = 2 * kPi * u(rng);
    const double daz = o.drift_deg_s * fix * std::cos(drift), del = o.drift_deg_s * fix * std::sin(drift);
    s.push_back({SampleClass::kFixation, t, t + fix, az, el, az + daz, el + del});
    t += fix;
    az += daz, el += del;
    double naz, nel;
    do {
      naz = -12 + 24 * u(rng), nel = -9 + 18 * u(rng);
    } while (std::hypot(naz - az, nel - el) < 4);
    const double amp = std::hypot(naz - az, nel - el), dur = (2.2 * amp + 21) * 1e-3;
    s.push_back({SampleClass::kSaccade, t, t + dur, az, el, naz, nel});
    t += dur;
    s.push_back({SampleClass::kPso, t, t + 0.024, naz, nel, naz, nel});
    t += 0.024;
    az = naz, el = nel;
    if (o.pursuit && ++k % o.pursuit_every == 0) {
      const double fix2 = 0.1 + 0.1 * u(rng);
      s.push_back({SampleClass::kFixation, t, t + fix2, az, el, az, el});
      t += fix2;
      const double len = 0.4 + 0.4 * u(rng), dir = 2 * kPi * u(rng),
                   speed = o.pursuit_min_deg_s + (o.pursuit_max_deg_s - o.pursuit_min_deg_s) * u(rng);
      double paz = az + speed * len * std::cos(dir), pel = el + speed * len * std::sin(dir);
      paz = std::clamp(paz, -14.0, 14.0), pel = std::clamp(pel, -11.0, 11.0);
      s.push_back({SampleClass::kPursuit, t, t + len, az, el, paz, pel});
      t += len;
      az = paz, el = pel;
    }
  }
  return s;
}

// Gaze at time t (seconds) of a piece: a (1 - cos) velocity profile for saccades, constant velocity
// for pursuits and drifting fixations, a damped 25 Hz oscillation of 6 % of the saccade's size for PSOs.
void GazeOf(const Piece& p, const Piece* before, double t, double* az, double* el) {
  const double u = (t - p.start_s) / (p.end_s - p.start_s);
  if (p.kind == SampleClass::kSaccade) {
    const double w = u - std::sin(2 * kPi * u) / (2 * kPi);
    *az = p.az0 + w * (p.az1 - p.az0), *el = p.el0 + w * (p.el1 - p.el0);
  } else if (p.kind == SampleClass::kPursuit || p.kind == SampleClass::kFixation) {
    *az = p.az0 + u * (p.az1 - p.az0), *el = p.el0 + u * (p.el1 - p.el0);
  } else if (p.kind == SampleClass::kPso && before) {
    const double dt = t - p.start_s, a = 0.06 * std::exp(-dt / 0.008) * std::sin(2 * kPi * 25 * dt);
    *az = p.az0 + a * (before->az1 - before->az0), *el = p.el0 + a * (before->el1 - before->el0);
  } else {
    *az = p.az0, *el = p.el0;
  }
}

Planted Plant(const PlantOptions& o) {
  const std::vector<Piece> script = Script(o);
  std::mt19937 rng(o.seed + 1);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  Planted p;
  p.recording.samples.Configure(Eye::kLeft, field::kRay);
  std::size_t piece = 0;
  for (std::int64_t k = 0;; ++k) {
    const double t = (static_cast<double>(k) + o.jitter * u(rng)) / o.rate_hz;
    if (t >= o.duration_s) break;
    while (piece + 1 < script.size() && t >= script[piece].end_s) ++piece;
    double az, el;
    GazeOf(script[piece], piece > 0 ? &script[piece - 1] : nullptr, t, &az, &el);
    const double sigma = t >= o.noisy_after_s ? o.noisy_deg : o.noise_deg;
    GazeSample s;
    s.time = static_cast<Timestamp>(t * 1e9);
    const bool blink = o.blink_every_s > 0 && std::fmod(t, o.blink_every_s) < 0.15;
    s.eye(Eye::kLeft).direction = AzimuthElevationToDirection(az + sigma * g(rng), el + sigma * g(rng));
    s.eye(Eye::kLeft).status = blink ? SampleStatus::kBlink : SampleStatus::kValid;
    if (blink) s.eye(Eye::kLeft).direction = Vec3f(kNaN);
    p.recording.samples.Append(s);
    p.truth.push_back(blink ? SampleClass::kBlink : script[piece].kind);
  }
  return p;
}

AdaptiveOptions Remodnav() { return FindPreset("remodnav")->config.adaptive; }

Detection Detected(const Planted& p, const AdaptiveOptions& o) {
  auto a = ComputeGazeAngles(p.recording);
  EXPECT_TRUE(a.ok());
  return DetectAdaptive(*a, p.recording, o);
}

double Kappa(const Planted& p, const Detection& d, SampleClass c) {
  return CohensKappa(p.truth, d.labels, c);
}

TEST(Adaptive, FindsPlantedFixationsSaccadesOscillationsAndPursuits) {
  const Planted p = Plant({});
  const Detection d = Detected(p, Remodnav());
  EXPECT_EQ(d.method, "adaptive");
  // Measured: 0.96, 0.92, 0.998, 0.56 (PSO: the oscillation's first and last few samples move
  // less than the noise).
  EXPECT_GT(Kappa(p, d, SampleClass::kFixation), 0.93);
  EXPECT_GT(Kappa(p, d, SampleClass::kSaccade), 0.88);
  EXPECT_GT(Kappa(p, d, SampleClass::kPursuit), 0.97);
  EXPECT_GT(Kappa(p, d, SampleClass::kPso), 0.5);
  // Events: one per planted fixation, saccade and pursuit (Hooge et al.'s matching).
  for (SampleClass c : {SampleClass::kFixation, SampleClass::kSaccade, SampleClass::kPursuit}) {
    const EventMatch m = MatchEvents(RunsOf(p.truth, c), EventIntervals(d.events, KindOf(c)));
    EXPECT_GT(m.f1, 0.98) << ToString(c) << ": " << m.matched << " of " << m.reference << ", " << m.detected
                          << " detected";
  }
  // PSO events follow saccades and are never longer than max_pso_ms.
  for (const ViewingEvent& e : d.events)
    if (e.type == EventKind::kPso) {
      EXPECT_LE(ToMilliseconds(e.duration), 40.0 + 2.0);
    }
}

TEST(Adaptive, WithoutPursuitEveryIntersaccadicStretchIsAFixation) {
  PlantOptions po;
  po.pursuit = false;
  const Planted p = Plant(po);
  const Detection d = Detected(p, FindPreset("nh2010")->config.adaptive);
  for (SampleClass c : d.labels) EXPECT_NE(c, SampleClass::kPursuit);
  EXPECT_GT(Kappa(p, d, SampleClass::kFixation), 0.92);  // measured 0.946
  EXPECT_GT(Kappa(p, d, SampleClass::kSaccade), 0.87);   // 0.902
}

// pursuit_relative: a recording of fast pursuits (15-25°/s, after every saccade) whose fixations
// drift at 2.5°/s, and one of slow pursuits (3-5°/s) whose fixations drift at 0.5°/s. A fixed
// 1.5°/s threshold calls the first's drift pursuit; half the recording's pursuit speed keeps both
// right. Where drifting fixations take more time than pursuits, it is no worse than the fixed one.
TEST(Adaptive, APursuitThresholdRelativeToTheRecordingsPursuitsFitsFastAndSlowOnes) {
  PlantOptions fast, slow;
  fast.drift_deg_s = 2.5, fast.pursuit_min_deg_s = 15, fast.pursuit_max_deg_s = 25, fast.pursuit_every = 1;
  slow.drift_deg_s = 0.5, slow.pursuit_min_deg_s = 3, slow.pursuit_max_deg_s = 5, slow.pursuit_every = 1;
  AdaptiveOptions fixed = FindPreset("adaptive-moving")->config.adaptive, relative = fixed;
  fixed.pursuit_relative = 0;
  EXPECT_EQ(relative.pursuit_relative, 0.5);
  const Planted pf = Plant(fast), ps = Plant(slow);
  EXPECT_LT(Kappa(pf, Detected(pf, fixed), SampleClass::kFixation), 0.6) << "drift called pursuit";
  // Measured 0.79 and 0.83: the 400 ms window blurs the 100-200 ms fixations between a saccade
  // and a pursuit.
  EXPECT_GT(Kappa(pf, Detected(pf, relative), SampleClass::kFixation), 0.75);
  EXPECT_GT(Kappa(pf, Detected(pf, relative), SampleClass::kPursuit), 0.78);
  for (const AdaptiveOptions& o : {fixed, relative}) {  // slow pursuits: both thresholds stay low
    const Detection d = Detected(ps, o);
    EXPECT_GT(Kappa(ps, d, SampleClass::kPursuit), 0.78);   // 0.82, 0.84
    EXPECT_GT(Kappa(ps, d, SampleClass::kFixation), 0.75);  // 0.79, 0.81
  }
  fast.pursuit_every = 3;  // drift takes more time than pursuit
  const Planted pd = Plant(fast);
  EXPECT_GE(Kappa(pd, Detected(pd, relative), SampleClass::kFixation),
            Kappa(pd, Detected(pd, fixed), SampleClass::kFixation) - 0.02);
}

TEST(Adaptive, ThresholdsFollowNoiseThatChangesWithinARecording) {
  // Quiet for 15 s, then five times the noise (0.1° per axis, RMS sample-to-sample 0.28°).
  PlantOptions po;
  po.noise_deg = 0.02;
  po.noisy_after_s = 15;
  po.noisy_deg = 0.1;
  po.pursuit = false;
  const Planted p = Plant(po);
  AdaptiveOptions o = Remodnav();
  o.pursuit_threshold_deg_s = 0;
  const Detection d = Detected(p, o);
  // Per half; the oscillations (6 % of the saccade, 24 ms) are left out of the count: in the
  // noisy half they drown in the noise and are called fixation, as a coder would.
  auto half = [&](bool noisy, SampleClass c) {
    std::vector<SampleClass> t, l;
    const auto& time = p.recording.samples.time();
    for (std::size_t i = 0; i < d.labels.size(); ++i)
      if ((time[i] >= FromSeconds(15)) == noisy && p.truth[i] != SampleClass::kPso)
        t.push_back(p.truth[i]), l.push_back(d.labels[i]);
    return std::pair{CohensKappa(t, l, c), MatchEvents(RunsOf(t, c), RunsOf(l, c)).f1};
  };
  for (bool noisy : {false, true}) {
    EXPECT_GT(half(noisy, SampleClass::kFixation).first, 0.93) << (noisy ? "noisy" : "quiet");  // 0.97, 0.96
    EXPECT_GT(half(noisy, SampleClass::kSaccade).second, 0.95) << (noisy ? "noisy" : "quiet");
  }
  EXPECT_GT(half(false, SampleClass::kSaccade).first, 0.93);  // 0.97
}

TEST(Adaptive, WorksFrom30To2000HzAndOnIrregularSampling) {
  for (double rate : {30.0, 60.0, 120.0, 250.0, 1000.0, 2000.0}) {
    PlantOptions po;
    po.rate_hz = rate;
    po.duration_s = rate > 1000 ? 10 : 30;
    po.jitter = 0.6;  // up to ±30 % of a period off the grid
    const Planted p = Plant(po);
    const Detection d = Detected(p, Remodnav());
    ASSERT_EQ(d.labels.size(), p.truth.size());
    const double k = Kappa(p, d, SampleClass::kFixation);
    // Measured 0.72 at 30 Hz (a saccade spans one or two samples), 0.86 at 60, then 0.90-0.95.
    EXPECT_GT(k, rate < 50 ? 0.65 : rate < 100 ? 0.8 : 0.87) << rate << " Hz";
    auto said = [&](const char* what) {
      for (const std::string& w : d.warnings)
        if (w.find(what) != std::string::npos) return true;
      return false;
    };
    EXPECT_EQ(said("Savitzky-Golay"), rate <= 250) << rate << " Hz";  // 19 ms: < 5 samples below 263 Hz
    EXPECT_EQ(said("oscillations are labelled roughly"), rate < 200) << rate << " Hz";  // 40 ms, 8
  }
}

TEST(Adaptive, BlinksAndGapsSplitEventsAndNothingSpansThem) {
  PlantOptions po;
  po.blink_every_s = 3;
  const Planted p = Plant(po);
  const Detection d = Detected(p, Remodnav());
  EXPECT_GT(Kappa(p, d, SampleClass::kBlink), 0.99);
  EXPECT_GT(Kappa(p, d, SampleClass::kFixation), 0.93);  // 0.963
  for (const ViewingEvent& e : d.events) {
    if (e.type == EventKind::kBlink) continue;
    for (std::int64_t i = e.first_sample; i <= e.last_sample; ++i)
      ASSERT_NE(d.labels[static_cast<std::size_t>(i)], SampleClass::kBlink)
          << ToString(e.type) << " at " << i;
  }
}

TEST(Adaptive, NoiselessAndConstantInputIsOneFixation) {
  Recording rec;
  rec.samples.Configure(Eye::kLeft, field::kRay);
  for (int i = 0; i < 500; ++i) {
    GazeSample s;
    s.time = FromMilliseconds(2.0 * i);
    s.eye(Eye::kLeft).direction = AzimuthElevationToDirection(3, -2);
    s.eye(Eye::kLeft).status = SampleStatus::kValid;
    rec.samples.Append(s);
  }
  auto a = ComputeGazeAngles(rec);
  const Detection d = DetectAdaptive(*a, rec, Remodnav());
  ASSERT_EQ(d.events.size(), 1u);
  EXPECT_EQ(d.events[0].type, EventKind::kFixation);
  EXPECT_EQ(d.events[0].first_sample, 0);
  EXPECT_EQ(d.events[0].last_sample, 499);
}

TEST(Adaptive, DegenerateInputsGiveNoEventsOrOneAndNeverCrash) {
  auto run = [](const std::vector<std::pair<double, bool>>& ms_valid) {
    Recording rec;
    rec.samples.Configure(Eye::kLeft, field::kRay);
    for (auto [ms, valid] : ms_valid) {
      GazeSample s;
      s.time = FromMilliseconds(ms);
      s.eye(Eye::kLeft).direction = valid ? Vec3f(0, 0, -1) : Vec3f(kNaN);
      s.eye(Eye::kLeft).status = valid ? SampleStatus::kValid : SampleStatus::kLoss;
      rec.samples.Append(s);
    }
    auto a = ComputeGazeAngles(rec);
    EXPECT_TRUE(a.ok());
    return DetectAdaptive(*a, rec, Remodnav());
  };
  EXPECT_TRUE(run({}).events.empty());
  EXPECT_TRUE(run({{0, true}}).events.empty());  // one sample: shorter than any fixation
  std::vector<std::pair<double, bool>> lost, same_time, backwards;
  for (int i = 0; i < 300; ++i) {
    lost.push_back({2.0 * i, false});
    same_time.push_back({0.0, true});
    backwards.push_back({600.0 - 2.0 * i, true});
  }
  for (const ViewingEvent& e : run(lost).events) EXPECT_EQ(e.type, EventKind::kBlink);
  for (const auto* input : {&same_time, &backwards}) {
    const Detection d = run(*input);
    ASSERT_EQ(d.labels.size(), 300u);
    for (const ViewingEvent& e : d.events) EXPECT_NE(e.type, EventKind::kSaccade);
  }
}

// The MAD on sorted values, ties at the median included (a fuzzed recording found the walk reading
// past the end where values equal to the median sat below the middle), each array exactly sized.
TEST(Adaptive, MedianAndMadOfSortedValuesWithTies) {
  auto of = [](std::vector<float> v) {
    double median = -1, mad = -1;
    detail::MedianAndMad(v.data(), v.size(), &median, &mad);
    return std::pair{median, mad};
  };
  EXPECT_EQ(of({0, 0, 0, 0}), (std::pair{0.0, 0.0}));
  EXPECT_EQ(of({0, 0, 0, 0, 0}), (std::pair{0.0, 0.0}));
  EXPECT_EQ(of({1, 2, 3, 4, 100}), (std::pair{3.0, 1.0}));      // deviations 2 1 0 1 97
  EXPECT_EQ(of({1, 1, 2, 2, 4, 6, 9}), (std::pair{2.0, 1.0}));  // 1 1 0 0 2 4 7
  EXPECT_EQ(of({0, 5, 5, 5, 5, 9}), (std::pair{5.0, 0.0}));
  EXPECT_EQ(of({1, 2, 3, 4}), (std::pair{2.5, 1.0}));  // 1.5 0.5 0.5 1.5
  EXPECT_EQ(of({7}), (std::pair{7.0, 0.0}));
}

TEST(Adaptive, OptionsAreCheckedAndSetByKey) {
  auto c =
      MakeDetectorConfig("", "remodnav", {"noise_factor=4", "pursuit_threshold_deg_s=0", "robust=false"});
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->method, "adaptive");
  EXPECT_EQ(c->adaptive.noise_factor, 4.0);
  EXPECT_EQ(c->adaptive.pursuit_threshold_deg_s, 0.0);
  EXPECT_FALSE(c->adaptive.robust);
  auto bad = MakeDetectorConfig("adaptive", "", {"noise_factor=-1"});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("noise_factor: must be > 0"), std::string::npos)
      << bad.status().message();
  auto unknown = MakeDetectorConfig("adaptive", "", {"threshold_deg_s=30"});
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("pursuit_window_ms"), std::string::npos);  // the keys are listed
  // Every key reads back its value.
  bool found = false;
  for (const auto& [key, value] : OptionValues(*c))
    if (key == "noise_factor") {
      found = true;
      EXPECT_EQ(value, "4");
    }
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace regard::fixations
