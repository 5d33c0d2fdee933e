#include <algorithm>
#include <cmath>
#include <cstdio>

#include "internal.h"
#include "regard/fixations/detect.h"

namespace regard::fixations {

const char* ToString(SampleClass c) {
  switch (c) {
    case SampleClass::kUnclassified:
      return "unclassified";
    case SampleClass::kFixation:
      return "fixation";
    case SampleClass::kSaccade:
      return "saccade";
    case SampleClass::kPursuit:
      return "pursuit";
    case SampleClass::kBlink:
      return "blink";
    case SampleClass::kPso:
      return "pso";
  }
  return "?";
}

EventKind KindOf(SampleClass c) {
  switch (c) {
    case SampleClass::kSaccade:
      return EventKind::kSaccade;
    case SampleClass::kPursuit:
      return EventKind::kPursuit;
    case SampleClass::kBlink:
      return EventKind::kBlink;
    case SampleClass::kPso:
      return EventKind::kPso;
    default:
      return EventKind::kFixation;
  }
}

SampleClass ClassOf(EventKind k) {
  switch (k) {
    case EventKind::kFixation:
      return SampleClass::kFixation;
    case EventKind::kSaccade:
      return SampleClass::kSaccade;
    case EventKind::kPursuit:
      return SampleClass::kPursuit;
    case EventKind::kBlink:
      return SampleClass::kBlink;
    case EventKind::kPso:
      return SampleClass::kPso;
  }
  return SampleClass::kUnclassified;
}

std::string BlinkOptions::Check() const {
  if (!(loss_blink_min_ms >= 0 && loss_blink_max_ms >= loss_blink_min_ms))
    return "blinks.loss_blink_min_ms/max_ms: need 0 <= min <= max";
  if (!(margin_ms >= 0)) return "blinks.margin_ms: must be >= 0";
  return "";
}

void LabelBlinks(const GazeAngles& a, const BlinkOptions& o, std::vector<SampleClass>* labels) {
  const std::size_t n = a.size();
  labels->assign(n, SampleClass::kUnclassified);
  std::vector<std::pair<std::size_t, std::size_t>> blinks;
  for (std::size_t i = 0; i < n;) {
    if (a.valid(i)) {
      ++i;
      continue;
    }
    std::size_t j = i;
    bool vendor_blink = false;
    while (j < n && !a.valid(j)) vendor_blink = vendor_blink || a.status[j] == SampleStatus::kBlink, ++j;
    // The eye was unseen from the last valid sample before the run to the first one after it.
    const Duration unseen = (i > 0 && j < n) ? a.time[j] - a.time[i - 1] - a.sample_period
                                             : a.time[j - 1] - a.time[i] + a.sample_period;
    const double ms = ToMilliseconds(unseen);
    if (vendor_blink || (ms >= o.loss_blink_min_ms && ms <= o.loss_blink_max_ms))
      blinks.emplace_back(i, j - 1);
    i = j;
  }
  const auto margin = static_cast<Duration>(o.margin_ms * 1e6);
  for (auto [b, e] : blinks) {
    const Timestamp lo = a.time[b] - margin, hi = a.time[e] + margin;
    std::size_t s = b;
    while (s > 0 && a.time[s - 1] >= lo) --s;
    std::size_t t = e;
    while (t + 1 < n && a.time[t + 1] <= hi) ++t;
    for (std::size_t k = s; k <= t; ++k) (*labels)[k] = SampleClass::kBlink;
  }
}

namespace {

ViewingEvent MakeEvent(const GazeAngles& a, const Recording& rec, const std::vector<PoseSample>& poses,
                       SampleClass c, std::size_t first, std::size_t last) {
  ViewingEvent e;
  e.type = KindOf(c);
  e.frame = a.frame;
  e.first_sample = static_cast<std::int64_t>(first);
  e.last_sample = static_cast<std::int64_t>(last);
  e.start = a.time[first];
  e.duration = a.time[last] - a.time[first] + a.sample_period;
  if (c != SampleClass::kBlink) {
    Vec3d sum(0.0);
    for (std::size_t i = first; i <= last; ++i)
      if (a.valid(i)) sum += Vec3d(a.direction[i]);
    if (glm::length(sum) > 0) {
      e.direction = glm::normalize(sum);
      // The member farthest from the mean has the smallest dot product (in double, exact enough to
      // choose it even for hundredths of a degree); one atan2 then gives its angle.
      double min_dot = 2;
      std::size_t far = first;
      for (std::size_t i = first; i <= last; ++i) {
        if (!a.valid(i)) continue;
        const double dot = glm::dot(Vec3d(a.direction[i]), e.direction);
        if (dot < min_dot) min_dot = dot, far = i;
      }
      e.dispersion_deg = RadToDeg(AngleBetween(Vec3d(a.direction[far]), e.direction));
    }
    const GazeSamples& s = rec.samples;
    for (int k = 0; k < 2; ++k) {
      const Eye eye = k == 0 ? Eye::kLeft : Eye::kRight;
      if (!s.has(eye)) continue;
      const EyeColumns& col = s.eye(eye);
      Vec3d o(0.0), d(0.0);
      int no = 0, nd = 0;
      for (std::size_t i = first; i <= last; ++i) {
        if (col.status[i] != SampleStatus::kValid) continue;
        if (!col.origin.empty() && IsFinite(col.origin[i])) o += Vec3d(col.origin[i]), ++no;
        if (!col.direction.empty() && IsFinite(col.direction[i])) d += Vec3d(col.direction[i]), ++nd;
      }
      if (no > 0) e.eye_origin[static_cast<std::size_t>(k)] = o / static_cast<double>(no);
      if (nd > 0) e.eye_direction[static_cast<std::size_t>(k)] = glm::normalize(d);
    }
  }
  e.world_from_head = HeadPoseAt(poses, e.start + (a.time[last] - a.time[first]) / 2);
  return e;
}

}  // namespace

std::vector<ViewingEvent> BuildEvents(const GazeAngles& a, const Recording& rec,
                                      const std::vector<SampleClass>& labels,
                                      const std::vector<std::size_t>& starts, Duration max_step) {
  const std::vector<PoseSample> poses = SortedHeadPoses(rec);
  std::vector<ViewingEvent> events;
  const std::size_t n = labels.size();
  auto next_start = starts.begin();
  for (std::size_t i = 0; i < n;) {
    const SampleClass c = labels[i];
    while (next_start != starts.end() && *next_start <= i) ++next_start;
    const std::size_t limit = next_start == starts.end() ? n : *next_start;  // the next forced start
    std::size_t j = i;
    auto continues = [&](std::size_t k) {  // may sample k join the event that sample k - 1 is in?
      const Duration step = a.time[k] - a.time[k - 1];
      return labels[k] == c && step >= 0 && (max_step == 0 || step <= max_step);
    };
    while (j + 1 < n && j + 1 < limit && continues(j + 1)) ++j;
    if (c != SampleClass::kUnclassified) events.push_back(MakeEvent(a, rec, poses, c, i, j));
    i = j + 1;
  }
  return events;
}

namespace detail {

namespace {
std::string Fixed(double v, int digits) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}
}  // namespace

void AddWarnings(const GazeAngles& a, const RateLimits& l, std::vector<std::string>* warnings) {
  const std::size_t n = a.size();
  if (n == 0) return;
  std::size_t lost = 0, back = 0, pauses = 0;
  for (std::size_t i = 0; i < n; ++i) {
    lost += !a.valid(i) && a.status[i] != SampleStatus::kBlink;
    if (i == 0) continue;
    const Duration step = a.time[i] - a.time[i - 1];
    back += step < 0;
    pauses += l.max_step > 0 && step > l.max_step;
  }
  const double share = static_cast<double>(lost) / static_cast<double>(n);
  if (share > 0.2)
    warnings->push_back(Fixed(100 * share, 0) +
                        " % of the samples carry no valid gaze: events end at gaps longer than the gap "
                        "fill-in allows, so fixations come out shorter and more numerous");
  if (back > 0)
    warnings->push_back(std::to_string(back) +
                        " time step(s) back between consecutive samples (a clock reset or samples out of "
                        "order): no event spans one");
  if (pauses > 0)
    warnings->push_back(std::to_string(pauses) + " pause(s) of more than " +
                        Fixed(ToMilliseconds(l.max_step), 0) +
                        " ms between samples (a recording paused, or a clock jump): no event spans one");
  const double period_ms = ToMilliseconds(a.sample_period);
  if (!(period_ms > 0)) return;
  const std::string rate =
      Fixed(1000.0 / period_ms, 0) + " Hz (" + Fixed(period_ms, 1) + " ms between samples)";
  if (l.velocity_window_ms > 0 && period_ms > l.velocity_window_ms)
    warnings->push_back("at " + rate + " the " + Fixed(l.velocity_window_ms, 0) +
                        " ms velocity window holds no neighbour: velocities are taken between adjacent "
                        "samples, and a saccade shorter than one step can fall between two of them");
  if (l.median_samples > 1 && l.median_samples * period_ms > 40.0)
    warnings->push_back("at " + rate + " the moving median over " + std::to_string(l.median_samples) +
                        " samples spans " + Fixed(l.median_samples * period_ms, 0) +
                        " ms, as long as a short saccade: it can smooth such saccades away");
  if (l.min_event_ms > 0 && l.min_event_ms < l.min_event_samples * period_ms)
    warnings->push_back(std::string(l.min_event_key) + " " + Fixed(l.min_event_ms, 0) +
                        " ms is shorter than " + std::to_string(l.min_event_samples) + " samples at " + rate +
                        ": the shortest events are set by the sampling rate, not by the option");
}

}  // namespace detail

Detection Dwell(const GazeAngles& a, const Recording& rec) {
  Detection d;
  d.method = "dwell";
  d.labels.assign(a.size(), SampleClass::kUnclassified);
  const std::vector<PoseSample> poses = SortedHeadPoses(rec);
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a.valid(i)) continue;
    d.labels[i] = SampleClass::kFixation;
    d.events.push_back(MakeEvent(a, rec, poses, SampleClass::kFixation, i, i));
  }
  detail::AddWarnings(a, {}, &d.warnings);
  return d;
}

}  // namespace regard::fixations
