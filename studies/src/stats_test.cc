#include "regard/studies/stats.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

namespace regard::studies {
namespace {

ViewingEvent Fix(double onset_s, double dur_s, const std::string& object,
                 EventKind k = EventKind::kFixation) {
  ViewingEvent e;
  e.type = k;
  e.start = FromSeconds(10.0 + onset_s);  // the recording starts at 10 s
  e.duration = FromSeconds(dur_s);
  e.object = object;
  return e;
}

TEST(MeasureObjects, CountsDwellVisitsAndFirstFixations) {
  const std::vector<ViewingEvent> events = {Fix(1.0, 0.2, "a"),
                                            Fix(1.3, 0.3, "a"),
                                            Fix(1.7, 0.1, "", EventKind::kSaccade),
                                            Fix(1.8, 0.25, "b"),
                                            Fix(2.2, 0.5, "a"),
                                            Fix(2.8, 0.1, ""),
                                            Fix(3.0, 0.4, "a"),
                                            Fix(3.5, 0.2, "x", EventKind::kBlink)};
  const auto m = MeasureObjects(events, FromSeconds(10.0));
  ASSERT_EQ(m.size(), 2u);
  const ObjectMeasures& a = m.at("a");
  EXPECT_NEAR(a.dwell_s, 0.2 + 0.3 + 0.5 + 0.4, 1e-9);
  EXPECT_EQ(a.fixations, 4);
  EXPECT_NEAR(a.time_to_first_s, 1.0, 1e-9);
  EXPECT_NEAR(a.first_fixation_s, 0.2, 1e-9);
  EXPECT_EQ(a.visits, 3);  // a a | b | a | (nothing) | a
  const ObjectMeasures& b = m.at("b");
  EXPECT_EQ(b.visits, 1);
  EXPECT_NEAR(b.time_to_first_s, 1.8, 1e-9);
  EXPECT_NEAR(a.share + b.share, 1.0, 1e-12);
  EXPECT_NEAR(b.share, 0.25 / 1.65, 1e-12);
  const auto list = MeasureList(a);
  ASSERT_EQ(list.size(), 7u);
  EXPECT_EQ(list[5].first, "revisits");
  EXPECT_EQ(list[5].second, 2.0);
}

TEST(CompareMaps, IdenticalDisjointAndAWorkedExample) {
  const std::vector<double> p = {1, 2, 3, 0}, twice = {2, 4, 6, 0}, other = {0, 0, 0, 5};
  const Similarity same = CompareMaps(p, twice);  // the same distribution at another scale
  EXPECT_NEAR(same.cc, 1.0, 1e-12);
  EXPECT_NEAR(same.sim, 1.0, 1e-12);
  EXPECT_NEAR(same.kl_ab, 0.0, 1e-9);
  EXPECT_NEAR(same.js, 0.0, 1e-12);
  const Similarity apart = CompareMaps(p, other);
  EXPECT_NEAR(apart.sim, 0.0, 1e-12);
  EXPECT_NEAR(apart.js, 1.0, 1e-12);  // bits: disjoint distributions are 1 apart
  EXPECT_GT(apart.kl_ab, 20.0);       // ln(1/ε) scale
  // P = (1/2, 1/2), Q = (1/4, 3/4): SIM = 1/4 + 1/2; KL(P‖Q) = ½ ln 2 + ½ ln(2/3);
  // JS = ½ Σ P log2(P/M) + ½ Σ Q log2(Q/M), M = (3/8, 5/8).
  const Similarity w = CompareMaps({1, 1}, {1, 3});
  EXPECT_NEAR(w.sim, 0.75, 1e-12);
  EXPECT_NEAR(w.kl_ab, 0.5 * std::log(2.0) + 0.5 * std::log(2.0 / 3.0), 1e-9);
  EXPECT_NEAR(w.kl_ba, 0.25 * std::log(0.5) + 0.75 * std::log(1.5), 1e-9);
  const double js = 0.5 * (0.5 * std::log2(0.5 / 0.375) + 0.5 * std::log2(0.5 / 0.625)) +
                    0.5 * (0.25 * std::log2(0.25 / 0.375) + 0.75 * std::log2(0.75 / 0.625));
  EXPECT_NEAR(w.js, js, 1e-12);
  EXPECT_TRUE(std::isnan(w.cc));  // (1, 1) does not vary: no correlation
  // CC: (1, 2, 3) against (1, 3, 2): covariance 1, variances 2 and 2.
  EXPECT_NEAR(CompareMaps({1, 2, 3}, {1, 3, 2}).cc, 0.5, 1e-12);
}

TEST(CompareMaps, AnEmptyMapHasNoSimilarity) {
  const Similarity s = CompareMaps({0, 0, 0}, {1, 2, 3});
  EXPECT_TRUE(std::isnan(s.js));
  EXPECT_TRUE(std::isnan(s.sim));
  EXPECT_TRUE(std::isnan(JensenShannon({0, 0}, {0, 0})));
}

// Worked by hand: p = 0.01, 0.04, 0.03, 0.005 and one untested.
TEST(MultipleTesting, BenjaminiHochbergAndHolmByHand) {
  const std::vector<double> p = {0.01, 0.04, 0.03, 0.005, kNaN};
  // Sorted 0.005, 0.01, 0.03, 0.04; m = 4: m·p/rank = 0.02, 0.02, 0.04, 0.04 (already monotone).
  const std::vector<double> q = BenjaminiHochberg(p);
  EXPECT_DOUBLE_EQ(q[3], 0.02);
  EXPECT_DOUBLE_EQ(q[0], 0.02);
  EXPECT_DOUBLE_EQ(q[2], 0.04);
  EXPECT_DOUBLE_EQ(q[1], 0.04);
  EXPECT_TRUE(std::isnan(q[4]));
  // Holm: 4·0.005 = 0.02, 3·0.01 = 0.03, 2·0.03 = 0.06, then 1·0.04 held up to 0.06.
  const std::vector<double> h = Holm(p);
  EXPECT_DOUBLE_EQ(h[3], 0.02);
  EXPECT_DOUBLE_EQ(h[0], 0.03);
  EXPECT_DOUBLE_EQ(h[2], 0.06);
  EXPECT_DOUBLE_EQ(h[1], 0.06);
  EXPECT_TRUE(std::isnan(h[4]));
  // A step-up: a large p late pulls nothing up, a small one late pulls the earlier q down.
  const std::vector<double> q2 = BenjaminiHochberg({0.04, 0.045, 0.05});  // 0.12, 0.0675, 0.05 → 0.05 each
  for (double x : q2) EXPECT_DOUBLE_EQ(x, 0.05);
  EXPECT_DOUBLE_EQ(Holm({0.6, 0.7})[1], 1.0);  // capped at 1
}

}  // namespace
}  // namespace regard::studies

namespace regard::studies {
namespace {

// Participant k's two maps over `texels` texels: its own map (participants differ a lot) times
// noise, and in condition b, `effect` of its attention moved onto the first quarter of the texels.
struct PairedData {
  std::vector<std::vector<double>> a, b;
};
PairedData Simulate(std::mt19937_64& g, int n, int texels, double effect) {
  std::gamma_distribution<double> own(0.5, 1.0), noise(8.0, 1.0 / 8.0);
  PairedData d;
  for (int k = 0; k < n; ++k) {
    std::vector<double> base(texels);
    for (double& x : base) x = own(g);
    std::vector<double> a(texels), b(texels);
    double total = 0;
    for (int i = 0; i < texels; ++i) a[i] = base[i] * noise(g), b[i] = base[i] * noise(g), total += b[i];
    for (int i = 0; i < texels; ++i) b[i] *= 1 - effect;
    for (int i = 0; i < texels / 4; ++i) b[i] += effect * total / (texels / 4);
    d.a.push_back(a), d.b.push_back(b);
  }
  return d;
}

// The unpaired test on the same maps, as a between-subject comparison would run it: the 2n maps
// split at random into two groups of n.
double UnpairedP(const PairedData& d, int permutations, std::mt19937_64& g) {
  const std::size_t n = d.a.size(), texels = d.a[0].size();
  std::vector<const std::vector<double>*> all;
  for (std::size_t k = 0; k < n; ++k) all.push_back(&d.a[k]);
  for (std::size_t k = 0; k < n; ++k) all.push_back(&d.b[k]);
  auto js = [&](const std::vector<const std::vector<double>*>& maps) {
    std::vector<double> x(texels, 0.0), y(texels, 0.0);
    for (std::size_t k = 0; k < n; ++k)
      for (std::size_t i = 0; i < texels; ++i) x[i] += (*maps[k])[i], y[i] += (*maps[n + k])[i];
    return JensenShannon(x, y);
  };
  const double observed = js(all);
  double exceed = 0;
  for (int r = 0; r < permutations; ++r) {
    std::shuffle(all.begin(), all.end(), g);
    exceed += js(all) >= observed - 1e-12;
  }
  return (1 + exceed) / (1.0 + permutations);
}

TEST(PairedPermutationTest, AWorkedExampleIsExact) {
  // Three participants, each all on texel 0 in a and all on texel 1 in b: JS 1; of the 8 flips only
  // none and all keep the sides disjoint.
  const std::vector<std::vector<double>> a(3, {1, 0}), b(3, {0, 1});
  const PairedTest t = PairedPermutationTest(a, b, 1000, 1);
  EXPECT_DOUBLE_EQ(t.js, 1.0);
  EXPECT_TRUE(t.exact);
  EXPECT_EQ(t.flips, 8);
  EXPECT_DOUBLE_EQ(t.p, 2.0 / 8.0);
  // Too many flips to count: random ones, p = (1 + k) / (1 + 100).
  const PairedTest r = PairedPermutationTest(std::vector<std::vector<double>>(12, {1, 0}),
                                             std::vector<std::vector<double>>(12, {0, 1}), 100, 1);
  EXPECT_FALSE(r.exact);
  EXPECT_NEAR(r.p, 1.0 / 101.0, 1e-12);
  EXPECT_TRUE(std::isnan(PairedPermutationTest({{0, 0}}, {{1, 0}}, 10, 1).js));
}

// Calibrated: over null data (the conditions do not differ), p < 0.05 in 5 % of the studies.
TEST(PairedPermutationTest, IsCalibratedOnNullStudies) {
  std::mt19937_64 g(7);
  const int studies = 1000;
  int below = 0;
  for (int s = 0; s < studies; ++s) {
    const PairedData d = Simulate(g, 10, 40, 0.0);
    below += PairedPermutationTest(d.a, d.b, 2000, 1).p < 0.05;  // exact: 1024 flips
  }
  const double rate = static_cast<double>(below) / studies;
  std::printf("null studies with p < 0.05: %.3f of %d\n", rate, studies);
  EXPECT_NEAR(rate, 0.05, 0.02);
}

// The paired test finds a planted within-subject effect at a sample size where the unpaired test
// on the same maps does not: the participants' own differences hide it from the unpaired one.
TEST(PairedPermutationTest, FindsAPlantedEffectTheUnpairedTestMisses) {
  std::mt19937_64 g(11);
  int paired_found = 0, unpaired_found = 0;
  const int studies = 50;
  for (int s = 0; s < studies; ++s) {
    const PairedData d = Simulate(g, 8, 40, 0.15);
    paired_found += PairedPermutationTest(d.a, d.b, 1000, 1).p < 0.05;
    unpaired_found += UnpairedP(d, 1000, g) < 0.05;
  }
  std::printf("planted effect found in %d of %d studies paired, %d unpaired\n", paired_found, studies,
              unpaired_found);
  EXPECT_GE(paired_found, 0.8 * studies);
  EXPECT_LE(unpaired_found, 0.3 * studies);
}

// Over null studies of 20 targets each, Benjamini–Hochberg leaves at most 5 % of the studies
// with any target significant (q ≤ 0.05), where the raw p-values would in most of them.
TEST(PairedPermutationTest, BenjaminiHochbergKeepsNullStudiesClean) {
  std::mt19937_64 g(13);
  const int studies = 200, targets = 20;
  int any_raw = 0, any_bh = 0;
  for (int s = 0; s < studies; ++s) {
    std::vector<double> p;
    for (int t = 0; t < targets; ++t) {
      // Ten participants: exact over 1024 flips, so that a p-value can pass BH's first threshold
      // (0.05 / 20); with eight (256 flips) none could, and the test would say nothing.
      const PairedData d = Simulate(g, 10, 20, 0.0);
      p.push_back(PairedPermutationTest(d.a, d.b, 1024, 1).p);
    }
    const std::vector<double> q = BenjaminiHochberg(p);
    any_raw += std::any_of(p.begin(), p.end(), [](double x) { return x < 0.05; });
    any_bh += std::any_of(q.begin(), q.end(), [](double x) { return x <= 0.05; });
  }
  std::printf("null studies with a target at p < 0.05: %d of %d; with q <= 0.05: %d\n", any_raw, studies, any_bh);
  EXPECT_GT(any_raw, studies / 2);
  // 5 % and two standard errors of a share over 200 studies (1.5 %).
  EXPECT_LE(static_cast<double>(any_bh) / studies, 0.05 + 2 * std::sqrt(0.05 * 0.95 / studies));
}

}  // namespace
}  // namespace regard::studies
