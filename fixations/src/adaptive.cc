// Adaptive event detection after Nyström & Holmqvist (2010) in the flow of REMoDNaV (Dar, Wagner &
// Hanke 2021); the steps are listed with AdaptiveOptions in detect.h.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "internal.h"
#include "regard/fixations/detect.h"

namespace regard::fixations {

std::string AdaptiveOptions::Check() const {
  if (!(max_gap_ms >= 0)) return "max_gap_ms: must be >= 0";
  if (!(smoothing_ms >= 0) || !(median_ms >= 0)) return "smoothing_ms, median_ms: must be >= 0";
  if (!(max_velocity_deg_s > 0)) return "max_velocity_deg_s: must be > 0";
  if (!(start_threshold_deg_s > 0)) return "start_threshold_deg_s: must be > 0";
  if (!(noise_factor > 0)) return "noise_factor: must be > 0";
  if (!(context_ms >= 0)) return "context_ms: must be >= 0";
  if (!(max_saccade_rate_hz >= 0)) return "max_saccade_rate_hz: must be >= 0";
  if (!(min_saccade_ms >= 0) || !(min_intersaccade_ms >= 0) || !(max_pso_ms >= 0) ||
      !(min_fixation_ms >= 0) || !(min_pursuit_ms >= 0))
    return "min_saccade_ms, min_intersaccade_ms, max_pso_ms, min_fixation_ms, min_pursuit_ms: must be >= 0";
  if (!(pursuit_threshold_deg_s >= 0)) return "pursuit_threshold_deg_s: must be >= 0";
  if (!(pursuit_window_ms > 0)) return "pursuit_window_ms: must be > 0";
  if (!(pursuit_border >= 0 && pursuit_border <= 1)) return "pursuit_border: must be between 0 and 1";
  if (!(pursuit_relative >= 0 && pursuit_relative <= 1)) return "pursuit_relative: must be between 0 and 1";
  return blinks.Check();
}

namespace detail {

void MedianAndMad(const float* v, std::size_t n, double* median, double* mad) {
  const double med = n % 2 ? v[n / 2] : 0.5 * (static_cast<double>(v[n / 2 - 1]) + v[n / 2]);
  // The deviations |v - med| in increasing order come from walking out from the median both ways
  // (v[right...] at or above it, v[...left) below): the (n - 1) / 2-th and n / 2-th give their median.
  std::size_t right =
      static_cast<std::size_t>(std::lower_bound(v, v + n, med, [](float x, double m) { return x < m; }) - v);
  std::size_t left = right;
  double previous = 0;
  *median = med;
  *mad = 0;
  for (std::size_t k = 0; k <= n / 2; ++k) {  // n / 2 + 1 <= n deviations: never past either end
    double next;
    if (left > 0 && (right >= n || med - v[left - 1] <= v[right] - med)) {
      next = med - v[--left];
    } else {
      next = v[right++] - med;
    }
    if (k == n / 2) *mad = n % 2 ? next : 0.5 * (previous + next);
    previous = next;
  }
}

}  // namespace detail

namespace {

constexpr float kNoVelocity = std::numeric_limits<float>::quiet_NaN();
// The fewest samples max_pso_ms should hold for PSO labels to be more than rough (at 40 ms: 200 Hz).
// Below, they are still looked for: on the benchmark resampled to 120 Hz their own kappa falls to
// 0.15, but leaving them out costs the fixations on pictures 0.06 of kappa (the samples right after
// a saccade are not fixation to the coders either).
constexpr std::size_t kPsoSamples = 8;
// The most velocities a context window's or a stretch's thresholds are taken from (ThresholdsOf).
constexpr std::size_t kWindowValues = 128;

Duration Ms(double ms) { return static_cast<Duration>(ms * 1e6); }

// Angular speed from a to b over dt, deg/s.
float Speed(const Vec3f& a, const Vec3f& b, Duration dt) {
  const float chord = glm::length(b - a);
  // angle = 2 asin(chord / 2); below 0.1 rad its series to the cube is within 5e-7 relative.
  const float angle = chord < 0.1f ? chord * (1.0f + chord * chord * (1.0f / 24))
                                   : 2.0f * std::asin(std::min(1.0f, 0.5f * chord));
  return static_cast<float>(RadToDeg(angle) * 1e9 / static_cast<double>(dt));
}

// The runs of usable samples [first, end) of a Prepared signal.
template <typename F>
void ForEachRun(const detail::Prepared& p, std::size_t lo, std::size_t hi, F f) {
  for (std::size_t i = lo; i < hi;) {
    if (!p.ok[i]) {
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    while (j < hi && p.joined(j)) ++j;
    f(i, j);
    i = j;
  }
}

// Stampe (1993): a sample that reverses the direction of both its neighbours' differences takes
// the value of the closer neighbour, per component, in place and in order.
void FilterSpikes(std::size_t first, std::size_t end, std::vector<Vec3f>* dir) {
  std::vector<Vec3f>& d = *dir;
  for (std::size_t i = first + 1; i + 1 < end; ++i) {
    for (int c = 0; c < 3; ++c) {  // without branches: their outcome is the noise's
      const float a = d[i - 1][c], b = d[i][c], n = d[i + 1][c];
      const float closer = std::abs(a - b) < std::abs(n - b) ? a : n;
      d[i][c] = (b - a) * (b - n) > 0 ? closer : b;  // b above or below both neighbours
    }
  }
}

// Savitzky-Golay smoothing of one run: a least-squares quadratic over `half` samples on each side
// (shifted inward at the run's ends), in the samples' own times, evaluated at each sample. Where
// the window's samples are evenly spaced, that is the classic fixed weights.
void SmoothQuadratic(const std::vector<Timestamp>& t, std::size_t first, std::size_t end, std::size_t half,
                     Duration period, const std::vector<Vec3f>& in, std::vector<Vec3f>* out) {
  const std::size_t w = 2 * half + 1;
  if (end - first < w) {
    std::copy(in.begin() + static_cast<std::ptrdiff_t>(first), in.begin() + static_cast<std::ptrdiff_t>(end),
              out->begin() + static_cast<std::ptrdiff_t>(first));
    return;
  }
  // Savitzky & Golay's weights for a quadratic: (3(3m² + 3m - 1) - 15k²) / ((2m - 1)(2m + 1)(2m + 3)).
  const auto m = static_cast<double>(half);
  std::vector<float> weight(w);
  for (std::size_t k = 0; k < w; ++k) {
    const double d = static_cast<double>(k) - m;
    weight[k] = static_cast<float>((3 * (3 * m * m + 3 * m - 1) - 15 * d * d) /
                                   ((2 * m - 1) * (2 * m + 1) * (2 * m + 3)));
  }
  // A step is even if it is the period within 1 %; a window is even if all its steps are.
  std::vector<int> uneven_before(end - first + 1, 0);  // prefix count of uneven steps
  const Duration tolerance = period / 100;
  for (std::size_t i = first; i < end; ++i)
    uneven_before[i - first + 1] =
        uneven_before[i - first] + (i > first && std::abs(t[i] - t[i - 1] - period) > tolerance);
  // The fixed weights over every centred window at once, on the run's components as one flat
  // array (a tap is 3 floats on): conv[3 (i - first) + c] for first + half <= i < end - half.
  const std::size_t n3 = 3 * (end - first);
  std::vector<float> flat(n3), conv(n3, 0.0f);
  for (std::size_t i = first; i < end; ++i)
    for (int c = 0; c < 3; ++c) flat[3 * (i - first) + static_cast<std::size_t>(c)] = in[i][c];
  for (std::size_t k = 0; k < w; ++k) {
    const float wk = weight[k];
    const float* src = flat.data() + 3 * k;
    float* dst = conv.data() + 3 * half;
    for (std::size_t j = 0, count = n3 - 3 * (w - 1); j < count; ++j) dst[j] += wk * src[j];
  }
  for (std::size_t i = first; i < end; ++i) {
    const std::size_t lo = std::clamp(i, first + half, end - 1 - half) - half;
    const bool centred = lo + half == i;
    if (centred && uneven_before[lo + w - first] - uneven_before[lo + 1 - first] == 0) {
      const float* v = conv.data() + 3 * (i - first);
      (*out)[i] = glm::normalize(Vec3f(v[0], v[1], v[2]));
      continue;
    }
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0, s4 = 0;
    glm::dvec3 r0(0.0), r1(0.0), r2(0.0);
    for (std::size_t k = lo; k < lo + w; ++k) {
      const double u = 1e-6 * static_cast<double>(t[k] - t[i]), u2 = u * u;  // ms
      const glm::dvec3 x(in[k]);
      s0 += 1, s1 += u, s2 += u2, s3 += u2 * u, s4 += u2 * u2;
      r0 += x, r1 += u * x, r2 += u2 * x;
    }
    // The fit's value at u = 0 (Cramer's rule for the constant term).
    const double det = s0 * (s2 * s4 - s3 * s3) - s1 * (s1 * s4 - s2 * s3) + s2 * (s1 * s3 - s2 * s2);
    if (!(std::abs(det) > 1e-12)) {
      (*out)[i] = in[i];
      continue;
    }
    const double c0 = s2 * s4 - s3 * s3, c1 = s2 * s3 - s1 * s4, c2 = s1 * s3 - s2 * s2;
    const glm::dvec3 v = (c0 * r0 + c1 * r1 + c2 * r2) / det;
    (*out)[i] = Vec3f(glm::normalize(v));
  }
}

// A moving median over `half` samples on each side, clipped to the run, per component.
void MedianFilter(std::size_t first, std::size_t end, std::size_t half, const std::vector<Vec3f>& in,
                  std::vector<Vec3f>* out) {
  std::vector<float> win[3];
  std::size_t lo = first, hi = first;  // the window [lo, hi) currently held, sorted, in win
  auto insert = [&](std::size_t k) {
    for (int c = 0; c < 3; ++c)
      win[c].insert(std::upper_bound(win[c].begin(), win[c].end(), in[k][c]), in[k][c]);
  };
  auto erase = [&](std::size_t k) {
    for (int c = 0; c < 3; ++c) win[c].erase(std::lower_bound(win[c].begin(), win[c].end(), in[k][c]));
  };
  for (std::size_t i = first; i < end; ++i) {
    const std::size_t want_lo = i >= first + half ? i - half : first, want_hi = std::min(end, i + half + 1);
    while (hi < want_hi) insert(hi++);
    while (lo < want_lo) erase(lo++);
    const std::size_t m = win[0].size();
    Vec3f v;
    for (int c = 0; c < 3; ++c) v[c] = m % 2 ? win[c][m / 2] : 0.5f * (win[c][m / 2 - 1] + win[c][m / 2]);
    (*out)[i] = glm::length(v) > 0 ? glm::normalize(v) : in[i];
  }
}

// Velocities between consecutive samples of each run (NaN at a run's first sample), with steps
// faster than max_deg_s replaced by the velocity before them.
void Velocities(const std::vector<Timestamp>& t, const detail::Prepared& p, const std::vector<Vec3f>& dir,
                float max_deg_s, std::vector<float>* vel) {
  vel->assign(t.size(), kNoVelocity);
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (!p.joined(i) || t[i] <= t[i - 1]) continue;
    float v = Speed(dir[i - 1], dir[i], t[i] - t[i - 1]);
    if (v > max_deg_s) v = std::isfinite((*vel)[i - 1]) ? (*vel)[i - 1] : max_deg_s;
    (*vel)[i] = v;
  }
}

struct Thresholds {
  float peak = std::numeric_limits<float>::infinity();  // no saccade where nothing was measured
  float onset = std::numeric_limits<float>::infinity();
};

struct Span {
  std::size_t first = 0, end = 0;  // samples [first, end)
};

// The detector's state: the signals and the labels being written.
class Adaptive {
 public:
  Adaptive(const GazeAngles& a, const AdaptiveOptions& o, std::vector<SampleClass>* labels)
      : a_(a), o_(o), t_(a.time), labels_(*labels), p_(Prepare(a, *labels, o)) {}

  // Labels every sample; returns the first sample of each saccade, PSO and the sample after each,
  // where BuildEvents must start a new event.
  std::vector<std::size_t> Run();

 private:
  static detail::Prepared Prepare(const GazeAngles& a, const std::vector<SampleClass>& labels,
                                  const AdaptiveOptions& o) {
    IvtOptions fill;
    fill.gap_fill = o.gap_fill;
    fill.max_gap_ms = o.max_gap_ms;
    fill.noise_reduction = false;
    return detail::Prepare(a, labels, fill);
  }
  // How many samples `ms` spans at the median rate, at most 255: a filter window's length (a
  // recording whose clock claims absurd rates must not make the filters quadratic).
  std::size_t Samples(double ms) const {
    const double period = static_cast<double>(std::max<Duration>(a_.sample_period, 1));
    return static_cast<std::size_t>(std::min(255.0, ms * 1e6 / period));
  }
  void Filter();
  Thresholds ThresholdsOf(const std::vector<float>& vel, std::size_t lo, std::size_t hi,
                          std::size_t max_values);
  std::vector<Span> Peaks(const std::vector<float>& vel, std::size_t lo, std::size_t hi,
                          float threshold) const;
  std::size_t Onset(std::size_t i, std::size_t lo, float threshold) const;
  std::size_t Offset(std::size_t i, std::size_t hi, float threshold) const;
  std::size_t IndexAt(std::size_t from, Duration offset, std::size_t lo, std::size_t hi) const;
  bool InSaccade(std::size_t i) const {  // a saccade's or its oscillation's sample
    return labels_[i] == SampleClass::kSaccade || labels_[i] == SampleClass::kPso;
  }
  bool Marked(std::size_t lo, std::size_t hi) const;  // any sample of [lo, hi) InSaccade
  double Amplitude(std::size_t first, std::size_t last) const {
    return RadToDeg(AngleBetween(p_.direction[first], p_.direction[last]));
  }
  int DetectSaccades(std::size_t lo, std::size_t hi, bool first_pass);
  void Pso(const Span& saccade, std::size_t hi, const Thresholds& th);
  void ClassifyBetweenSaccades(std::size_t lo, std::size_t hi);
  void FixationsOrPursuits();
  void MarkPursuits(std::size_t first, std::size_t end, float thr, std::vector<char>* pursuit);
  void LabelPieces(std::size_t first, const std::vector<char>& pursuit);
  void SlowSpeeds(std::size_t first, std::size_t end, float* speed) const;  // speed[0, end - first)

  const GazeAngles& a_;
  const AdaptiveOptions& o_;
  const std::vector<Timestamp>& t_;
  std::vector<SampleClass>& labels_;
  detail::Prepared p_;             // directions smoothed in place
  std::vector<float> vel_, fast_;  // velocities of the smoothed and (median_ms) the median-filtered gaze
  std::vector<float> scratch_;
  std::vector<double> sum_, sum2_;
  std::vector<std::size_t> starts_;
  std::vector<Span> stretches_;  // the intersaccadic stretches left for fixation or pursuit
  std::vector<float> slow_;      // their samples' slow speeds (SlowSpeeds), deg/s
};

void Adaptive::Filter() {
  const std::size_t sg = Samples(o_.smoothing_ms), med = Samples(o_.median_ms);
  const std::size_t sg_half = sg >= 5 ? (sg - 1) / 2 : 0;  // an odd window of at least 5 samples
  std::vector<Vec3f> raw = p_.direction, medians;
  if (med >= 2) medians = p_.direction;
  ForEachRun(p_, 0, t_.size(), [&](std::size_t first, std::size_t end) {
    if (o_.spike_filter) FilterSpikes(first, end, &raw);
    if (sg_half > 0) {
      SmoothQuadratic(t_, first, end, sg_half, a_.sample_period, raw, &p_.direction);
    } else {
      std::copy(raw.begin() + static_cast<std::ptrdiff_t>(first),
                raw.begin() + static_cast<std::ptrdiff_t>(end),
                p_.direction.begin() + static_cast<std::ptrdiff_t>(first));
    }
    if (med >= 2) MedianFilter(first, end, med / 2, p_.direction, &medians);
  });
  const auto max_v = static_cast<float>(o_.max_velocity_deg_s);
  Velocities(t_, p_, p_.direction, max_v, &vel_);
  if (med >= 2) Velocities(t_, p_, medians, max_v, &fast_);
}

// Centre and spread of the sorted values v[0, n): median and MAD (scaled to σ), or mean and SD
// (from the prefix sums `sum`, `sum2` of v and v²).
void CentreAndSpread(const std::vector<float>& v, std::size_t n, bool robust, const std::vector<double>& sum,
                     const std::vector<double>& sum2, double* centre, double* spread) {
  if (!robust) {
    const double mean = sum[n] / static_cast<double>(n);
    *centre = mean;
    *spread = std::sqrt(std::max(0.0, sum2[n] / static_cast<double>(n) - mean * mean));
    return;
  }
  double mad = 0;
  detail::MedianAndMad(v.data(), n, centre, &mad);
  *spread = 1.4826 * mad;
}

// Nyström & Holmqvist's iteration over the velocities in [lo, hi), evenly thinned to fewer than
// 2 × max_values of them (the smoothed velocities of neighbouring samples are alike: a second of
// them holds some 50 independent values, whatever the rate): sorted once, each round takes the
// ones below the threshold as a prefix.
Thresholds Adaptive::ThresholdsOf(const std::vector<float>& vel, std::size_t lo, std::size_t hi,
                                  std::size_t max_values) {
  std::vector<float>& v = scratch_;
  v.clear();
  const std::size_t stride = std::max<std::size_t>(1, (hi - lo) / max_values);
  for (std::size_t i = lo; i < hi; i += stride)
    if (std::isfinite(vel[i])) v.push_back(vel[i]);
  if (v.empty()) return {};
  std::sort(v.begin(), v.end());
  if (!o_.robust) {
    sum_.assign(v.size() + 1, 0.0);
    sum2_.assign(v.size() + 1, 0.0);
    for (std::size_t k = 0; k < v.size(); ++k)
      sum_[k + 1] = sum_[k] + v[k], sum2_[k + 1] = sum2_[k] + static_cast<double>(v[k]) * v[k];
  }
  const double f = o_.noise_factor;
  double peak = o_.start_threshold_deg_s, centre = 0, spread = 0;
  bool measured = false;
  for (int iteration = 0; iteration < 30; ++iteration) {
    const auto n =
        static_cast<std::size_t>(std::lower_bound(v.begin(), v.end(), static_cast<float>(peak)) - v.begin());
    if (n == 0) break;
    CentreAndSpread(v, n, o_.robust, sum_, sum2_, &centre, &spread);
    measured = true;
    const double next = centre + 2 * f * spread;
    if (!(next > 0)) break;  // noiseless data: keep the threshold before
    const bool converged = std::abs(next - peak) <= 1.0;
    peak = next;
    if (converged) break;
  }
  if (!measured) return {};
  return {static_cast<float>(peak), static_cast<float>(centre + f * spread)};
}

// Runs of velocity above the threshold, [first, end), where end is the first sample at or below
// it (or without a velocity).
std::vector<Span> Adaptive::Peaks(const std::vector<float>& vel, std::size_t lo, std::size_t hi,
                                  float threshold) const {
  std::vector<Span> peaks;
  for (std::size_t i = lo; i < hi;) {
    if (!(vel[i] > threshold)) {
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    while (j < hi && vel[j] > threshold) ++j;
    peaks.push_back({i, j});
    i = j;
  }
  return peaks;
}

// Back from i to the first velocity minimum at or below the threshold (not past lo nor into a
// sample without a velocity).
std::size_t Adaptive::Onset(std::size_t i, std::size_t lo, float threshold) const {
  while (i > lo && std::isfinite(vel_[i - 1]) && (vel_[i] > threshold || vel_[i] >= vel_[i - 1])) --i;
  return i;
}

// Forward from i to the first velocity minimum at or below the threshold, before hi.
std::size_t Adaptive::Offset(std::size_t i, std::size_t hi, float threshold) const {
  while (i + 1 < hi && std::isfinite(vel_[i + 1]) && (vel_[i] > threshold || vel_[i] > vel_[i + 1])) ++i;
  return i;
}

// The sample offset away in time from `from` (negative: earlier), within [lo, hi).
std::size_t Adaptive::IndexAt(std::size_t from, Duration offset, std::size_t lo, std::size_t hi) const {
  std::size_t i = from;
  if (offset < 0) {
    while (i > lo && t_[i - 1] >= t_[from] + offset) --i;
  } else {
    while (i + 1 < hi && t_[i + 1] <= t_[from] + offset) ++i;
  }
  return i;
}

bool Adaptive::Marked(std::size_t lo, std::size_t hi) const {
  for (std::size_t i = lo; i < hi; ++i)
    if (InSaccade(i)) return true;
  return false;
}

// Saccades among the velocity peaks of [lo, hi), fastest and longest first; returns how many.
int Adaptive::DetectSaccades(std::size_t lo, std::size_t hi, bool first_pass) {
  // The first pass finds peaks on the median-filtered velocities with the whole recording's
  // thresholds, then sets each saccade's own from its context; later passes use the stretch's.
  const std::vector<float>& find_on = first_pass && !fast_.empty() ? fast_ : vel_;
  const Thresholds stretch = ThresholdsOf(find_on, lo, hi, first_pass ? 1 << 16 : kWindowValues);
  std::vector<Span> peaks = Peaks(find_on, lo, hi, stretch.peak);
  std::vector<double> sums(peaks.size());
  for (std::size_t k = 0; k < peaks.size(); ++k)
    for (std::size_t i = peaks[k].first; i < peaks[k].end; ++i) sums[k] += vel_[i] == vel_[i] ? vel_[i] : 0;
  std::vector<std::size_t> order(peaks.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t x, std::size_t y) { return sums[x] > sums[y]; });

  const Duration min_gap = Ms(o_.min_intersaccade_ms), context = Ms(o_.context_ms);
  const double seconds =
      1e-9 * static_cast<double>(t_[hi - 1] - t_[lo]) + 1e-9 * static_cast<double>(a_.sample_period);
  int found = 0;
  for (std::size_t k : order) {
    const Span& peak = peaks[k];
    Thresholds th = stretch;
    if (first_pass && context > 0) {
      const std::size_t ws = IndexAt(peak.first, -context / 2, lo, hi);
      const Duration before = t_[peak.first] - t_[ws];
      const std::size_t we = IndexAt(peak.end - 1, context - before, lo, hi) + 1;
      th = ThresholdsOf(vel_, ws, we, kWindowValues);
    }
    // The saccade's core: where the velocity passes the peak threshold (the candidate's own samples
    // may not, in the first pass: the median filter takes the noise off smooth pursuit, not the motion).
    std::size_t core_first = peak.end, core_last = peak.first;
    for (std::size_t i = peak.first; i < peak.end; ++i)
      if (vel_[i] > th.peak) core_first = std::min(core_first, i), core_last = i;
    if (core_first == peak.end || !std::isfinite(th.onset)) continue;
    Span s{Onset(core_first, lo, th.onset), Offset(core_last, hi, th.onset)};
    if (s.end <= s.first || t_[s.end] - t_[s.first] < Ms(o_.min_saccade_ms)) continue;
    if (!first_pass && (t_[s.first] - t_[lo] < min_gap || t_[hi - 1] - t_[s.end] < min_gap)) continue;
    if (Marked(IndexAt(s.first, -min_gap, lo, hi), IndexAt(s.end, min_gap, lo, hi) + 1)) continue;
    for (std::size_t i = s.first; i < s.end; ++i) labels_[i] = SampleClass::kSaccade;
    starts_.push_back(s.first);
    starts_.push_back(s.end);
    ++found;
    if (o_.max_pso_ms > 0) Pso(s, hi, th);
    if (first_pass && o_.max_saccade_rate_hz > 0 && found > o_.max_saccade_rate_hz * seconds) break;
  }
  return found;
}

// A post-saccadic oscillation after `saccade`: velocity back above the peak threshold (strong) or
// the onset threshold (weak) within max_pso_ms, ending at the next velocity minimum; kept when its
// amplitude is smaller than the saccade's.
void Adaptive::Pso(const Span& saccade, std::size_t hi, const Thresholds& th) {
  const std::size_t first = saccade.end;
  const std::size_t window_end = IndexAt(first, Ms(o_.max_pso_ms), first, hi) + 1;
  std::vector<Span> peaks = Peaks(vel_, first, window_end, th.peak);
  if (peaks.empty()) peaks = Peaks(vel_, first, window_end, th.onset);
  if (peaks.empty()) return;
  const std::size_t end = Offset(peaks.back().end - 1, window_end, th.onset);
  if (end <= first + 1) return;
  for (std::size_t i = first; i < end; ++i)
    if (!std::isfinite(vel_[i]) || labels_[i] == SampleClass::kSaccade) return;
  if (!(Amplitude(first, end - 1) < Amplitude(saccade.first, saccade.end - 1))) return;
  for (std::size_t i = first; i < end; ++i) labels_[i] = SampleClass::kPso;
  starts_.push_back(end);
}

// Everything in [lo, hi) not yet labelled: more saccades where a stretch of usable samples is long
// enough to hold one with its margins; the stretches left go to stretches_ for fixation or pursuit. A work
// list instead of recursion: each stretch that yields saccades is split into the stretches between them.
void Adaptive::ClassifyBetweenSaccades(std::size_t lo, std::size_t hi) {
  const double room_ms = 2 * o_.min_intersaccade_ms + o_.min_saccade_ms + o_.max_pso_ms;
  std::vector<Span> work{{lo, hi}};
  while (!work.empty()) {
    const Span w = work.back();
    work.pop_back();
    ForEachRun(p_, w.first, w.end, [&](std::size_t first, std::size_t end) {
      // The free stretches of this run (between saccades already found).
      for (std::size_t i = first; i < end;) {
        if (InSaccade(i)) {
          ++i;
          continue;
        }
        std::size_t j = i + 1;
        while (j < end && !InSaccade(j)) ++j;
        if (ToMilliseconds(t_[j - 1] - t_[i]) > room_ms && DetectSaccades(i, j, false) > 0) {
          work.push_back({i, j});
        } else {
          stretches_.push_back({i, j});
        }
        i = j;
      }
    });
  }
}

// The gaze's speed in [first, end), deg/s, as the slope of a straight line fitted over
// pursuit_window_ms around each sample (clipped to the stretch): a low-pass that, unlike a moving
// average, stays unbiased at the stretch's ends, where a pursuit typically starts and ends.
void Adaptive::SlowSpeeds(std::size_t first, std::size_t end, float* speed) const {
  const std::size_t m = end - first;
  // Prefix sums of t, t², x and t·x, with t in seconds from the stretch's first sample.
  std::vector<double> st(m + 1, 0.0), stt(m + 1, 0.0);
  std::vector<glm::dvec3> sx(m + 1, glm::dvec3(0.0)), stx(m + 1, glm::dvec3(0.0));
  for (std::size_t k = 0; k < m; ++k) {
    const double t = 1e-9 * static_cast<double>(t_[first + k] - t_[first]);
    const glm::dvec3 x(p_.direction[first + k]);
    st[k + 1] = st[k] + t, stt[k + 1] = stt[k] + t * t;
    sx[k + 1] = sx[k] + x, stx[k + 1] = stx[k] + t * x;
  }
  const Duration half = std::max<Duration>(Ms(0.5 * o_.pursuit_window_ms), a_.sample_period);
  std::fill(speed, speed + m, 0.0f);
  for (std::size_t k = 0, lo = 0, hi = 0; k < m; ++k) {  // the window [lo, hi)
    while (t_[first + k] - t_[first + lo] > half) ++lo;
    while (hi < m && t_[first + hi] - t_[first + k] <= half) ++hi;
    const auto n = static_cast<double>(hi - lo);
    const double sum_t = st[hi] - st[lo], var = n * (stt[hi] - stt[lo]) - sum_t * sum_t;
    if (hi - lo < 2 || !(var > 0)) continue;
    const glm::dvec3 slope = (n * (stx[hi] - stx[lo]) - sum_t * (sx[hi] - sx[lo])) / var;  // rad/s
    speed[k] = static_cast<float>(RadToDeg(glm::length(slope)));
  }
}

// Every intersaccadic stretch found: fixation, or pursuit where the slow speed passes the
// threshold — the option's, or where pursuit_relative is set, that share of the recording's typical
// pursuit speed (the median slow speed of the samples above the option's threshold) if higher.
// Where fixations that drift faster than the option's threshold take more time than pursuits, that
// median is theirs and the threshold stays about the option's (tested; the 90th percentile instead
// held out at 0.57 / 0.52 on the benchmark's dots against the median's 0.80 / 0.70).
void Adaptive::FixationsOrPursuits() {
  float thr = static_cast<float>(o_.pursuit_threshold_deg_s);
  const bool pursuit = thr > 0;
  if (pursuit) {
    slow_.assign(t_.size(), 0.0f);
    for (const Span& s : stretches_)
      if (s.end - s.first >= 3) SlowSpeeds(s.first, s.end, slow_.data() + s.first);
    if (o_.pursuit_relative > 0) {
      scratch_.clear();
      for (const Span& s : stretches_)
        for (std::size_t i = s.first; i < s.end; ++i)
          if (slow_[i] > thr) scratch_.push_back(slow_[i]);
      if (!scratch_.empty()) {
        auto mid = scratch_.begin() + static_cast<std::ptrdiff_t>(scratch_.size() / 2);
        std::nth_element(scratch_.begin(), mid, scratch_.end());
        thr = std::max(thr, static_cast<float>(o_.pursuit_relative) * *mid);
      }
    }
  }
  std::vector<char> marks;
  for (const Span& s : stretches_) {
    if (t_[s.end - 1] - t_[s.first] + a_.sample_period < Ms(o_.min_fixation_ms)) continue;
    marks.assign(s.end - s.first, 0);
    if (pursuit && s.end - s.first >= 3) MarkPursuits(s.first, s.end, thr, &marks);
    LabelPieces(s.first, marks);
  }
}

// pursuit[k] = 1 for the samples first + k of pursuits (slow speed above `thr`) at least
// min_pursuit_ms long.
void Adaptive::MarkPursuits(std::size_t first, std::size_t end, float thr, std::vector<char>* pursuit) {
  const std::size_t m = end - first;
  const float* v = slow_.data() + first;
  for (std::size_t k = 0; k < m;) {
    if (!(v[k] > thr)) {
      ++k;
      continue;
    }
    std::size_t on = k, off = k;
    while (off + 1 < m && v[off + 1] > thr) ++off;
    k = off + 1;
    // The fit spreads the pursuit's start and end over half a window: its borders are where the
    // speed passes a share of the pursuit's own (its median; half: where a smoothed step in
    // speed is), or the threshold if that is higher.
    scratch_.assign(v + on, v + off + 1);
    auto mid = scratch_.begin() + static_cast<std::ptrdiff_t>(scratch_.size() / 2);
    std::nth_element(scratch_.begin(), mid, scratch_.end());
    const float border = std::max(thr, static_cast<float>(o_.pursuit_border) * *mid);
    while (on < off && !(v[on] > border)) ++on;
    while (off > on && !(v[off] > border)) --off;
    if (t_[first + off] - t_[first + on] >= Ms(o_.min_pursuit_ms))
      std::fill(pursuit->begin() + static_cast<std::ptrdiff_t>(on),
                pursuit->begin() + static_cast<std::ptrdiff_t>(off) + 1, 1);
  }
}

// Labels the stretch from `first` by runs of `pursuit`: runs shorter than their kind's minimum are
// dropped, neighbours of one kind join, and the border between two kinds falls in the middle of
// what was dropped between them; nothing left: one fixation.
void Adaptive::LabelPieces(std::size_t first, const std::vector<char>& pursuit) {
  struct Piece {
    char kind;
    std::size_t first, last;  // inclusive, relative to `first`
  };
  const std::size_t m = pursuit.size();
  std::vector<Piece> pieces;
  for (std::size_t k = 0; k < m;) {
    std::size_t j = k;
    while (j + 1 < m && pursuit[j + 1] == pursuit[k]) ++j;
    Piece run{pursuit[k], k, j};
    k = j + 1;
    if (t_[first + run.last] - t_[first + run.first] + a_.sample_period <
        Ms(run.kind ? o_.min_pursuit_ms : o_.min_fixation_ms))
      continue;
    if (!pieces.empty() && pieces.back().kind == run.kind) {
      pieces.back().last = run.last;
      continue;
    }
    if (!pieces.empty()) {
      const std::size_t border = pieces.back().last + (run.first - pieces.back().last) / 2;
      pieces.back().last = border;
      run.first = border + 1;
    }
    pieces.push_back(run);
  }
  if (pieces.empty()) pieces.push_back({0, 0, m - 1});
  pieces.front().first = 0;
  pieces.back().last = m - 1;
  for (const Piece& piece : pieces) {
    starts_.push_back(first + piece.first);
    for (std::size_t k = piece.first; k <= piece.last; ++k)
      labels_[first + k] = piece.kind ? SampleClass::kPursuit : SampleClass::kFixation;
  }
}

std::vector<std::size_t> Adaptive::Run() {
  const std::size_t n = t_.size();
  if (n == 0) return {};
  Filter();
  DetectSaccades(0, n, true);
  ClassifyBetweenSaccades(0, n);
  FixationsOrPursuits();
  std::sort(starts_.begin(), starts_.end());
  return starts_;
}

}  // namespace

Detection DetectAdaptive(const GazeAngles& a, const Recording& rec, const AdaptiveOptions& o) {
  REGARD_CHECK(o.Check().empty());
  Detection d;
  d.method = "adaptive";
  LabelBlinks(a, o.blinks, &d.labels);
  const std::vector<std::size_t> starts = Adaptive(a, o, &d.labels).Run();
  const Duration max_step = detail::MaxStep(a, o.gap_fill ? o.max_gap_ms : 0.0);
  d.events = BuildEvents(a, rec, d.labels, starts, max_step);
  detail::AddWarnings(a, {max_step, 0, 0, o.min_fixation_ms, 2, "min_fixation_ms"}, &d.warnings);
  const double period_ms = ToMilliseconds(a.sample_period);
  if (o.max_pso_ms > 0 && period_ms > 0 && o.max_pso_ms < static_cast<double>(kPsoSamples) * period_ms)
    d.warnings.push_back(
        "at " + std::to_string(std::lround(1000.0 / period_ms)) + " Hz the " +
        std::to_string(std::lround(o.max_pso_ms)) + " ms after a saccade hold fewer than " +
        std::to_string(kPsoSamples) +
        " samples: post-saccadic oscillations are labelled roughly (their borders are a sample or two off)");
  if (o.smoothing_ms > 0 && period_ms > 0 && o.smoothing_ms < 5 * period_ms)
    d.warnings.push_back("at " + std::to_string(std::lround(1000.0 / period_ms)) + " Hz the " +
                         std::to_string(std::lround(o.smoothing_ms)) +
                         " ms Savitzky-Golay window holds fewer than 5 samples: the gaze is not smoothed, so "
                         "the thresholds follow the raw sample-to-sample noise");
  return d;
}

}  // namespace regard::fixations
