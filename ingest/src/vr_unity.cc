// VR headsets logged from Unity: HTC Vive Pro Eye (SRanipal, semicolon-separated) and
// Pico Neo 3 Pro Eye (tab-separated).
//
// SRanipal: per-eye gaze origin (mm) and direction in SRanipal's headset frame (x to the wearer's
// left, y up, z forward) -> head frame (-x, y, -z), metres; eye_valid_* is SRanipal's
// SingleEyeDataValidity bitmask (bit 0 origin, 1 direction, 2 pupil diameter, 3 openness,
// 4 pupil position): gaze needs bits 0 and 1. `time(100ns)` are .NET DateTime ticks, converted
// exactly to Unix-epoch nanoseconds. helmet_pos (m) / helmet_rot (Euler degrees) are the head pose
// in Unity's left-handed world, converted to glTF's right-handed world (frames.h).
// Pico: only the combined gaze ray is logged ("Combine Eye Gaze Point/Vector", taken to be in the
// Unity head frame, metres) with per-eye openness, blink flags and pose status (0 = invalid);
// `NameOfLookedObject` (the application's own gaze ray cast) is kept as a per-sample label.
#include <cmath>

#include "frames.h"
#include "readers.h"

namespace regard::ingest::detail {
namespace {

constexpr std::int64_t kDotNetTicksAtUnixEpoch = 621355968000000000;

// Finds "<prefix>x<suffix>", "<prefix>y<suffix>", "<prefix>z<suffix>".
void FindXyz(const Columns& c, const std::string& prefix, const std::string& suffix, int out[3]) {
  const char* ax[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) out[k] = c.Find(prefix + ax[k] + suffix);
}

}  // namespace

Status ReadSranipal(LineReader& in, ReadContext& ctx, Recording* out) {
  RecordingInfo& info = out->info;
  info.device = "HTC Vive Pro Eye (SRanipal log)";
  info.clock = "UTC, nanoseconds since the Unix epoch (from .NET DateTime ticks)";
  info.head_frame = "origin at the headset's eye-tracking reference (SRanipal)";
  info.pupil_unit = "mm";
  out->samples.Configure(Eye::kLeft, field::kRay | field::kPupil | field::kOpenness);
  out->samples.Configure(Eye::kRight, field::kRay | field::kPupil | field::kOpenness);
  ReserveSamples(in, 300, out);
  info.conversions = {"SRanipal frame (x left, y up, z forward, mm) -> head frame (-x, y, -z) in m",
                      "eye_valid bitmask: gaze valid when origin and direction bits are set",
                      "openness < " + std::to_string(ctx.options.closed_openness) + " -> closed",
                      "helmet pose: Unity world (left-handed, Euler z-x-y degrees) -> glTF world"};
  Columns c;
  int t = -1, valid[2], open[2], pupil[2], origin[2][3], dir[2][3], hp[3], hr[3];
  const char* side[2] = {"L", "R"};
  const std::string what = "SRanipal CSV (HTC Vive Pro Eye)";
  auto header = [&](const Columns& h) {
    t = h.Find("time(100ns)");
    for (int e = 0; e < 2; ++e) {
      const std::string s = side[e];
      valid[e] = h.Find("eye_valid_" + s);
      open[e] = h.Find("openness_" + s);
      pupil[e] = h.Find("pupil_diameter_" + s + "(mm)");
      FindXyz(h, "gaze_origin_" + s + ".", "(mm)", origin[e]);
      FindXyz(h, "gaze_direct_" + s + ".", "", dir[e]);
    }
    FindXyz(h, "helmet_pos_", "", hp);
    FindXyz(h, "helmet_rot_", "", hr);
    return RequireColumns(h, in.name(),
                          {"time(100ns)", "eye_valid_L", "eye_valid_R", "gaze_origin_L.x(mm)",
                           "gaze_direct_L.x", "gaze_origin_R.x(mm)", "gaze_direct_R.x"},
                          what);
  };
  Status st = ForEachRow(
      in, ';', ctx.options, what, &c, &info, header,
      [&](const std::vector<std::string_view>& f, std::int64_t) -> std::string {
        Row r(f, c);
        GazeSample s;
        std::int64_t ticks;
        if (!ParseInt64(r.Text(t), &ticks))
          return "column 'time(100ns)': expected integer ticks, got " + Quoted(r.Text(t));
        s.time = (ticks - kDotNetTicksAtUnixEpoch) * 100;
        for (int e = 0; e < 2; ++e) {
          EyeSample& eye = s.eye(e == 0 ? Eye::kLeft : Eye::kRight);
          const auto mask = static_cast<std::int64_t>(r.Required(valid[e]));
          eye.openness = static_cast<float>(r.Number(open[e]));
          if (mask & 4) eye.pupil = static_cast<float>(r.Number(pupil[e]));
          eye.origin =
              FromLeftUpForward(r.Number(origin[e][0]), r.Number(origin[e][1]), r.Number(origin[e][2]), 1e-3);
          const bool gaze_ok = (mask & 3) == 3 &&
                               SetDirection(&eye, FromLeftUpForward(r.Number(dir[e][0]), r.Number(dir[e][1]),
                                                                    r.Number(dir[e][2]), 1.0));
          if ((mask & 8) && eye.openness < ctx.options.closed_openness)
            eye.status = SampleStatus::kClosed;
          else
            eye.status = gaze_ok ? SampleStatus::kValid : SampleStatus::kLoss;
        }
        const double px = r.Number(hp[0]), py = r.Number(hp[1]), pz = r.Number(hp[2]);
        const double rx = r.Number(hr[0]), ry = r.Number(hr[1]), rz = r.Number(hr[2]);
        if (!r.ok()) return r.error();
        if (std::isfinite(px + py + pz + rx + ry + rz))
          out->head_poses.push_back(
              {s.time, Rigid3d{UnityEulerToRotation(rx, ry, rz), FromUnity(px, py, pz)}});
        out->samples.Append(s);
        return "";
      });
  return st;
}

Status ReadPico(LineReader& in, ReadContext& ctx, Recording* out) {
  RecordingInfo& info = out->info;
  info.device = "Pico Neo 3 Pro Eye (Unity log)";
  info.clock = "seconds on the application's timeline";
  info.head_frame = "Pico head (Unity head frame converted)";
  // Per eye only openness (no rays): kept as signals without gaze, the combined ray as the gaze.
  out->samples.Configure(Eye::kLeft, field::kOpenness);
  out->samples.Configure(Eye::kRight, field::kOpenness);
  out->samples.Configure(Eye::kCombined, field::kRay);
  info.conversions = {"combined gaze point/vector: Unity head frame (x right, y up, z forward) -> (x, y, -z)",
                      "head pose: Unity world (left-handed, Euler z-x-y degrees) -> glTF world",
                      "both eyes blinking -> blink; both pose status 0 -> vendor invalid",
                      "NameOfLookedObject kept as a per-sample label"};
  Columns c;
  int t = -1, gp[3], gv[3], hp[3], hr[3], open[2], blink[2], pose[2], looked = -1;
  const std::string what = "Pico Neo 3 Pro Eye log";
  auto header = [&](const Columns& h) {
    t = h.Find("Timeline");
    FindXyz(h, "Combine Eye Gaze Point. ", "", gp);
    FindXyz(h, "Combine Eye Gaze Vector. ", "", gv);
    FindXyz(h, "Head Position. ", "", hp);
    FindXyz(h, "Head Rotation. ", "", hr);
    open[0] = h.Find("Left Eye Gaze Openness"), open[1] = h.Find("Right Eye Gaze Openness");
    blink[0] = h.Find("Eye Left Blinking"), blink[1] = h.Find("Eye Right Blinking");
    pose[0] = h.Find("Left Eye Pose Status"), pose[1] = h.Find("Right Eye Pose Status");
    looked = h.Find("NameOfLookedObject");
    return RequireColumns(h, in.name(),
                          {"Timeline", "Combine Eye Gaze Vector. x", "Combine Eye Gaze Vector. y",
                           "Combine Eye Gaze Vector. z", "Head Position. x", "Head Rotation. x"},
                          what);
  };
  LabelBuilder labels("NameOfLookedObject");
  Status st = ForEachRow(
      in, '\t', ctx.options, what, &c, &info, header,
      [&](const std::vector<std::string_view>& f, std::int64_t) -> std::string {
        Row r(f, c);
        GazeSample s;
        s.time = r.RequiredTime(t, 1e9);
        bool blinking[2], pose_ok[2];
        for (int e = 0; e < 2; ++e) {
          EyeSample& eye = s.eye(e == 0 ? Eye::kLeft : Eye::kRight);
          eye.openness = static_cast<float>(r.Number(open[e]));
          std::string_view b = Trim(r.Text(blink[e]));
          if (blink[e] >= 0 && b != "True" && b != "False")
            return "column '" + c.name(blink[e]) + "': expected True or False, got " + Quoted(b);
          blinking[e] = b == "True";
          pose_ok[e] = pose[e] < 0 || r.Number(pose[e]) != 0.0;
        }
        EyeSample& comb = s.eye(Eye::kCombined);
        comb.origin = Vec3f(FromUnity(r.Number(gp[0]), r.Number(gp[1]), r.Number(gp[2])));
        const bool dir_ok =
            SetDirection(&comb, Vec3f(FromUnity(r.Required(gv[0]), r.Required(gv[1]), r.Required(gv[2]))));
        if (blinking[0] && blinking[1])
          comb.status = SampleStatus::kBlink;
        else if (!pose_ok[0] && !pose_ok[1])
          comb.status = SampleStatus::kVendorInvalid;
        else
          comb.status = dir_ok ? SampleStatus::kValid : SampleStatus::kLoss;
        const double px = r.Required(hp[0]), py = r.Required(hp[1]), pz = r.Required(hp[2]);
        const double rx = r.Required(hr[0]), ry = r.Required(hr[1]), rz = r.Required(hr[2]);
        if (!r.ok()) return r.error();
        out->head_poses.push_back({s.time, Rigid3d{UnityEulerToRotation(rx, ry, rz), FromUnity(px, py, pz)}});
        labels.Add(Trim(r.Text(looked)));
        out->samples.Append(s);
        return "";
      });
  REGARD_RETURN_IF_ERROR(st);
  if (looked >= 0) out->labels.push_back(labels.Take());
  return OkStatus();
}

}  // namespace regard::ingest::detail
