// I-DT after Salvucci & Goldberg (2000), in O(n): the window's x and y ranges are kept in monotonic
// queues, so growing the window on the right and dropping samples on the left cost O(1) amortized
// instead of recomputing each window's dispersion. x and y are angles (degrees) on a tangent plane
// around a reference direction, re-centred when the gaze moves far from it (after saccades), so the
// measure holds in any frame — including world directions near the floor or the ceiling.
//
// The maximum pairwise angle is decided exactly, mostly in O(1) per step: the tangent plane is
// gnomonic, which maps great circles to straight lines, so the window's bounding box there is a
// spherical quadrilateral that holds every direction of the window, and the window's convex hull
// there is its spherical hull. Inside a small cap the farthest point of a convex set from any
// direction is one of its vertices, so
//   - the 3D angle between the samples at the window's x (or y) extremes is a lower bound, and
//   - the largest 3D angle between two box corners (or from a new sample to a box corner) an upper
//     bound;
// only when the threshold lies between the two is the hull built (Andrew's monotone chain, grown
// from the last hull while the window only grows) and its vertex pairs compared.
#include <algorithm>
#include <cmath>
#include <limits>

#include "internal.h"
#include "regard/fixations/detect.h"

namespace regard::fixations {

const char* DispersionName(Dispersion d) { return d == Dispersion::kRanges ? "ranges" : "max-angle"; }

bool ParseDispersion(const std::string& name, Dispersion* d) {
  if (name == "ranges") {
    *d = Dispersion::kRanges;
  } else if (name == "max-angle") {
    *d = Dispersion::kMaxAngle;
  } else {
    return false;
  }
  return true;
}

std::string IdtOptions::Check() const {
  if (!(max_dispersion_deg > 0)) return "max_dispersion_deg: must be > 0";
  if (!(min_duration_ms > 0)) return "min_duration_ms: must be > 0";
  if (!(max_duration_ms == 0 || max_duration_ms >= min_duration_ms))
    return "max_duration_ms: must be 0 (no limit) or >= min_duration_ms";
  if (!(max_gap_ms >= 0)) return "max_gap_ms: must be >= 0";
  return blinks.Check();
}

namespace {

// Gnomonic tangent-plane coordinates around a reference direction, in degrees (tan of the angle,
// scaled): within 2° of the reference they differ from true angles by less than 0.05 %. While the
// window slides (through saccades) it is re-centred only when a sample lies beyond
// max(20°, 3 × the threshold); a window about to become a fixation is re-centred on its first
// sample first, so every accepted fixation is measured within a couple of degrees of its centre.
struct Plane {
  Vec3d r{0, 0, -1}, e1{1, 0, 0}, e2{0, 1, 0};
  void CenterOn(const Vec3d& d) {
    r = glm::normalize(d);
    const Vec3d up = std::abs(r.y) < 0.9 ? Vec3d(0, 1, 0) : Vec3d(1, 0, 0);
    e1 = glm::normalize(glm::cross(up, r)) * -1.0;  // for r = -Z: e1 = +X
    e2 = glm::cross(r, e1) * -1.0;                  // and e2 = +Y
  }
  double X(const Vec3d& d) const { return RadToDeg(glm::dot(d, e1) / glm::dot(d, r)); }
  double Y(const Vec3d& d) const { return RadToDeg(glm::dot(d, e2) / glm::dot(d, r)); }
  // The unit direction at plane coordinates (x, y).
  Vec3d At(double x, double y) const { return glm::normalize(r + DegToRad(x) * e1 + DegToRad(y) * e2); }
  bool Near(const Vec3d& d) const { return glm::dot(d, r) > cos_near; }
  double cos_near = 0.99619469809174553;  // cos(5°)
};

// Min and max of a window of values that grows at the right and now and then drops samples at the
// left. While it only grows they are a running min and max, with no branch to mispredict on noisy
// values; from its first drop on, monotonic queues of (position, value) in flat vectors with a
// moving head, built from the window's values (kept since it began) and turned back into a running
// min and max by Grow(). Of equal values, the newest position is the one reported, in both modes.
class Range {
 public:
  void Clear() {
    values_.clear(), lo_.clear(), hi_.clear();
    values_head_ = lo_head_ = hi_head_ = 0;
    sliding_ = false;
    min_ = std::numeric_limits<double>::infinity(), max_ = -min_;
  }
  void Push(std::size_t i, double v) {
    values_.emplace_back(i, v);
    if (sliding_) {
      QueuePush(i, v);
      return;
    }
    if (v <= min_) min_ = v, min_at_ = i;
    if (v >= max_) max_ = v, max_at_ = i;
  }
  void PopBefore(std::size_t i) {
    while (values_head_ < values_.size() && values_[values_head_].first < i) ++values_head_;
    Compact(&values_, &values_head_);
    if (!sliding_) {  // the first drop since the window last only grew: queues of what is left
      sliding_ = true;
      BuildQueues();
    } else {
      while (lo_head_ < lo_.size() && lo_[lo_head_].first < i) ++lo_head_;
      while (hi_head_ < hi_.size() && hi_[hi_head_].first < i) ++hi_head_;
      Compact(&lo_, &lo_head_);
      Compact(&hi_, &hi_head_);
    }
    min_ = lo_[lo_head_].second, min_at_ = lo_[lo_head_].first;
    max_ = hi_[hi_head_].second, max_at_ = hi_[hi_head_].first;
  }
  // From now on the window only grows (until the next PopBefore).
  void Grow() { sliding_ = false; }
  // The range if v were added.
  double With(double v) const { return std::max(max_, v) - std::min(min_, v); }
  double Get() const { return max_ - min_; }
  double Min() const { return min_; }
  double Max() const { return max_; }
  std::size_t MinAt() const { return min_at_; }  // the window position holding Min()
  std::size_t MaxAt() const { return max_at_; }

 private:
  using Queue = std::vector<std::pair<std::size_t, double>>;
  void QueuePush(std::size_t i, double v) {
    while (lo_.size() > lo_head_ && lo_.back().second >= v) lo_.pop_back();
    while (hi_.size() > hi_head_ && hi_.back().second <= v) hi_.pop_back();
    lo_.emplace_back(i, v);
    hi_.emplace_back(i, v);
    min_ = lo_[lo_head_].second, min_at_ = lo_[lo_head_].first;
    max_ = hi_[hi_head_].second, max_at_ = hi_[hi_head_].first;
  }
  // The queues of the window's values, as pushing them one by one would leave them: a value stays
  // in the min queue if it is below every later one (in the max queue, above), so one backward
  // scan finds them, with branches that rarely change (records in noise are few).
  void BuildQueues() {
    lo_.clear(), hi_.clear();
    lo_head_ = hi_head_ = 0;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t k = values_.size(); k-- > values_head_;) {
      const double v = values_[k].second;
      if (v < lo) lo = v, lo_.push_back(values_[k]);
      if (v > hi) hi = v, hi_.push_back(values_[k]);
    }
    std::reverse(lo_.begin(), lo_.end());
    std::reverse(hi_.begin(), hi_.end());
  }
  // Drops the popped front once it is most of the storage (a window sliding a long way).
  static void Compact(Queue* q, std::size_t* head) {
    if (*head < 4096 || *head * 2 < q->size()) return;
    q->erase(q->begin(), q->begin() + static_cast<std::ptrdiff_t>(*head));
    *head = 0;
  }
  Queue values_, lo_, hi_;
  std::size_t values_head_ = 0, lo_head_ = 0, hi_head_ = 0;
  bool sliding_ = false;
  double min_ = 0, max_ = 0;
  std::size_t min_at_ = 0, max_at_ = 0;
};

constexpr double kCos2 = 0.99939082701909576;  // cos(2°)

// The convex hull (counter-clockwise, no collinear points) of the window positions in `pts`, whose
// plane coordinates are at(k) = xy[k - base]; overwrites pts with the hull's vertices.
void Hull(const std::vector<std::pair<double, double>>& xy, std::size_t base, std::vector<std::size_t>* pts,
          std::vector<std::size_t>* scratch) {
  std::vector<std::size_t>& p = *pts;
  auto at = [&](std::size_t k) -> const std::pair<double, double>& { return xy[k - base]; };
  std::sort(p.begin(), p.end(), [&](std::size_t a, std::size_t b) { return at(a) < at(b); });
  if (p.size() < 3) return;
  auto cross = [&](std::size_t o, std::size_t a, std::size_t b) {
    return (at(a).first - at(o).first) * (at(b).second - at(o).second) -
           (at(a).second - at(o).second) * (at(b).first - at(o).first);
  };
  std::vector<std::size_t>& h = *scratch;
  h.assign(2 * p.size(), 0);
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);  // the last point repeats the first
  p.swap(h);
}

}  // namespace

namespace detail {

void IdtCore(const GazeAngles& a, const std::vector<char>& usable, const std::vector<char>& barrier,
             const IdtOptions& o, std::vector<SampleClass>* labels, std::vector<std::size_t>* starts) {
  const std::vector<Timestamp>& t = a.time;
  // The usable samples, as 32-bit indices (half the memory to write; a recording of 2^32 samples
  // would hold 90 GB of gaze angles).
  REGARD_CHECK(a.size() <= std::numeric_limits<std::uint32_t>::max());
  std::vector<std::uint32_t> v;
  v.reserve(a.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    if (usable[i]) v.push_back(static_cast<std::uint32_t>(i));
  const std::size_t m = v.size();
  const auto max_gap = static_cast<Duration>(o.max_gap_ms * 1e6);
  const auto min_dur = static_cast<Duration>(o.min_duration_ms * 1e6);
  const auto max_dur = static_cast<Duration>(o.max_duration_ms * 1e6);
  // May usable samples k-1 and k share a window? Not across a barrier or a long gap.
  auto joined = [&](std::size_t k) {
    if (t[v[k]] < t[v[k - 1]] || t[v[k]] - t[v[k - 1]] - a.sample_period > max_gap) return false;
    for (std::size_t s = v[k - 1] + 1; s < v[k]; ++s)
      if (barrier[s]) return false;
    return true;
  };
  auto duration = [&](std::size_t i, std::size_t j) { return t[v[j]] - t[v[i]] + a.sample_period; };

  Plane plane;
  plane.cos_near = std::cos(DegToRad(std::max(20.0, 3.0 * o.max_dispersion_deg)));
  Range rx, ry;
  std::size_t centre = 0;  // the window position the plane is centred on
  // Window positions (ascending) that lay outside the plane's near cone when it was last centred.
  std::vector<std::size_t> far;
  std::size_t far_head = 0;
  // Re-centres on v[c] (default: the window's first sample) and refills [i, j].
  auto rebuild = [&](std::size_t i, std::size_t j, std::size_t c) {
    centre = c;
    plane.CenterOn(Vec3d(a.direction[v[c]]));
    rx.Clear(), ry.Clear();
    far.clear(), far_head = 0;
    for (std::size_t k = i; k <= j; ++k) {
      const Vec3d dk(a.direction[v[k]]);
      if (!plane.Near(dk)) far.push_back(k);
      rx.Push(k, plane.X(dk)), ry.Push(k, plane.Y(dk));
    }
  };
  // Whether the window from position i on holds a sample beyond the near cone.
  auto has_far = [&](std::size_t i) {
    while (far_head < far.size() && far[far_head] < i) ++far_head;
    return far_head < far.size();
  };

  const bool max_angle = o.dispersion == Dispersion::kMaxAngle;
  const double cos_max = std::cos(DegToRad(o.max_dispersion_deg));
  auto dir = [&](std::size_t k) { return Vec3d(a.direction[v[k]]); };
  // The window's box corners, as directions.
  auto corners = [&](Vec3d c[4]) {
    c[0] = plane.At(rx.Min(), ry.Min()), c[1] = plane.At(rx.Max(), ry.Min());
    c[2] = plane.At(rx.Max(), ry.Max()), c[3] = plane.At(rx.Min(), ry.Max());
  };
  // The hull of [i, j], kept while the window only grows at the right.
  std::vector<std::size_t> hull, scratch;
  std::vector<std::pair<double, double>> xy;  // plane coordinates of [hull_i, hull_j]
  std::size_t hull_i = std::numeric_limits<std::size_t>::max(), hull_j = 0;
  auto hull_of = [&](std::size_t i, std::size_t j) -> const std::vector<std::size_t>& {
    std::size_t from = hull_j + 1;
    if (hull_i != i || hull_j > j || hull.empty()) {
      hull.clear();
      hull_i = from = i;
    }
    for (std::size_t k = from; k <= j; ++k) hull.push_back(k);
    xy.resize(j - hull_i + 1);
    for (std::size_t k : hull) xy[k - hull_i] = {plane.X(dir(k)), plane.Y(dir(k))};
    Hull(xy, hull_i, &hull, &scratch);
    hull_j = j;
    return hull;
  };

  // Is the dispersion of [i, j] within the threshold?
  auto window_ok = [&](std::size_t i, std::size_t j) {
    if (has_far(i)) {
      // Two samples at least max(20°, 3 × threshold) apart, if the centre is still in the window.
      if (centre >= i) return false;
      rebuild(i, j, j);
      if (has_far(i)) return false;
    }
    if (!max_angle) return rx.Get() + ry.Get() <= o.max_dispersion_deg;
    if (glm::dot(dir(rx.MinAt()), dir(rx.MaxAt())) < cos_max ||
        glm::dot(dir(ry.MinAt()), dir(ry.MaxAt())) < cos_max)
      return false;
    Vec3d c[4];
    corners(c);
    double lowest = 1.0;
    for (int p = 0; p < 4; ++p)
      for (int q = p + 1; q < 4; ++q) lowest = std::min(lowest, glm::dot(c[p], c[q]));
    if (lowest >= cos_max) return true;
    const std::vector<std::size_t>& h = hull_of(i, j);
    for (std::size_t p = 0; p < h.size(); ++p)
      for (std::size_t q = p + 1; q < h.size(); ++q)
        if (glm::dot(dir(h[p]), dir(h[q])) < cos_max) return false;
    return true;
  };
  // Adds usable sample k to the window (re-centring first if it lies far from the reference).
  auto add = [&](std::size_t i, std::size_t k) {
    const Vec3d dk(a.direction[v[k]]);
    if (!plane.Near(dk)) {
      // Far from the centre: the window now spans a saccade and will be dropped sample by sample;
      // centre on the newest sample, near which the next fixation lies.
      rebuild(i, k, k);
      return;
    }
    rx.Push(k, plane.X(dk)), ry.Push(k, plane.Y(dk));
  };
  // The maximum pairwise angle if sample direction dk joined [i, j]: within the threshold?
  auto max_angle_joins = [&](std::size_t i, std::size_t j, const Vec3d& dk) {
    for (std::size_t e : {rx.MinAt(), rx.MaxAt(), ry.MinAt(), ry.MaxAt()})
      if (glm::dot(dk, dir(e)) < cos_max) return false;
    Vec3d c[4];
    corners(c);
    double lowest = 1.0;
    for (const Vec3d& corner : c) lowest = std::min(lowest, glm::dot(dk, corner));
    if (lowest >= cos_max) return true;
    for (std::size_t e : hull_of(i, j))
      if (glm::dot(dk, dir(e)) < cos_max) return false;
    return true;
  };
  // Adds sample k to the fixation window [i, j] if the dispersion stays within the threshold (the
  // window's own dispersion is within it); whether it did.
  auto join = [&](std::size_t i, std::size_t j, std::size_t k) {
    const Vec3d dk = dir(k);
    if (!plane.Near(dk)) {
      if (centre != i) rebuild(i, j, i);  // centre on the window's first sample and look again
      // Still far from a member: at least max(20°, 3 × threshold) from it — it breaks the threshold.
      if (!plane.Near(dk)) return false;
    }
    const double x = plane.X(dk), y = plane.Y(dk);
    if (!max_angle) {
      if (rx.With(x) + ry.With(y) > o.max_dispersion_deg) return false;
    } else if (!max_angle_joins(i, j, dk)) {
      return false;
    }
    rx.Push(k, x), ry.Push(k, y);
    return true;
  };

  std::size_t i = 0, j = 0;
  bool fresh = true;  // the window [i, j] must be rebuilt
  while (i < m) {
    if (fresh) {
      j = i;
      rebuild(i, i, i);
      fresh = false;
    }
    // Grow to the minimum duration.
    while (duration(i, j) < min_dur && j + 1 < m && joined(j + 1)) add(i, ++j);
    if (duration(i, j) < min_dur) {  // a gap or the end came first: no window starting in [i, j] can make it
      i = j + 1;
      fresh = true;
      continue;
    }
    if (centre != i && glm::dot(dir(i), plane.r) < kCos2 && window_ok(i, j))
      rebuild(i, j, i);      // a fixation candidate far from the centre: measure it around its own start
    if (!window_ok(i, j)) {  // drop the first sample, keep the rest
      ++i;
      if (i > j) {
        fresh = true;
        continue;
      }
      rx.PopBefore(i), ry.PopBefore(i);
      continue;
    }
    // A fixation: extend while the next sample keeps the dispersion under the threshold (the sample
    // that breaks it is never included) and the maximum duration allows.
    rx.Grow(), ry.Grow();
    while (j + 1 < m && joined(j + 1) && (max_dur == 0 || duration(i, j + 1) <= max_dur) && join(i, j, j + 1))
      ++j;
    for (std::size_t k = v[i]; k <= v[j]; ++k)
      if ((*labels)[k] != SampleClass::kBlink) (*labels)[k] = SampleClass::kFixation;
    starts->push_back(v[i]);
    if (v[j] + 1 < a.size()) starts->push_back(v[j] + 1);
    i = j + 1;
    fresh = true;
  }
}

}  // namespace detail

Detection DetectIdt(const GazeAngles& a, const Recording& rec, const IdtOptions& o) {
  REGARD_CHECK(o.Check().empty());
  Detection d;
  d.method = "idt";
  LabelBlinks(a, o.blinks, &d.labels);
  std::vector<char> usable(a.size()), barrier(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    barrier[i] = d.labels[i] == SampleClass::kBlink;
    usable[i] = a.valid(i) && !barrier[i];
  }
  std::vector<std::size_t> starts;
  detail::IdtCore(a, usable, barrier, o, &d.labels, &starts);
  d.events = BuildEvents(a, rec, d.labels, starts, detail::MaxStep(a, o.max_gap_ms));
  detail::AddWarnings(a, {detail::MaxStep(a, o.max_gap_ms), 0, 0, o.min_duration_ms, 3, "min_duration_ms"},
                      &d.warnings);
  return d;
}

std::string IvdtOptions::Check() const {
  if (!(saccade_threshold_deg_s > 0)) return "saccade_threshold_deg_s: must be > 0";
  if (!(min_pursuit_ms >= 0)) return "min_pursuit_ms: must be >= 0";
  if (std::string e = ivt.Check(); !e.empty()) return "ivt." + e;
  if (std::string e = idt.Check(); !e.empty()) return "idt." + e;
  return "";
}

Detection DetectIvdt(const GazeAngles& a, const Recording& rec, const IvdtOptions& o) {
  REGARD_CHECK(o.Check().empty());
  const std::size_t n = a.size();
  Detection d;
  d.method = "ivdt";
  LabelBlinks(a, o.ivt.blinks, &d.labels);
  const detail::Prepared p = detail::Prepare(a, d.labels, o.ivt);
  // 1. Saccades by velocity.
  std::vector<char> usable(n), barrier(n);
  for (std::size_t i = 0; i < n; ++i) {
    barrier[i] = d.labels[i] == SampleClass::kBlink;
    usable[i] = a.valid(i) && !barrier[i];
  }
  detail::ForEachVelocity(a, p, o.ivt.velocity_window_ms, o.saccade_threshold_deg_s,
                          [&](std::size_t i, bool fast) {
                            if (!fast) return;
                            d.labels[i] = SampleClass::kSaccade;
                            barrier[i] = 1;
                            usable[i] = 0;
                          });
  // 2. Fixations by dispersion between the saccades.
  std::vector<std::size_t> starts;
  detail::IdtCore(a, usable, barrier, o.idt, &d.labels, &starts);
  // 3. The rest of the intersaccadic samples is smooth pursuit, if it lasts long enough.
  const auto min_pursuit = static_cast<Duration>(o.min_pursuit_ms * 1e6);
  for (std::size_t i = 0; i < n;) {
    if (!usable[i] || d.labels[i] != SampleClass::kUnclassified) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < n && usable[j + 1] && d.labels[j + 1] == SampleClass::kUnclassified) ++j;
    if (a.time[j] - a.time[i] + a.sample_period >= min_pursuit)
      for (std::size_t k = i; k <= j; ++k) d.labels[k] = SampleClass::kPursuit;
    i = j + 1;
  }
  const Duration max_step = detail::MaxStep(a, std::max(o.ivt.max_gap_ms, o.idt.max_gap_ms));
  d.events = BuildEvents(a, rec, d.labels, starts, max_step);
  detail::AddWarnings(a,
                      {max_step, o.ivt.velocity_window_ms, o.ivt.noise_reduction ? o.ivt.median_samples : 0,
                       o.idt.min_duration_ms, 3, "idt.min_duration_ms"},
                      &d.warnings);
  return d;
}

}  // namespace regard::fixations
