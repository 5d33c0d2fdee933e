#include "regard/studies/stats.h"

#include <algorithm>
#include <cmath>

#include "regard/core/status.h"

namespace regard::studies {

std::map<std::string, ObjectMeasures> MeasureObjects(const std::vector<ViewingEvent>& events,
                                                     Timestamp recording_start) {
  std::map<std::string, ObjectMeasures> out;
  std::string previous;  // the object of the previous fixation ("" for one on no object)
  double total = 0;
  for (const ViewingEvent& e : events) {
    if (e.type != EventKind::kFixation && e.type != EventKind::kPursuit) continue;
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
