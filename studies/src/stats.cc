#include "regard/studies/stats.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "regard/core/status.h"

namespace regard::studies {

std::map<std::string, ObjectMeasures> MeasureObjects(const std::vector<ViewingEvent>& events,
                                                     Timestamp recording_start) {
  std::map<std::string, ObjectMeasures> out;
  std::string previous;  // the object of the previous fixation ("" for one on no object)
  double total = 0;
  for (const ViewingEvent& e : events) {
    if (!IsLook(e.type)) continue;
    if (e.object.empty()) {
      previous.clear();
      continue;
    }
    ObjectMeasures& m = out[e.object];
    const double d = e.duration_s();
    if (m.fixations == 0) {
      m.time_to_first_s = ToSeconds(e.start - recording_start);
      m.first_fixation_s = d;
    }
    ++m.fixations;
    m.dwell_s += d;
    total += d;
    if (previous != e.object) ++m.visits;
    previous = e.object;
  }
  for (auto& [name, m] : out) m.share = total > 0 ? m.dwell_s / total : 0.0;
  return out;
}

std::vector<std::pair<std::string, double>> MeasureList(const ObjectMeasures& m) {
  return {{"dwell_s", m.dwell_s},
          {"fixations", m.fixations},
          {"time_to_first_s", m.time_to_first_s},
          {"first_fixation_s", m.first_fixation_s},
          {"visits", m.visits},
          {"revisits", std::max(0, m.visits - 1)},
          {"share", m.share}};
}

namespace {
double Sum(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s;
}
}  // namespace

double JensenShannon(const std::vector<double>& a, const std::vector<double>& b) {
  REGARD_CHECK(a.size() == b.size());
  const double sa = Sum(a), sb = Sum(b);
  if (!(sa > 0) || !(sb > 0)) return kNaN;
  double js = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double p = a[i] / sa, q = b[i] / sb, m = 0.5 * (p + q);
    if (p > 0) js += 0.5 * p * std::log2(p / m);
    if (q > 0) js += 0.5 * q * std::log2(q / m);
  }
  return std::max(0.0, js);
}

Similarity CompareMaps(const std::vector<double>& a, const std::vector<double>& b) {
  REGARD_CHECK(a.size() == b.size());
  Similarity s;
  const double sa = Sum(a), sb = Sum(b);
  if (!(sa > 0) || !(sb > 0) || a.empty()) return s;
  const double n = static_cast<double>(a.size());
  const double ma = sa / n, mb = sb / n;
  double cov = 0, va = 0, vb = 0, sim = 0, kl_ab = 0, kl_ba = 0;
  constexpr double kEps = 1e-12;
  for (std::size_t i = 0; i < a.size(); ++i) {
    cov += (a[i] - ma) * (b[i] - mb), va += (a[i] - ma) * (a[i] - ma), vb += (b[i] - mb) * (b[i] - mb);
    const double p = a[i] / sa, q = b[i] / sb;
    sim += std::min(p, q);
    if (p > 0) kl_ab += p * std::log(kEps + p / (q + kEps));
    if (q > 0) kl_ba += q * std::log(kEps + q / (p + kEps));
  }
  s.cc = va > 0 && vb > 0 ? cov / std::sqrt(va * vb) : kNaN;
  // ε makes KL of two equal maps a hair below 0 (about −ε per texel): clamp, as KL ≥ 0.
  s.sim = sim, s.kl_ab = std::max(0.0, kl_ab), s.kl_ba = std::max(0.0, kl_ba);
  s.js = JensenShannon(a, b);
  return s;
}

// GCC 12 at -O3 warns of freeing a non-heap pointer in this function's vectors' destructors (a
// false positive of its inlining, -Wfree-nonheap-object; GCC bug 108088).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wfree-nonheap-object"
PairedTest PairedPermutationTest(const std::vector<std::vector<double>>& a, const std::vector<std::vector<double>>& b,
                                 int permutations, std::uint32_t seed) {
  REGARD_CHECK(a.size() == b.size());
  PairedTest t;
  const std::size_t n = a.size();
  if (n == 0) return t;
  const std::size_t texels = a[0].size();
  // A flip swaps a participant's maps: the sum of side a is the sum of b plus the differences of
  // the participants not flipped; side b is the rest of the total.
  // Per texel: side b's sum, both sides' total; per participant and texel: a − b (row-major).
  std::vector<double> sum_b(texels, 0.0), total(texels, 0.0), d(n * texels, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    REGARD_CHECK(a[k].size() == texels && b[k].size() == texels);
    for (std::size_t i = 0; i < texels; ++i) {
      sum_b[i] += b[k][i], total[i] += a[k][i] + b[k][i];
      d[k * texels + i] = a[k][i] - b[k][i];
    }
  }
  std::vector<double> sa(texels, 0.0), sb(texels, 0.0);
  std::vector<std::uint8_t> flipped(n, 0);
  auto statistic = [&] {
    std::copy(sum_b.begin(), sum_b.end(), sa.begin());
    for (std::size_t k = 0; k < n; ++k)
      if (!flipped[k])
        for (std::size_t i = 0; i < texels; ++i) sa[i] += d[k * texels + i];
    for (std::size_t i = 0; i < texels; ++i) sb[i] = total[i] - sa[i];
    return JensenShannon(sa, sb);  // of the sums: the same distributions as the means
  };
  t.js = statistic();
  if (!std::isfinite(t.js) || permutations <= 0) return t;
  double exceed = 0;
  auto tally = [&] {
    const double js = statistic();
    // A flip that leaves a side without attention counts as at least as different (conservative).
    exceed += !std::isfinite(js) || js >= t.js - 1e-12;
  };
  if (n < 31 && (std::size_t{1} << n) <= static_cast<std::size_t>(permutations)) {
    t.exact = true;
    t.flips = static_cast<double>(std::size_t{1} << n);
    for (std::size_t mask = 0; mask < (std::size_t{1} << n); ++mask) {
      for (std::size_t k = 0; k < n; ++k) flipped[k] = static_cast<std::uint8_t>((mask >> k) & 1);
      tally();
    }
    t.p = exceed / t.flips;
    return t;
  }
  std::mt19937_64 rng(seed);
  for (int r = 0; r < permutations; ++r) {
    for (std::size_t k = 0; k < n; ++k) flipped[k] = static_cast<std::uint8_t>(rng() & 1);
    tally();
  }
  t.flips = permutations;
  t.p = (1 + exceed) / (1.0 + permutations);
  return t;
}
#pragma GCC diagnostic pop

namespace {
// The indices of the finite p-values, smallest p first.
std::vector<std::size_t> Ranked(const std::vector<double>& p) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (std::isfinite(p[i])) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p[a] < p[b]; });
  return order;
}
}  // namespace

std::vector<double> BenjaminiHochberg(const std::vector<double>& p) {
  std::vector<double> q(p.size(), kNaN);
  const std::vector<std::size_t> order = Ranked(p);
  const double m = static_cast<double>(order.size());
  double smallest = 1.0;  // q_(k) = min over j ≥ k of m · p_(j) / j
  for (std::size_t k = order.size(); k-- > 0;) {
    smallest = std::min(smallest, m * p[order[k]] / static_cast<double>(k + 1));
    q[order[k]] = smallest;
  }
  return q;
}

std::vector<double> Holm(const std::vector<double>& p) {
  std::vector<double> h(p.size(), kNaN);
  const std::vector<std::size_t> order = Ranked(p);
  const double m = static_cast<double>(order.size());
  double largest = 0.0;  // p_adj(k) = max over j ≤ k of (m − j + 1) · p_(j), at most 1
  for (std::size_t k = 0; k < order.size(); ++k) {
    largest = std::max(largest, std::min(1.0, (m - static_cast<double>(k)) * p[order[k]]));
    h[order[k]] = largest;
  }
  return h;
}

}  // namespace regard::studies
