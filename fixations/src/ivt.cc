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

}  // namespace detail

Detection DetectIvt(const GazeAngles& a, const Recording& rec, const IvtOptions& o) {
  REGARD_CHECK(o.Check().empty());
  Detection d;
  d.method = "ivt";
  LabelBlinks(a, o.blinks, &d.labels);
  std::vector<SampleClass>& labels = d.labels;
  const std::vector<Timestamp>& t = a.time;
  const detail::Prepared p = detail::Prepare(a, labels, o);
  const std::vector<Vec3f>& dir = p.direction;

  // Velocity threshold; the fixation runs it leaves, with their directions' sums.
  struct Run {
    std::size_t first, last;
    Vec3d sum;
  };
  std::vector<Run> runs;
  detail::ForEachVelocity(a, p, o.velocity_window_ms, o.threshold_deg_s, [&](std::size_t i, bool fast) {
    labels[i] = fast ? SampleClass::kSaccade : SampleClass::kFixation;
    if (fast) return;
    if (!runs.empty() && runs.back().last + 1 == i) {
      runs.back().last = i;
      runs.back().sum += Vec3d(dir[i]);
    } else {
      runs.push_back({i, i, Vec3d(dir[i])});
    }
  });

  // 5. Merge adjacent fixations that are close in time and angle (never across a blink), in place:
  // runs[0, kept) are the merged ones. Each run's sum is carried along a chain of merges.
  std::size_t kept = runs.size();
  if (o.merge && !runs.empty()) {
    const auto max_gap = static_cast<Duration>(o.merge_max_gap_ms * 1e6);
    kept = 1;
    for (std::size_t k = 1; k < runs.size(); ++k) {
      Run& cur = runs[kept - 1];
      const Run& next = runs[k];
      bool merge = true;
      for (std::size_t m = cur.last + 1; m < next.first && merge; ++m)
        merge = labels[m] != SampleClass::kBlink;
      merge = merge && t[next.first] - t[cur.last] - a.sample_period <= max_gap &&
              RadToDeg(AngleBetween(cur.sum, next.sum)) <= o.merge_max_angle_deg;
      if (merge) {
        for (std::size_t m = cur.last + 1; m < next.first; ++m) labels[m] = SampleClass::kFixation;
        cur.last = next.last;
        cur.sum += next.sum;
      } else {
        runs[kept++] = next;
      }
    }
  }

  // 6. Discard short fixations.
  if (o.discard_short) {
    const auto min = static_cast<Duration>(o.min_fixation_ms * 1e6);
    for (std::size_t k = 0; k < kept; ++k)
      if (t[runs[k].last] - t[runs[k].first] + a.sample_period < min)
        std::fill(labels.begin() + static_cast<std::ptrdiff_t>(runs[k].first),
                  labels.begin() + static_cast<std::ptrdiff_t>(runs[k].last) + 1, SampleClass::kUnclassified);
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
