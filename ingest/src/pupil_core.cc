// Pupil Core / Pupil Player "Raw Data Exporter" gaze_positions.csv (+ fixations.csv, blinks.csv).
//
// Frames and units: Pupil's 3D values are in the scene camera's frame (x right, y down, z forward,
// millimetres). Converted once here to the head frame (x right, y up, -z forward, metres), whose
// origin is the scene camera: (x, y, z)_pupil mm -> (x, -y, -z) / 1000 m.
// Eyes: Pupil's eye 0 is the right eye, eye 1 the left. Binocular rows carry eye 0 in the *0
// columns and eye 1 in the *1 columns. A monocular row's one eye is named by the "-<id>" suffix in
// base_data; newer Pupil Player versions write it in that eye's columns, older ones always in the
// *0 columns (both seen in real exports), so the reader takes whichever is filled.
// The combined signal is the ray from the scene camera through gaze_point_3d, with norm_pos as its
// 2D position (flipped to a top-left origin); gaze_point_3d is also the vendor point of regard.
#include <cmath>

#include "frames.h"
#include "readers.h"

namespace regard::ingest::detail {
namespace {

Vec3f PupilToHead(double x, double y, double z) { return FromRightDownForward(x, y, z, 1e-3); }
Vec3f PupilDirToHead(double x, double y, double z) { return FromRightDownForward(x, y, z, 1.0); }

// Sets an eye from its centre and normal columns; a missing or zero normal is data loss.
void SetEye(EyeSample* e, const Vec3f& centre, const Vec3f& normal, bool confident) {
  e->origin = centre;
  if (!SetDirection(e, normal))
    e->status = SampleStatus::kLoss;
  else
    e->status = confident ? SampleStatus::kValid : SampleStatus::kLowConfidence;
}

Status ReadPupilFixations(const std::filesystem::path& path, const IngestOptions& options, Recording* out) {
  REGARD_ASSIGN_OR_RETURN(LineReader in, LineReader::Open(path));
  Columns c;
  int id = -1, start = -1, dur = -1, nx = -1, ny = -1, disp = -1, px = -1, py = -1, pz = -1;
  const std::string what = "Pupil Player fixations.csv";
  auto header = [&](const Columns& h) {
    id = h.Find("id"), start = h.Find("start_timestamp"), dur = h.Find("duration");
    nx = h.Find("norm_pos_x"), ny = h.Find("norm_pos_y"), disp = h.Find("dispersion");
    px = h.Find("gaze_point_3d_x"), py = h.Find("gaze_point_3d_y"), pz = h.Find("gaze_point_3d_z");
    return RequireColumns(h, in.name(), {"start_timestamp", "duration"}, what);
  };
  return ForEachRow(in, ',', options, what, &c, &out->info, header,
                    [&](const std::vector<std::string_view>& f, std::int64_t) -> std::string {
                      Row r(f, c);
                      VendorEvent e;
                      e.kind = EventKind::kFixation;
                      e.vendor_id = static_cast<std::int64_t>(r.Number(id));
                      e.start = r.RequiredTime(start, 1e9);
                      e.duration_ms = r.Required(dur);
                      e.end = e.start + FromMilliseconds(e.duration_ms);
                      e.position = Vec2d(r.Number(nx), 1.0 - r.Number(ny));
                      e.dispersion_deg = r.Number(disp);
                      e.point_of_regard = Vec3d(PupilToHead(r.Number(px), r.Number(py), r.Number(pz)));
                      if (!r.ok()) return r.error();
                      out->events.push_back(e);
                      return "";
                    });
}

Status ReadPupilBlinks(const std::filesystem::path& path, const IngestOptions& options, Recording* out) {
  REGARD_ASSIGN_OR_RETURN(LineReader in, LineReader::Open(path));
  Columns c;
  int id = -1, start = -1, end = -1, dur = -1;
  const std::string what = "Pupil Player blinks.csv";
  auto header = [&](const Columns& h) {
    id = h.Find("id"), start = h.Find("start_timestamp"), end = h.Find("end_timestamp");
    dur = h.Find("duration");
    return RequireColumns(h, in.name(), {"start_timestamp", "end_timestamp"}, what);
  };
  return ForEachRow(in, ',', options, what, &c, &out->info, header,
                    [&](const std::vector<std::string_view>& f, std::int64_t) -> std::string {
                      Row r(f, c);
                      VendorEvent e;
                      e.kind = EventKind::kBlink;
                      e.vendor_id = static_cast<std::int64_t>(r.Number(id));
                      e.start = r.RequiredTime(start, 1e9);
                      e.end = r.RequiredTime(end, 1e9);
                      e.duration_ms = r.Number(dur) * 1e3;  // Pupil writes blink durations in seconds
                      if (!r.ok()) return r.error();
                      out->events.push_back(e);
                      return "";
                    });
}

}  // namespace

Status ReadPupilCore(LineReader& in, ReadContext& ctx, Recording* out) {
  RecordingInfo& info = out->info;
  info.device = "Pupil Core (Pupil Player export)";
  info.clock = "Pupil time (seconds, monotonic clock of the recording computer)";
  info.plane = PlaneKind::kSceneImageNormalized;
  info.head_frame = "origin at the scene camera";
  info.conversions = {
      "3D values: Pupil scene-camera frame (x right, y down, z forward, mm) -> head frame (x, -y, -z) in m",
      "eye 0 -> right eye, eye 1 -> left eye; monocular rows by the base_data eye id",
      "norm_pos (origin bottom-left) -> plane (origin top-left): (x, 1 - y)",
      "confidence < " + std::to_string(ctx.options.min_confidence) + " -> low confidence"};

  Columns c;
  int t = -1, conf = -1, nx = -1, ny = -1, base = -1, gp[3], ec0[3], gn0[3], ec1[3], gn1[3];
  bool has3d = false;
  const double min_conf = ctx.options.min_confidence;
  const std::string what = "Pupil Player gaze_positions.csv";
  auto header = [&](const Columns& h) {
    t = h.Find("gaze_timestamp"), conf = h.Find("confidence"), base = h.Find("base_data");
    nx = h.Find("norm_pos_x"), ny = h.Find("norm_pos_y");
    const char* axes[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      gp[k] = h.Find(std::string("gaze_point_3d_") + axes[k]);
      ec0[k] = h.Find(std::string("eye_center0_3d_") + axes[k]);
      gn0[k] = h.Find(std::string("gaze_normal0_") + axes[k]);
      ec1[k] = h.Find(std::string("eye_center1_3d_") + axes[k]);
      gn1[k] = h.Find(std::string("gaze_normal1_") + axes[k]);
    }
    has3d = gn0[0] >= 0 && gn0[1] >= 0 && gn0[2] >= 0 && ec0[0] >= 0 && ec0[1] >= 0 && ec0[2] >= 0;
    if (has3d) {
      out->samples.Configure(Eye::kLeft, field::kRay);
      out->samples.Configure(Eye::kRight, field::kRay);
    }
    out->samples.Configure(Eye::kCombined, has3d ? field::kRay | field::kPlane : field::kPlane);
    out->samples.ConfigureExtras(/*point_of_regard=*/has3d, /*confidence=*/true);
    ReserveSamples(in, has3d ? 300 : 80, out);
    return RequireColumns(h, in.name(), {"gaze_timestamp", "confidence", "base_data"}, what);
  };
  Status st = ForEachRow(
      in, ',', ctx.options, what, &c, &info, header,
      [&](const std::vector<std::string_view>& f, std::int64_t) -> std::string {
        Row r(f, c);
        GazeSample s;
        s.time = r.RequiredTime(t, 1e9);
        s.confidence = static_cast<float>(r.Required(conf));
        const bool confident = s.confidence >= min_conf;
        // Which eyes: the "-0" / "-1" suffixes of the pupil datums in base_data.
        std::string_view b = r.Text(base);
        bool eye_id[2] = {false, false};
        for (std::size_t p = b.find('-'); p != std::string_view::npos; p = b.find('-', p + 1)) {
          if (p + 1 < b.size() && (b[p + 1] == '0' || b[p + 1] == '1') &&
              (p + 2 == b.size() || b[p + 2] == ' '))
            eye_id[b[p + 1] - '0'] = true;
        }
        if (!eye_id[0] && !eye_id[1])
          return "column 'base_data': expected '<timestamp>-<eye id>' entries, got " + Quoted(b);
        EyeSample& combined = s.eye(Eye::kCombined);
        combined.plane = Vec2f(static_cast<float>(r.Number(nx)), static_cast<float>(1.0 - r.Number(ny)));
        combined.status = confident ? SampleStatus::kValid : SampleStatus::kLowConfidence;
        if (has3d) {
          Vec3f por = PupilToHead(r.Number(gp[0]), r.Number(gp[1]), r.Number(gp[2]));
          s.point_of_regard = por;
          combined.origin = Vec3f(0.0f);
          float len = glm::length(por);
          if (std::isfinite(len) && len > 0) combined.direction = por / len;
          auto eye_of = [](int id) { return id == 0 ? Eye::kRight : Eye::kLeft; };
          auto set_from = [&](int id, const int* ec, const int* gn) {
            SetEye(&s.eye(eye_of(id)), PupilToHead(r.Number(ec[0]), r.Number(ec[1]), r.Number(ec[2])),
                   PupilDirToHead(r.Number(gn[0]), r.Number(gn[1]), r.Number(gn[2])), confident);
          };
          if (eye_id[0] && eye_id[1]) {
            set_from(0, ec0, gn0);
            set_from(1, ec1, gn1);
          } else {
            // Monocular: newer Pupil Player versions fill the columns of that eye, older ones
            // always the *0 columns.
            const int id = eye_id[0] ? 0 : 1;
            const bool own_columns = id == 1 && !Trim(r.Text(gn1[0])).empty();
            set_from(id, own_columns ? ec1 : ec0, own_columns ? gn1 : gn0);
          }
        }
        if (!r.ok()) return r.error();
        out->samples.Append(s);
        return "";
      });
  REGARD_RETURN_IF_ERROR(st);
  if (!has3d) info.warnings.push_back("no 3D gaze columns (2D gaze mapping): eye rays are unavailable");

  if (ctx.options.read_companions && !ctx.path.empty()) {
    const auto dir = ctx.path.parent_path();
    for (const char* name : {"fixations.csv", "blinks.csv"}) {
      const auto p = dir / name;
      if (!std::filesystem::exists(p)) continue;
      REGARD_RETURN_IF_ERROR(std::string(name) == "fixations.csv" ? ReadPupilFixations(p, ctx.options, out)
                                                                  : ReadPupilBlinks(p, ctx.options, out));
      info.conversions.push_back(std::string("vendor events from ") + name);
    }
  }
  return OkStatus();
}

}  // namespace regard::ingest::detail
