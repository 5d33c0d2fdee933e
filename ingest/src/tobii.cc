// Tobii Pro Glasses 2 (livedata.json[.gz]) and Tobii Pro Glasses 3 (gazedata[.gz]), both one JSON
// object per line, parsed with simdjson's On-Demand API straight from the line buffer.
//
// Frames and units: both glasses use a frame at the scene camera with x to the wearer's left,
// y up, z forward, in millimetres (the left eye's origin has x ≈ +30 mm). Converted once here to the
// head frame (x right, y up, -z forward, metres): (x, y, z)_tobii mm -> (-x, y, -z) / 1000 m.
// The combined signal carries the 2D scene-video position (normalized, origin top-left) and the
// direction from the scene camera to the vendor's 3D gaze point (gp3 / gaze3d), which is also the
// vendor point of regard.
#include <simdjson.h>

#include <map>

#include "frames.h"
#include "readers.h"

namespace regard::ingest::detail {
namespace {

namespace od = simdjson::ondemand;

Vec3f TobiiToHead(const double v[3]) { return FromLeftUpForward(v[0], v[1], v[2], 1e-3); }
Vec3f TobiiDirToHead(const double v[3]) { return FromLeftUpForward(v[0], v[1], v[2], 1.0); }

// Reads an array of exactly n numbers.
bool ReadNumbers(od::value v, double* out, int n) {
  od::array arr;
  if (v.get_array().get(arr)) return false;
  int i = 0;
  for (auto element : arr) {
    double d;
    if (i >= n || element.get_double().get(d)) return false;
    out[i++] = d;
  }
  return i == n;
}

// Sets an eye from origin (mm), direction and pupil diameter (mm) in Tobii's frame.
void SetTobiiEye(EyeSample* e, const double o[3], const double d[3], double pupil) {
  e->origin = TobiiToHead(o);
  e->pupil = static_cast<float>(pupil);
  e->status = SetDirection(e, TobiiDirToHead(d)) ? SampleStatus::kValid : SampleStatus::kLoss;
}

void SetCombinedFromPoint(GazeSample* s, const double p[3]) {
  Vec3f por = TobiiToHead(p);
  s->point_of_regard = por;
  EyeSample& c = s->eye(Eye::kCombined);
  float len = glm::length(por);
  if (std::isfinite(len) && len > 0) {
    c.origin = Vec3f(0.0f);
    c.direction = por / len;
  }
}

// Both glasses: per-eye rays and pupil size; the combined 2D position and ray; the 3D gaze point.
void ConfigureTobii(GazeSamples* s) {
  s->Configure(Eye::kLeft, field::kRay | field::kPupil);
  s->Configure(Eye::kRight, field::kRay | field::kPupil);
  s->Configure(Eye::kCombined, field::kRay | field::kPlane);
  s->ConfigureExtras(/*point_of_regard=*/true, /*confidence=*/false);
}

// A line that is not JSON at all, or a gzip stream cut mid-line, is a malformed row.
Status JsonRowError(MalformedRows& bad, const LineReader& in, const std::string& what) {
  std::string m = what;
  if (in.last_line_unterminated()) m = "the last line is cut off: " + m;
  return bad.Report(in.line_number(), m);
}

}  // namespace

// --- Tobii Pro Glasses 2 -----------------------------------------------------------------------
// livedata lines: {"ts":µs,"s":status,"gidx":n,<key>:...,"eye":"left"|"right"} with keys pc (pupil
// centre, mm), gd (gaze direction), pd (pupil diameter, mm), gp (2D gaze), gp3 (3D gaze, mm); IMU
// lines "ac" (m/s²) and "gy" (deg/s); sync-port lines "dir"/"sig". A non-zero "s" invalidates that
// line's value. Lines of one gaze index are merged into one sample.
Status ReadTobiiG2(LineReader& in, ReadContext& ctx, Recording* out) {
  RecordingInfo& info = out->info;
  info.device = "Tobii Pro Glasses 2";
  info.clock = "Tobii Glasses 2 clock (µs)";
  info.plane = PlaneKind::kSceneImageNormalized;
  info.head_frame = "origin at the scene camera";
  info.imu_frame = "Tobii glasses axes converted like gaze (x right, y up, -z forward); gyro deg/s -> rad/s";
  info.pupil_unit = "mm";
  info.declared_rate_hz = 50;
  info.conversions = {"Tobii glasses frame (x left, y up, z forward, mm) -> head frame (-x, y, -z) in m",
                      "status s != 0 -> vendor invalid for that value"};
  ConfigureTobii(&out->samples);
  ReserveSamples(in, 600, out);  // eight lines per gaze index, plus IMU lines
  od::parser parser;
  MalformedRows bad(ctx.options, in.name());
  std::map<std::int64_t, GazeSample> pending;  // by gaze index; lines of one index are adjacent
  auto flush_to = [&](std::size_t keep) {
    while (pending.size() > keep) {
      out->samples.Append(pending.begin()->second);
      pending.erase(pending.begin());
    }
  };
  std::string_view line;
  std::int64_t lines = 0;
  while (in.Next(&line)) {
    if (Trim(line).empty()) continue;
    ++lines;
    od::document doc;
    od::object obj;
    if (parser
            .iterate(
                simdjson::padded_string_view(line.data(), line.size(), line.size() + LineReader::kPadding))
            .get(doc) ||
        doc.get_object().get(obj)) {
      REGARD_RETURN_IF_ERROR(JsonRowError(bad, in, "expected a JSON object, got " + Quoted(line)));
      continue;
    }
    std::int64_t ts = -1, status = 0, gidx = -1;
    int eye = -1;  // 0 left, 1 right
    enum Key { kNone, kPc, kGd, kPd, kGp, kGp3, kAc, kGy, kSig } key = kNone;
    double v[3] = {kNaN, kNaN, kNaN};
    std::string problem, dir;
    for (auto field : obj) {
      std::string_view k;
      if (field.unescaped_key().get(k)) {
        problem = "expected a JSON object with string keys";
        break;
      }
      od::value val = field.value();
      bool okv = true;
      if (k == "ts")
        okv = !val.get_int64().get(ts);
      else if (k == "s")
        okv = !val.get_int64().get(status);
      else if (k == "gidx")
        okv = !val.get_int64().get(gidx);
      else if (k == "eye") {
        std::string_view e;
        okv = !val.get_string().get(e) && (e == "left" || e == "right");
        eye = e == "left" ? 0 : 1;
      } else if (k == "pc")
        key = kPc, okv = ReadNumbers(val, v, 3);
      else if (k == "gd")
        key = kGd, okv = ReadNumbers(val, v, 3);
      else if (k == "gp3")
        key = kGp3, okv = ReadNumbers(val, v, 3);
      else if (k == "gp")
        key = kGp, okv = ReadNumbers(val, v, 2);
      else if (k == "ac")
        key = kAc, okv = ReadNumbers(val, v, 3);
      else if (k == "gy")
        key = kGy, okv = ReadNumbers(val, v, 3);
      else if (k == "pd") {
        key = kPd;
        okv = !val.get_double().get(v[0]);
      } else if (k == "dir") {
        std::string_view d;
        okv = !val.get_string().get(d);
        dir = d;
      } else if (k == "sig") {
        key = kSig;
        okv = !val.get_double().get(v[0]);
      }
      if (!okv) {
        problem = "key '" + std::string(k) + "': unexpected value type or length";
        break;
      }
    }
    if (problem.empty() && ts < 0) problem = "key 'ts': missing (expected µs timestamp)";
    if (problem.empty() && (key == kPc || key == kGd || key == kPd) && eye < 0)
      problem = "key 'eye': missing (expected \"left\" or \"right\")";
    if (!problem.empty()) {
      REGARD_RETURN_IF_ERROR(JsonRowError(bad, in, problem));
      continue;
    }
    Timestamp t = 0;
    if (!ToTimestamp(static_cast<double>(ts), 1e3, &t)) {
      REGARD_RETURN_IF_ERROR(JsonRowError(bad, in, "key 'ts': " + std::to_string(ts) + " µs is not a time"));
      continue;
    }
    if (key == kAc || key == kGy) {
      ImuSample s;
      s.time = t;
      if (status == 0) {
        if (key == kAc)
          s.accel = TobiiDirToHead(v);
        else
          s.gyro = TobiiDirToHead(v) * static_cast<float>(DegToRad(1.0));
      }
      out->imu.push_back(s);
      continue;
    }
    if (key == kSig) {
      out->markers.push_back(
          {t, dir == "in" ? "sync_in" : "sync_out", std::to_string(static_cast<int>(v[0]))});
      continue;
    }
    if (gidx < 0 || key == kNone) continue;  // video sync lines (pts, vts, evts)
    auto [it, inserted] = pending.try_emplace(gidx);
    GazeSample& s = it->second;
    if (inserted) {
      s.time = t;
      flush_to(8);
    }
    if (key == kGp || key == kGp3) {
      EyeSample& c = s.eye(Eye::kCombined);
      if (status != 0) {
        c.status = SampleStatus::kVendorInvalid;
      } else if (key == kGp) {
        c.plane = Vec2f(static_cast<float>(v[0]), static_cast<float>(v[1]));
        if (c.status == SampleStatus::kNotRecorded) c.status = SampleStatus::kValid;
      } else {
        SetCombinedFromPoint(&s, v);
      }
      continue;
    }
    EyeSample& e = s.eye(eye == 0 ? Eye::kLeft : Eye::kRight);
    if (status != 0) {
      e.status = SampleStatus::kVendorInvalid;
      continue;
    }
    if (key == kPc)
      e.origin = TobiiToHead(v);
    else if (key == kPd)
      e.pupil = static_cast<float>(v[0]);
    else if (key == kGd) {
      if (!SetDirection(&e, TobiiDirToHead(v)))
        e.status = SampleStatus::kLoss;
      else if (e.status == SampleStatus::kNotRecorded)
        e.status = SampleStatus::kValid;
    }
  }
  REGARD_RETURN_IF_ERROR(FinishInput(in, ctx.options, &info));
  flush_to(0);
  bad.Finish(&info);
  if (lines == 0)
    return ParseError(in.name() + ": the file is empty (expected Tobii Glasses 2 livedata JSON lines)");
  if (out->samples.empty())
    return ParseError(in.name() +
                      ": no gaze lines (with \"gidx\") found (expected Tobii Glasses 2 livedata)");
  return OkStatus();
}

// --- Tobii Pro Glasses 3 -----------------------------------------------------------------------
// gazedata lines: {"type":"gaze","timestamp":s,"data":{"gaze2d":[x,y],"gaze3d":[mm],
//   "eyeleft":{"gazeorigin":[mm],"gazedirection":[..],"pupildiameter":mm},"eyeright":{...}}}.
// An empty "data" object is data loss for the whole sample; a missing eye is loss of that eye.
namespace {

Status ReadG3Eye(od::object eye, EyeSample* e) {
  double o[3] = {kNaN, kNaN, kNaN}, d[3] = {kNaN, kNaN, kNaN}, pd = kNaN;
  for (auto field : eye) {
    std::string_view k;
    if (field.unescaped_key().get(k)) return ParseError("expected string keys");
    od::value v = field.value();
    bool ok = true;
    if (k == "gazeorigin")
      ok = ReadNumbers(v, o, 3);
    else if (k == "gazedirection")
      ok = ReadNumbers(v, d, 3);
    else if (k == "pupildiameter")
      ok = !v.get_double().get(pd);
    if (!ok) return ParseError("key '" + std::string(k) + "': unexpected value type or length");
  }
  SetTobiiEye(e, o, d, pd);
  return OkStatus();
}

Status ReadG3Data(od::object data, GazeSample* s) {
  bool any = false;
  for (auto field : data) {
    std::string_view k;
    if (field.unescaped_key().get(k)) return ParseError("key 'data': expected string keys");
    any = true;
    od::value v = field.value();
    double p[3];
    if (k == "gaze2d") {
      if (!ReadNumbers(v, p, 2)) return ParseError("key 'data.gaze2d': expected 2 numbers");
      EyeSample& c = s->eye(Eye::kCombined);
      c.plane = Vec2f(static_cast<float>(p[0]), static_cast<float>(p[1]));
      c.status = SampleStatus::kValid;
    } else if (k == "gaze3d") {
      if (!ReadNumbers(v, p, 3)) return ParseError("key 'data.gaze3d': expected 3 numbers");
      SetCombinedFromPoint(s, p);
    } else if (k == "eyeleft" || k == "eyeright") {
      od::object eye;
      if (v.get_object().get(eye)) return ParseError("key 'data." + std::string(k) + "': expected an object");
      Status st = ReadG3Eye(eye, &s->eye(k == "eyeleft" ? Eye::kLeft : Eye::kRight));
      if (!st.ok()) return ParseError("key 'data." + std::string(k) + "': " + st.message());
    }
  }
  for (EyeSample& e : s->eyes)
    if (e.status == SampleStatus::kNotRecorded) e.status = SampleStatus::kLoss;
  (void)any;
  return OkStatus();
}

// One line of a Glasses 3 stream: type, timestamp (s) and the data object, handed to `on_data`.
template <class Fn>
Status ForEachG3Line(LineReader& in, const IngestOptions& options, RecordingInfo* info,
                     const std::string& what, std::int64_t* lines, Fn&& on_data) {
  od::parser parser;
  MalformedRows bad(options, in.name());
  std::string_view line;
  while (in.Next(&line)) {
    if (Trim(line).empty()) continue;
    ++*lines;
    od::document doc;
    od::object obj;
    if (parser
            .iterate(
                simdjson::padded_string_view(line.data(), line.size(), line.size() + LineReader::kPadding))
            .get(doc) ||
        doc.get_object().get(obj)) {
      REGARD_RETURN_IF_ERROR(
          JsonRowError(bad, in, "expected a JSON object (" + what + "), got " + Quoted(line)));
      continue;
    }
    std::string_view type;
    double ts = kNaN;
    std::string problem;
    bool had_data = false;
    for (auto field : obj) {
      std::string_view k;
      if (field.unescaped_key().get(k)) {
        problem = "expected string keys";
        break;
      }
      od::value v = field.value();
      if (k == "type") {
        if (v.get_string().get(type)) problem = "key 'type': expected a string";
      } else if (k == "timestamp") {
        if (v.get_double().get(ts)) problem = "key 'timestamp': expected a number of seconds";
      } else if (k == "data") {
        had_data = true;
        od::object data;
        if (v.get_object().get(data))
          problem = "key 'data': expected an object";
        else if (!std::isfinite(ts))
          problem = "key 'timestamp': must come before 'data'";
        else {
          Timestamp t = 0;
          if (!ToTimestamp(ts, 1e9, &t)) {
            problem = "key 'timestamp': " + Quoted(std::to_string(ts)) + " s is not a time";
          } else {
            Status st = on_data(type, t, data);
            if (!st.ok()) problem = st.message();
          }
        }
      }
      if (!problem.empty()) break;
    }
    if (problem.empty() && !had_data) problem = "key 'data': missing";
    if (!problem.empty()) REGARD_RETURN_IF_ERROR(JsonRowError(bad, in, problem));
  }
  REGARD_RETURN_IF_ERROR(FinishInput(in, options, info));
  bad.Finish(info);
  return OkStatus();
}

Status ReadG3Imu(const std::filesystem::path& path, const IngestOptions& options, Recording* out) {
  REGARD_ASSIGN_OR_RETURN(LineReader in, LineReader::Open(path));
  std::int64_t lines = 0;
  return ForEachG3Line(in, options, &out->info, "Tobii Glasses 3 imudata", &lines,
                       [&](std::string_view type, Timestamp t, od::object data) -> Status {
                         if (type != "imu") return OkStatus();
                         ImuSample s;
                         s.time = t;
                         for (auto field : data) {
                           std::string_view k;
                           if (field.unescaped_key().get(k)) return ParseError("expected string keys");
                           double v[3];
                           od::value val = field.value();
                           if (k == "accelerometer" || k == "gyroscope") {
                             if (!ReadNumbers(val, v, 3))
                               return ParseError("key 'data." + std::string(k) + "': expected 3 numbers");
                             if (k == "accelerometer")
                               s.accel = TobiiDirToHead(v);
                             else
                               s.gyro = TobiiDirToHead(v) * static_cast<float>(DegToRad(1.0));
                           }
                         }
                         out->imu.push_back(s);
                         return OkStatus();
                       });
}

}  // namespace

Status ReadTobiiG3(LineReader& in, ReadContext& ctx, Recording* out) {
  RecordingInfo& info = out->info;
  info.device = "Tobii Pro Glasses 3";
  info.clock = "seconds since the recording started";
  info.plane = PlaneKind::kSceneImageNormalized;
  info.head_frame = "origin at the scene camera";
  info.pupil_unit = "mm";
  info.conversions = {"Tobii glasses frame (x left, y up, z forward, mm) -> head frame (-x, y, -z) in m",
                      "empty data -> loss of both eyes; a missing eye -> loss of that eye"};
  ConfigureTobii(&out->samples);
  ReserveSamples(in, 400, out);
  std::int64_t lines = 0;
  Status st = ForEachG3Line(in, ctx.options, &info, "Tobii Glasses 3 gazedata", &lines,
                            [&](std::string_view type, Timestamp t, od::object data) -> Status {
                              if (type != "gaze") return OkStatus();
                              GazeSample s;
                              s.time = t;
                              REGARD_RETURN_IF_ERROR(ReadG3Data(data, &s));
                              out->samples.Append(s);
                              return OkStatus();
                            });
  REGARD_RETURN_IF_ERROR(st);
  if (lines == 0)
    return ParseError(in.name() + ": the file is empty (expected Tobii Glasses 3 gazedata JSON lines)");
  if (out->samples.empty())
    return ParseError(in.name() + ": no \"gaze\" lines found (expected Tobii Glasses 3 gazedata)");
  if (ctx.options.read_companions && !ctx.path.empty()) {
    for (const char* name : {"imudata.gz", "imudata"}) {
      auto p = ctx.path.parent_path() / name;
      if (!std::filesystem::exists(p)) continue;
      REGARD_RETURN_IF_ERROR(ReadG3Imu(p, ctx.options, out));
      info.imu_frame =
          "Tobii glasses axes converted like gaze (x right, y up, -z forward); gyro deg/s -> rad/s";
      break;
    }
  }
  return OkStatus();
}

}  // namespace regard::ingest::detail
