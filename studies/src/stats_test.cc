#include "regard/studies/stats.h"

#include <gtest/gtest.h>

#include <cmath>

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
