#include "regard/ingest/quality.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

namespace regard::ingest {
namespace {

double Median(std::vector<double>& v) {
  if (v.empty()) return kNaN;
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

// Precision of one signal over stable windows.
void MeasurePrecision(const GazeSamples& samples, Eye eye, Duration max_step, const QualityOptions& o,
                      EyeQuality* q) {
  const EyeColumns& c = samples.eye(eye);
  if (!c.has(field::kDirection)) return;
  const std::vector<Timestamp>& t = samples.time();
  const auto window = static_cast<Duration>(o.window_ms * 1e6);
  std::vector<double> rms_values, std_values;
  std::vector<Vec3d> dirs;
  auto close_window = [&] {
    if (static_cast<int>(dirs.size()) >= o.min_window_samples) {
      Vec3d mean(0.0);
      for (const Vec3d& d : dirs) mean += d;
      double max_dev = 0, sum_sq = 0, s2s_sq = 0;
      for (std::size_t i = 0; i < dirs.size(); ++i) {
        const double dev = RadToDeg(AngleBetween(dirs[i], mean));
        max_dev = std::max(max_dev, dev);
        sum_sq += dev * dev;
        if (i > 0) {
          const double s = RadToDeg(AngleBetween(dirs[i], dirs[i - 1]));
          s2s_sq += s * s;
        }
      }
      if (max_dev <= o.max_window_dispersion_deg) {
        std_values.push_back(std::sqrt(sum_sq / static_cast<double>(dirs.size())));
        rms_values.push_back(std::sqrt(s2s_sq / static_cast<double>(dirs.size() - 1)));
      }
    }
    dirs.clear();
  };
  Timestamp window_start = 0, last = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const bool usable = c.status[i] == SampleStatus::kValid && IsFinite(c.direction[i]);
    if (!usable || (!dirs.empty() && (t[i] - last > max_step || t[i] < last))) {
      // A window may only hold consecutive usable samples: discard the partial one.
      dirs.clear();
      if (!usable) continue;
    }
    if (dirs.empty()) window_start = t[i];
    dirs.emplace_back(c.direction[i]);
    last = t[i];
    if (t[i] - window_start >= window) close_window();
  }
  q->precision_windows = static_cast<std::int64_t>(rms_values.size());
  q->precision_rms_s2s_deg = Median(rms_values);
  q->precision_std_deg = Median(std_values);
}

}  // namespace

QualityReport MeasureQuality(const Recording& rec, const QualityOptions& o) {
  QualityReport r;
  r.samples = static_cast<std::int64_t>(rec.samples.size());
  std::vector<Timestamp> pauses;
  for (const Marker& m : rec.markers)
    if (m.kind == "block_start") pauses.push_back(m.time);
  const GazeSamples& samples = rec.samples;
  const std::vector<Timestamp>& t = samples.time();
  r.timestamps = MeasureTimestamps(t, pauses, o.timestamps);
  if (!t.empty()) {
    auto [lo, hi] = std::minmax_element(t.begin(), t.end());
    r.duration_s = ToSeconds(*hi - *lo);
  }
  // A window breaks at a step that is loss rather than sampling jitter: longer than 3 median steps
  // and longer than 1.5 × the 95th percentile step (irregular streams such as Pupil Core's).
  const auto max_step = static_cast<Duration>(
      std::max(3.0 * static_cast<double>(r.timestamps.median_step), 1.5e6 * r.timestamps.step_p95_ms));
  for (int e = 0; e < kNumEyes; ++e) {
    const Eye eye = static_cast<Eye>(e);
    const EyeColumns& c = samples.eye(eye);
    EyeQuality& q = r.eyes[static_cast<std::size_t>(e)];
    // A signal counts when it carries gaze (a direction or a 2D position), not openness alone.
    q.present = c.present && (c.has(field::kDirection) || c.has(field::kPlane));
    if (!q.present || r.samples == 0) continue;
    for (SampleStatus s : c.status) ++q.by_status[static_cast<std::size_t>(s)];
    q.valid = q.by_status[static_cast<std::size_t>(SampleStatus::kValid)];
    q.loss_share = 1.0 - static_cast<double>(q.valid) / static_cast<double>(r.samples);
    MeasurePrecision(samples, eye, max_step, o, &q);
  }
  if (r.eyes[0].present && r.eyes[1].present && r.samples > 0) {
    std::int64_t neither = 0;
    for (std::size_t i = 0; i < t.size(); ++i)
      neither += !samples.eye(Eye::kLeft).valid(i) && !samples.eye(Eye::kRight).valid(i);
    r.binocular_loss_share = static_cast<double>(neither) / static_cast<double>(r.samples);
  }
  r.head_poses = static_cast<std::int64_t>(rec.head_poses.size());
  r.imu_samples = static_cast<std::int64_t>(rec.imu.size());
  r.markers = static_cast<std::int64_t>(rec.markers.size());
  for (const VendorEvent& ev : rec.events) ++r.vendor_events[static_cast<std::size_t>(ev.kind)];
  return r;
}

namespace {
using nlohmann::json;
json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
}  // namespace

std::string QualityJson(const Recording& rec, const QualityReport& q, int indent) {
  const RecordingInfo& i = rec.info;
  json eyes = json::object();
  for (int e = 0; e < kNumEyes; ++e) {
    const EyeQuality& eq = q.eyes[static_cast<std::size_t>(e)];
    if (!eq.present) continue;
    json status = json::object();
    for (int s = 0; s < 9; ++s)
      if (eq.by_status[static_cast<std::size_t>(s)] > 0)
        status[ToString(static_cast<SampleStatus>(s))] = eq.by_status[static_cast<std::size_t>(s)];
    eyes[ToString(static_cast<Eye>(e))] = {{"valid", eq.valid},
                                           {"loss_share", eq.loss_share},
                                           {"status", status},
                                           {"precision_rms_s2s_deg", Number(eq.precision_rms_s2s_deg)},
                                           {"precision_std_deg", Number(eq.precision_std_deg)},
                                           {"precision_windows", eq.precision_windows}};
  }
  const TimestampReport& t = q.timestamps;
  const json out = {
      {"file", i.source_file},
      {"format", i.format},
      {"device", i.device},
      {"clock", i.clock},
      {"head_frame", i.head_frame},
      {"plane", ToString(i.plane)},
      {"pupil_unit", i.pupil_unit},
      {"samples", q.samples},
      {"duration_s", q.duration_s},
      {"declared_rate_hz", Number(i.declared_rate_hz)},
      {"measured_rate_hz", t.measured_rate_hz},
      {"step_ms",
       {{"median", ToMilliseconds(t.median_step)},
        {"iqr", t.step_iqr_ms},
        {"p05", t.step_p05_ms},
        {"p95", t.step_p95_ms}}},
      {"timestamps",
       {{"non_monotonic", t.non_monotonic},
        {"duplicates", t.duplicates},
        {"clock_jumps", t.clock_jumps},
        {"gaps", t.gaps},
        {"longest_step_ms", ToMilliseconds(t.longest_step)}}},
      {"eyes", eyes},
      {"binocular_loss_share", Number(q.binocular_loss_share)},
      {"head_poses", q.head_poses},
      {"imu_samples", q.imu_samples},
      {"markers", q.markers},
      {"vendor_events",
       {{"fixations", q.vendor_events[0]}, {"saccades", q.vendor_events[1]}, {"blinks", q.vendor_events[2]}}},
      {"labels",
       [&] {
         json l = json::array();
         for (const SampleLabels& s : rec.labels)
           l.push_back({{"name", s.name}, {"values", s.dictionary.size() - 1}});
         return l;
       }()},
      {"conversions", i.conversions},
      {"warnings", i.warnings}};
  return out.dump(indent);
}

}  // namespace regard::ingest
