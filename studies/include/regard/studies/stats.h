// Study statistics: what each participant did with each object (from located viewing events), and
// how similar two attention maps are.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "regard/core/geometry.h"
#include "regard/core/viewing_event.h"

namespace regard::studies {

// One participant's looking at one object (a scene node), from fixations that landed on it.
struct ObjectMeasures {
  double dwell_s = 0;  // total duration of the fixations on the object
  int fixations = 0;   // how many
  double time_to_first_s =
      kNaN;  // from `recording_start` (a study: the analysed part's) to the first one's onset
  double first_fixation_s = kNaN;  // the first one's duration
  int visits = 0;                  // runs of consecutive fixations on the object (revisits: visits − 1)
  double share = 0;                // dwell / the dwell on all objects
};

// Fixations and smooth pursuits with an object (a pursuit of a moving object is looking at it), in
// time order; other events are skipped. `recording_start`: what times count from.
std::map<std::string, ObjectMeasures> MeasureObjects(const std::vector<ViewingEvent>& events,
                                                     Timestamp recording_start);

// The measures by name, in the order of the tables: dwell_s, fixations, time_to_first_s,
// first_fixation_s, visits, revisits, share.
std::vector<std::pair<std::string, double>> MeasureList(const ObjectMeasures& m);

// Two attention maps over the same texels compared as distributions (each divided by its sum),
// after Bylinskii et al. (2019, "What do different evaluation metrics tell us about saliency
// models?"): CC, Pearson's correlation of the values; SIM, Σ min(P, Q) (1: identical, 0: disjoint);
// KL(P‖Q) = Σ P ln(ε + P / (Q + ε)) with ε = 1e-12 (clamped at 0) and KL(Q‖P); JS, the Jensen–Shannon
// divergence in bits (0 identical … 1 disjoint). All NaN where either map is zero everywhere.
struct Similarity {
  double cc = kNaN, sim = kNaN, kl_ab = kNaN, kl_ba = kNaN, js = kNaN;
};
Similarity CompareMaps(const std::vector<double>& a, const std::vector<double>& b);
// Only the Jensen–Shannon divergence (the permutation test's statistic).
double JensenShannon(const std::vector<double>& a, const std::vector<double>& b);

// The within-subject (paired) permutation test: participant k looked under two conditions, with
// maps a[k] and b[k] over the same texels. The statistic is the Jensen–Shannon divergence of the
// two conditions' mean maps; under the null the conditions are exchangeable within each
// participant, so the permutations swap a participant's two maps (sign flips of its difference).
// Where 2^n flips are no more than `permutations`, every flip once (exact: p = flips at least as
// different, the observed included / 2^n); else `permutations` random flips from `seed`
// (p = (1 + flips at least as different) / (1 + permutations)). p is NaN where a mean map is zero.
struct PairedTest {
  double js = kNaN, p = kNaN;
  bool exact = false;
  double flips = 0;  // how many were counted
};
PairedTest PairedPermutationTest(const std::vector<std::vector<double>>& a,
                                 const std::vector<std::vector<double>>& b, int permutations,
                                 std::uint32_t seed);

// p-values of several tests at once (a comparison's targets), adjusted so that a threshold α holds
// for the family: Benjamini–Hochberg q-values (the false discovery rate: of the tests with q ≤ α,
// at most a share α are false finds on average), and Holm's step-down adjusted p (the family-wise
// error: the chance of any false find ≤ α). NaN p-values (untested) stay NaN and do not count.
std::vector<double> BenjaminiHochberg(const std::vector<double>& p);
std::vector<double> Holm(const std::vector<double>& p);

}  // namespace regard::studies
