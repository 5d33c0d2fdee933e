// I-VT after Olsen (2012), "The Tobii I-VT Fixation Filter": gap fill-in, moving-median noise
// reduction, windowed velocity, threshold, merge of adjacent fixations, discard of short ones.
#include <algorithm>
#include <array>
#include <cmath>

#include "internal.h"
#include "regard/fixations/agreement.h"
#include "regard/fixations/detect.h"

namespace regard::fixations {

std::string IvtOptions::Check() const {
  if (!(max_gap_ms >= 0)) return "max_gap_ms: must be >= 0";
  if (median_samples < 1 || median_samples % 2 == 0 || median_samples > 31)
    return "median_samples: must be odd, between 1 and 31";
  if (!(velocity_window_ms > 0)) return "velocity_window_ms: must be > 0";
  if (!(threshold_deg_s > 0)) return "threshold_deg_s: must be > 0";
  if (!(merge_max_gap_ms >= 0) || !(merge_max_angle_deg >= 0))
    return "merge_max_gap_ms, merge_max_angle_deg: must be >= 0";
  if (!(min_fixation_ms >= 0)) return "min_fixation_ms: must be >= 0";
  return blinks.Check();
}

namespace {}  // namespace

namespace detail {

Prepared Prepare(const GazeAngles& a, const std::vector<SampleClass>& labels, const IvtOptions& o) {
  const std::size_t n = a.size();
  const std::vector<Timestamp>& t = a.time;
  Prepared p;
  p.direction = a.direction;
  p.ok.resize(n);
  std::vector<Vec3f>& dir = p.direction;
  std::vector<char>& ok = p.ok;
  for (std::size_t i = 0; i < n; ++i) ok[i] = a.valid(i) && labels[i] != SampleClass::kBlink;

  // Gap fill-in: interpolate short runs of invalid samples between two valid ones, never a blink.
  if (o.gap_fill) {
    const auto max_gap = static_cast<Duration>(o.max_gap_ms * 1e6);
    for (std::size_t i = 1; i < n;) {
      if (ok[i] || !ok[i - 1]) {
        ++i;
        continue;
      }
      std::size_t j = i;
      bool blink = false;
      while (j < n && !ok[j]) blink = blink || labels[j] == SampleClass::kBlink, ++j;
      if (j < n && !blink && t[j] - t[i - 1] - a.sample_period <= max_gap && t[j] > t[i - 1]) {
        const Vec3f p0 = dir[i - 1], p1 = dir[j];
        const float span = static_cast<float>(t[j] - t[i - 1]);
        const float omega = static_cast<float>(AngleBetween(p0, p1));
        for (std::size_t k = i; k < j; ++k) {  // spherical interpolation
          const float u = static_cast<float>(t[k] - t[i - 1]) / span;
          const Vec3f v = omega < 1e-6f
                              ? p0
                              : (std::sin((1 - u) * omega) * p0 + std::sin(u * omega) * p1) / std::sin(omega);
          dir[k] = glm::normalize(v);
          ok[k] = 1;
        }
      }
      i = j;
    }
  }
  // Run starts: after an unusable sample, a backward step, or a pause longer than the gap fill-in.
  const Duration max_step = MaxStep(a, o.gap_fill ? o.max_gap_ms : 0.0);
  for (std::size_t i = 0; i < n; ++i)
    if (ok[i] && (i == 0 || !ok[i - 1] || t[i] < t[i - 1] || t[i] - t[i - 1] > max_step)) ok[i] = 2;

  // Noise reduction: per-component moving median over contiguous usable samples, in place: the
  // originals of the last `half` samples are kept in a small ring for the windows that follow.
  if (o.noise_reduction && o.median_samples > 1) {
    const int half = o.median_samples / 2;
    std::array<Vec3f, 16> orig{};  // orig[k % 16] = dir[k] before smoothing, for k in [i - half, i)
    std::array<float, 31> xs{}, ys{}, zs{};
    auto med3 = [](float u, float v, float w) {
      return std::max(std::min(u, v), std::min(std::max(u, v), w));
    };
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3f here = dir[i];
      if (ok[i]) {
        std::size_t lo = i, hi = i;
        for (int k = 0; k < half && p.joined(lo); ++k) --lo;
        for (int k = 0; k < half && hi + 1 < n && p.joined(hi + 1); ++k) ++hi;
        const std::size_t m = hi - lo + 1;
        auto at = [&](std::size_t k) { return k < i ? orig[k % 16] : dir[k]; };
        if (m == 3) {  // the common case (Tobii's 3 samples), without sorting
          const Vec3f a0 = at(lo), a1 = at(lo + 1), a2 = at(lo + 2);
          dir[i] =
              glm::normalize(Vec3f(med3(a0.x, a1.x, a2.x), med3(a0.y, a1.y, a2.y), med3(a0.z, a1.z, a2.z)));
        } else if (m > 3) {
          for (std::size_t k = 0; k < m; ++k) {
            const Vec3f x = at(lo + k);
            xs[k] = x.x, ys[k] = x.y, zs[k] = x.z;
          }
          auto med = [m](std::array<float, 31>& v) {
            std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m / 2),
                             v.begin() + static_cast<std::ptrdiff_t>(m));
            return v[m / 2];
          };
          dir[i] = glm::normalize(Vec3f(med(xs), med(ys), med(zs)));
        }
      }
      orig[i % 16] = here;
    }
  }
  return p;
}

void VelocityAbove(const GazeAngles& a, const Prepared& p, double window_ms, double threshold_deg_s,
                   std::vector<signed char>* above) {
  const std::size_t n = a.size();
  const std::vector<Timestamp>& t = a.time;
  const std::vector<char>& ok = p.ok;
  above->assign(n, -1);
  const auto half_window = static_cast<Duration>(window_ms * 0.5e6);
  const double rad_per_ns = DegToRad(threshold_deg_s) * 1e-9;
  std::size_t run_start = 0, lo = 0, hi = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!ok[i]) continue;
    if (!p.joined(i)) run_start = lo = hi = i;
    while (lo < i && t[i] - t[lo] > half_window) ++lo;
    if (hi < i) hi = i;
    while (hi + 1 < n && p.joined(hi + 1) && t[hi + 1] - t[i] <= half_window) ++hi;
    std::size_t a0 = std::max(lo, run_start), b0 = hi;
    if (a0 == i && i > run_start) a0 = i - 1;  // the window holds no earlier sample: use the adjacent one
    if (b0 == i && i + 1 < n && p.joined(i + 1)) b0 = i + 1;
    if (a0 == b0 || t[b0] <= t[a0]) continue;  // a lone sample: no velocity
    // angle(a0, b0) > theta, with theta the angle the threshold allows over the time between them,
    // tested without trigonometry: atan2(|c|, d) > theta  <=>  d <= 0 or |c|² > d² tan² theta.
    const Vec3f &da = p.direction[a0], &db = p.direction[b0];
    const double theta = rad_per_ns * static_cast<double>(t[b0] - t[a0]);
    const Vec3f c = glm::cross(da, db);
    const double c2 = glm::dot(c, c), d = glm::dot(da, db);
    bool fast;
    if (theta >= 0.35) {  // beyond 20°: the exact angle
      fast = std::atan2(std::sqrt(c2), d) > theta;
    } else {
      const double t2 = theta * theta,
                   tan_theta = theta * (1 + t2 * (1.0 / 3 + t2 * (2.0 / 15)));  // < 1e-7 relative
      fast = d <= 0 || c2 > d * d * tan_theta * tan_theta;
    }
    (*above)[i] = fast ? 1 : 0;
  }
}

}  // namespace detail

Detection DetectIvt(const GazeAngles& a, const Recording& rec, const IvtOptions& o) {
  REGARD_CHECK(o.Check().empty());
  const std::size_t n = a.size();
  Detection d;
  d.method = "ivt";
  LabelBlinks(a, o.blinks, &d.labels);
  std::vector<SampleClass>& labels = d.labels;
  const std::vector<Timestamp>& t = a.time;
  const detail::Prepared p = detail::Prepare(a, labels, o);
  const std::vector<char>& ok = p.ok;
  const std::vector<Vec3f>& dir = p.direction;

  // Velocity threshold.
  std::vector<signed char> above;
  detail::VelocityAbove(a, p, o.velocity_window_ms, o.threshold_deg_s, &above);
  for (std::size_t i = 0; i < n; ++i)
    if (above[i] >= 0) labels[i] = above[i] ? SampleClass::kSaccade : SampleClass::kFixation;

  // 5. Merge adjacent fixations that are close in time and angle (never across a blink). One pass:
  // each run's direction sum is taken once and carried along a chain of merges, so this is O(n).
  if (o.merge) {
    const std::vector<Interval> runs = RunsOf(labels, SampleClass::kFixation);
    auto sum_of = [&](const Interval& r) {
      Vec3d sum(0.0);
      for (std::int64_t k = r.first; k <= r.last; ++k)
        if (ok[k]) sum += Vec3d(dir[k]);
      return sum;
    };
    const auto max_gap = static_cast<Duration>(o.merge_max_gap_ms * 1e6);
    Interval cur{};
    Vec3d cur_sum(0.0);
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const Interval& next = runs[k];
      const Vec3d next_sum = sum_of(next);
      bool merge = k > 0;
      if (merge) {
        for (std::int64_t m = cur.last + 1; m < next.first && merge; ++m)
          merge = labels[m] != SampleClass::kBlink;
        merge = merge && t[next.first] - t[cur.last] - a.sample_period <= max_gap &&
                RadToDeg(AngleBetween(cur_sum, next_sum)) <= o.merge_max_angle_deg;
      }
      if (merge) {
        for (std::int64_t m = cur.last + 1; m < next.first; ++m) labels[m] = SampleClass::kFixation;
        cur.last = next.last;
        cur_sum += next_sum;
      } else {
        cur = next;
        cur_sum = next_sum;
      }
    }
  }

  // 6. Discard short fixations.
  if (o.discard_short) {
    const auto min = static_cast<Duration>(o.min_fixation_ms * 1e6);
    for (const Interval& r : RunsOf(labels, SampleClass::kFixation))
      if (t[r.last] - t[r.first] + a.sample_period < min)
        for (std::int64_t k = r.first; k <= r.last; ++k) labels[k] = SampleClass::kUnclassified;
  }
  d.events = BuildEvents(a, rec, labels, {}, detail::MaxStep(a, o.max_gap_ms));
  detail::AddWarnings(
      a,
      {detail::MaxStep(a, o.max_gap_ms), o.velocity_window_ms, o.noise_reduction ? o.median_samples : 0,
       o.discard_short ? o.min_fixation_ms : 0.0, 2, "min_fixation_ms"},
      &d.warnings);
  return d;
}

}  // namespace regard::fixations
