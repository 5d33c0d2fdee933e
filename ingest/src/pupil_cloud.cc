// Pupil Invisible / Neon, Pupil Cloud export: gaze.csv (+ blinks.csv, imu.csv beside it).
//
// These glasses give one combined gaze signal, no per-eye rays: it goes to Eye::kCombined, with
// the scene-camera pixel position as its 2D plane position and its direction from azimuth and
// elevation (degrees; azimuth positive to the wearer's right, elevation positive up):
//   d = (sin az cos el, sin el, -cos az cos el) in the head frame, origin at the scene camera.
// Timestamps are UTC nanoseconds, kept exactly (parsed as integers). worn == 0 -> kNotWorn; a
// non-empty blink id -> kBlink. Fixation ids become vendor fixation events spanning their samples.
#include <cmath>

#include "readers.h"

namespace regard::ingest::detail {
namespace {

Status ReadCloudBlinks(const std::filesystem::path& path, const IngestOptions& options, Recording* out) {
  REGARD_ASSIGN_OR_RETURN(LineReader in, LineReader::Open(path));
  Columns c;
  int id = -1, start = -1, end = -1, dur = -1;
  const std::string what = "Pupil Cloud blinks.csv";
  auto header = [&](const Columns& h) {
    id = h.Find("blink id"), start = h.Find("start timestamp [ns]"), end = h.Find("end timestamp [ns]");
    dur = h.Find("duration [ms]");
    return RequireColumns(h, in.name(), {"start timestamp [ns]", "end timestamp [ns]"}, what);
  };
  return ForEachRow(in, ',', options, what, &c, &out->info, header,
                    [&](const std::vector<std::string_view>& f, std::int64_t) -> std::string {
                      Row r(f, c);
                      VendorEvent e;
                      e.kind = EventKind::kBlink;
                      if (!ParseInt64(r.Text(start), &e.start) || !ParseInt64(r.Text(end), &e.end))
                        return "columns 'start timestamp [ns]', 'end timestamp [ns]': expected integers";
                      e.vendor_id = static_cast<std::int64_t>(r.Number(id));
                      e.duration_ms = r.Number(dur);
                      if (!r.ok()) return r.error();
                      out->events.push_back(e);
                      return "";
                    });
}

Status ReadCloudImu(const std::filesystem::path& path, const IngestOptions& options, Recording* out) {
  REGARD_ASSIGN_OR_RETURN(LineReader in, LineReader::Open(path));
  Columns c;
  int t = -1, g[3], a[3], q[4];
  const std::string what = "Pupil Cloud imu.csv";
  auto header = [&](const Columns& h) {
    t = h.Find("timestamp [ns]");
    const char* ax[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      g[k] = h.Find(std::string("gyro ") + ax[k] + " [deg/s]");
      a[k] = h.Find(std::string("acceleration ") + ax[k] + " [g]");
    }
    const char* qn[4] = {"quaternion w", "quaternion x", "quaternion y", "quaternion z"};
    for (int k = 0; k < 4; ++k) q[k] = h.Find(qn[k]);
    return RequireColumns(h, in.name(), {"timestamp [ns]"}, what);
  };
  constexpr double kG = 9.80665;
  return ForEachRow(
      in, ',', options, what, &c, &out->info, header,
      [&](const std::vector<std::string_view>& f, std::int64_t) -> std::string {
        Row r(f, c);
        ImuSample s;
        if (!ParseInt64(r.Text(t), &s.time)) return "column 'timestamp [ns]': expected an integer";
        s.gyro = Vec3f(Vec3d(r.Number(g[0]), r.Number(g[1]), r.Number(g[2])) * DegToRad(1.0));
        s.accel = Vec3f(Vec3d(r.Number(a[0]), r.Number(a[1]), r.Number(a[2])) * kG);
        Quatd qq(r.Number(q[0]), r.Number(q[1]), r.Number(q[2]), r.Number(q[3]));
        if (std::isfinite(qq.w) && std::isfinite(qq.x) && std::isfinite(qq.y) && std::isfinite(qq.z))
          s.orientation = glm::normalize(qq);
        if (!r.ok()) return r.error();
        out->imu.push_back(s);
        return "";
      });
}

}  // namespace

Status ReadPupilCloud(LineReader& in, ReadContext& ctx, Recording* out) {
  RecordingInfo& info = out->info;
  info.device = "Pupil Invisible / Neon (Pupil Cloud export)";
  info.clock = "UTC, nanoseconds since the Unix epoch";
  info.plane = PlaneKind::kSceneImagePixels;
  info.head_frame = "origin at the scene camera";
  out->samples.Configure(Eye::kCombined, field::kRay | field::kPlane);
  ReserveSamples(in, 120, out);
  info.conversions = {"combined gaze direction from azimuth/elevation (deg) -> head frame unit vector",
                      "worn == 0 -> not worn; blink id -> blink; fixation ids -> vendor fixation events"};
  Columns c;
  int t = -1, gx = -1, gy = -1, worn = -1, fix = -1, blink = -1, az = -1, el = -1;
  const std::string what = "Pupil Cloud gaze.csv";
  auto header = [&](const Columns& h) {
    t = h.Find("timestamp [ns]"), gx = h.Find("gaze x [px]"), gy = h.Find("gaze y [px]");
    worn = h.Find("worn"), fix = h.Find("fixation id"), blink = h.Find("blink id");
    az = h.Find("azimuth [deg]"), el = h.Find("elevation [deg]");
    return RequireColumns(h, in.name(), {"timestamp [ns]", "gaze x [px]", "gaze y [px]"}, what);
  };
  // Open fixation: id, first and last sample time.
  std::int64_t fix_id = -1;
  Timestamp fix_start = 0, fix_last = 0;
  auto close_fixation = [&] {
    if (fix_id < 0) return;
    VendorEvent e;
    e.kind = EventKind::kFixation;
    e.vendor_id = fix_id;
    e.start = fix_start;
    e.end = fix_last;
    out->events.push_back(e);
    fix_id = -1;
  };
  Status st = ForEachRow(in, ',', ctx.options, what, &c, &info, header,
                         [&](const std::vector<std::string_view>& f, std::int64_t) -> std::string {
                           Row r(f, c);
                           GazeSample s;
                           if (!ParseInt64(r.Text(t), &s.time))
                             return "column 'timestamp [ns]': expected an integer, got " + Quoted(r.Text(t));
                           EyeSample& e = s.eye(Eye::kCombined);
                           e.plane =
                               Vec2f(static_cast<float>(r.Number(gx)), static_cast<float>(r.Number(gy)));
                           const double a = r.Number(az), b = r.Number(el);
                           if (std::isfinite(a) && std::isfinite(b)) {
                             e.direction = AzimuthElevationToDirection(a, b);
                             e.origin = Vec3f(0.0f);
                           }
                           const double w = r.Number(worn);
                           const bool has_blink = !Trim(r.Text(blink)).empty();
                           if (!IsFinite(e.plane))
                             e.status = SampleStatus::kLoss;
                           else if (w == 0.0)
                             e.status = SampleStatus::kNotWorn;
                           else if (has_blink)
                             e.status = SampleStatus::kBlink;
                           else
                             e.status = SampleStatus::kValid;
                           const double fid = r.Number(fix);
                           if (!r.ok()) return r.error();
                           if (std::isfinite(fid)) {
                             auto id = static_cast<std::int64_t>(fid);
                             if (id != fix_id) {
                               close_fixation();
                               fix_id = id;
                               fix_start = s.time;
                             }
                             fix_last = s.time;
                           } else {
                             close_fixation();
                           }
                           out->samples.Append(s);
                           return "";
                         });
  REGARD_RETURN_IF_ERROR(st);
  close_fixation();

  if (ctx.options.read_companions && !ctx.path.empty()) {
    const auto dir = ctx.path.parent_path();
    if (std::filesystem::exists(dir / "blinks.csv")) {
      REGARD_RETURN_IF_ERROR(ReadCloudBlinks(dir / "blinks.csv", ctx.options, out));
      info.conversions.push_back("vendor blink events from blinks.csv");
    }
    if (std::filesystem::exists(dir / "imu.csv")) {
      REGARD_RETURN_IF_ERROR(ReadCloudImu(dir / "imu.csv", ctx.options, out));
      info.imu_frame =
          "Pupil IMU axes as exported (not converted); gyro deg/s -> rad/s, acceleration g -> m/s²";
    }
  }
  return OkStatus();
}

}  // namespace regard::ingest::detail
