#include "regard/ingest/synthetic.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

namespace regard::ingest {

std::string SimulationOptions::Check() const {
  if (!(duration_s > 0)) return "duration_s: must be > 0";
  if (!(rate_hz > 0 && rate_hz <= 10000)) return "rate_hz: must be in (0, 10000]";
  if (!(noise_deg >= 0)) return "noise_deg: must be >= 0";
  if (!(fixation_min_ms > 0 && fixation_max_ms >= fixation_min_ms))
    return "fixation_min_ms/max_ms: need 0 < min <= max";
  if (!(saccade_ms >= 0)) return "saccade_ms: must be >= 0 (0: main sequence)";
  if (!(target_range_deg >= 0 && target_range_deg < 60)) return "target_range_deg: must be in [0, 60)";
  if (!(target_distance_m > 0)) return "target_distance_m: must be > 0";
  if (!(blink_every_s >= 0) || !(blink_ms >= 0)) return "blink_every_s, blink_ms: must be >= 0";
  if (blink_every_s > 0 && blink_ms >= blink_every_s * 1e3)
    return "blink_ms: must be shorter than blink_every_s";
  return "";
}

Simulation Simulate(const SimulationOptions& o) {
  REGARD_CHECK(o.Check().empty());
  Simulation sim;
  Recording& rec = sim.recording;
  rec.info.format = "synthetic";
  rec.info.device = "regard simulator";
  rec.info.clock = "simulated (ns from start)";
  rec.info.declared_rate_hz = o.rate_hz;
  rec.samples.Configure(Eye::kLeft, field::kRay | field::kPupil);
  rec.samples.Configure(Eye::kRight, field::kRay | field::kPupil);
  rec.samples.ConfigureExtras(/*point_of_regard=*/true, /*confidence=*/false);
  rec.info.head_frame = "origin between the eyes";
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> target(-o.target_range_deg, o.target_range_deg);
  std::uniform_real_distribution<double> fix_ms(o.fixation_min_ms, o.fixation_max_ms);
  std::normal_distribution<double> noise(0.0, o.noise_deg);

  const auto n = static_cast<std::int64_t>(std::floor(o.duration_s * o.rate_hz));
  const double dt_ns = 1e9 / o.rate_hz;
  const Vec3d eye_pos[2] = {Vec3d(-o.ipd_m / 2, 0, 0), Vec3d(o.ipd_m / 2, 0, 0)};

  // Gaze plan: fixation, saccade, fixation, ... as (start time, end time, from, to) in az/el.
  double t_ms = 0, az = target(rng), el = target(rng);
  struct Segment {
    double start_ms, end_ms, az0, el0, az1, el1;
    bool fixation;
  };
  std::vector<Segment> plan;
  while (t_ms < o.duration_s * 1e3) {
    const double f = fix_ms(rng);
    plan.push_back({t_ms, t_ms + f, az, el, az, el, true});
    t_ms += f;
    const double az1 = target(rng), el1 = target(rng);
    const double amplitude = std::hypot(az1 - az, el1 - el);
    const double saccade = o.saccade_ms > 0 ? o.saccade_ms : 2.2 * amplitude + 21.0;
    plan.push_back({t_ms, t_ms + saccade, az, el, az1, el1, false});
    t_ms += saccade;
    az = az1, el = el1;
  }
  std::size_t seg = 0;
  rec.samples.Reserve(static_cast<std::size_t>(n));
  // The planted fixation being built: a plan segment's samples up to a blink (no event straddles a
  // blink, so a blink splits a planted fixation in two).
  struct Open {
    std::size_t seg = 0;
    Timestamp first = 0, last = 0;
    bool active = false;
  } open;
  auto close = [&] {
    if (!open.active) return;
    const Segment& g = plan[open.seg];
    sim.fixations.push_back({open.first, open.last, Vec3d(AzimuthElevationToDirection(g.az0, g.el0))});
    open.active = false;
  };
  for (std::int64_t i = 0; i < n; ++i) {
    GazeSample s;
    s.time = static_cast<Timestamp>(std::llround(static_cast<double>(i) * dt_ns));
    const double ms = ToMilliseconds(s.time);
    while (seg + 1 < plan.size() && ms >= plan[seg].end_ms) ++seg;
    const Segment& g = plan[seg];
    const double lin = g.fixation ? 0.0 : std::clamp((ms - g.start_ms) / (g.end_ms - g.start_ms), 0.0, 1.0);
    const double u = 0.5 * (1.0 - std::cos(kPi * lin));  // smooth start and stop
    const double a = g.az0 + u * (g.az1 - g.az0), e = g.el0 + u * (g.el1 - g.el0);
    const Vec3d cyclopean(AzimuthElevationToDirection(a, e));
    const Vec3d point = cyclopean * o.target_distance_m;
    const bool blink =
        o.blink_every_s > 0 && std::fmod(ms, o.blink_every_s * 1e3) >= o.blink_every_s * 1e3 - o.blink_ms;
    if (g.fixation && !blink) {
      if (!open.active || open.seg != seg) {
        close();
        open = {seg, s.time, s.time, true};
      }
      open.last = s.time;
    } else {
      close();
    }
    for (int k = 0; k < 2; ++k) {
      EyeSample& es = s.eyes[static_cast<std::size_t>(k)];
      es.origin = Vec3f(eye_pos[k]);
      es.pupil = 3.5f;
      if (blink) {
        es.status = SampleStatus::kBlink;
        continue;
      }
      Vec3d d = glm::normalize(point - eye_pos[k]);
      // Small rotations about the head's x and y axes by independent normal angles.
      const Quatd q = glm::angleAxis(DegToRad(noise(rng)), Vec3d(0, 1, 0)) *
                      glm::angleAxis(DegToRad(noise(rng)), Vec3d(1, 0, 0));
      es.direction = Vec3f(glm::normalize(q * d));
      es.status = SampleStatus::kValid;
    }
    if (blink) {
      ++sim.blink_samples;
    } else {
      // The vendor-style point of regard: midpoint of the shortest segment between the two noisy
      // rays (the planted point where they are parallel).
      const Vec3d p0 = eye_pos[0], p1 = eye_pos[1];
      const Vec3d d0(s.eyes[0].direction), d1(s.eyes[1].direction);
      const Vec3d w = p0 - p1;
      const double b = glm::dot(d0, d1), dw0 = glm::dot(d0, w), dw1 = glm::dot(d1, w), den = 1.0 - b * b;
      s.point_of_regard = Vec3f(point);
      if (den > 1e-12) {
        const double t0 = (b * dw1 - dw0) / den, t1 = (dw1 - b * dw0) / den;
        if (t0 > 0 && t1 > 0) s.point_of_regard = Vec3f(0.5 * (p0 + t0 * d0 + p1 + t1 * d1));
      }
    }
    rec.samples.Append(s);
  }
  close();
  return sim;
}

namespace {
// Head frame (x right, y up, -z forward, m) -> Tobii glasses frame (x left, y up, z forward, mm).
Vec3d ToTobii(const Vec3f& v, double scale) { return {-v.x * scale, v.y * scale, -v.z * scale}; }
}  // namespace

Status WriteTobiiG3(const Recording& rec, const std::filesystem::path& path) {
  gzFile f = gzopen(path.c_str(), "wb6");
  if (!f) return IoError(path.string() + ": cannot open for writing");
  const Timestamp t0 = rec.samples.empty() ? 0 : rec.samples.front().time;
  char buf[1024];
  for (const GazeSample& s : rec.samples) {
    const double ts = ToSeconds(s.time - t0);
    const EyeSample& l = s.eye(Eye::kLeft);
    const EyeSample& r = s.eye(Eye::kRight);
    int len;
    if (!l.valid() && !r.valid()) {
      len = std::snprintf(buf, sizeof buf, "{\"type\":\"gaze\",\"timestamp\":%.6f,\"data\":{}}\n", ts);
    } else {
      std::string eyes;
      for (const auto& [name, e] : {std::pair{"eyeleft", &l}, {"eyeright", &r}}) {
        if (!e->valid()) continue;
        const Vec3d o = ToTobii(e->origin, 1e3), d = ToTobii(e->direction, 1.0);
        char eb[400];
        std::snprintf(eb, sizeof eb,
                      ",\"%s\":{\"gazeorigin\":[%.4f,%.4f,%.4f],\"gazedirection\":[%.9f,%.9f,%.9f],"
                      "\"pupildiameter\":%.3f}",
                      name, o.x, o.y, o.z, d.x, d.y, d.z, static_cast<double>(e->pupil));
        eyes += eb;
      }
      const Vec3d p = IsFinite(s.point_of_regard) ? ToTobii(s.point_of_regard, 1e3) : Vec3d(0.0);
      len = std::snprintf(buf, sizeof buf,
                          "{\"type\":\"gaze\",\"timestamp\":%.6f,\"data\":{\"gaze2d\":[0.5,0.5],\"gaze3d\":[%"
                          ".3f,%.3f,%.3f]%s}}\n",
                          ts, p.x, p.y, p.z, eyes.c_str());
    }
    if (len <= 0 || gzwrite(f, buf, static_cast<unsigned>(len)) != len) {
      gzclose(f);
      return IoError(path.string() + ": write failed");
    }
  }
  if (gzclose(f) != Z_OK) return IoError(path.string() + ": write failed at close");
  return OkStatus();
}

Status WritePupilCoreCsv(const Recording& rec, const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) return IoError(path.string() + ": cannot open for writing");
  out << "gaze_timestamp,world_index,confidence,norm_pos_x,norm_pos_y,base_data,gaze_point_3d_x,gaze_point_"
         "3d_y,"
         "gaze_point_3d_z,eye_center0_3d_x,eye_center0_3d_y,eye_center0_3d_z,gaze_normal0_x,gaze_normal0_y,"
         "gaze_normal0_z,eye_center1_3d_x,eye_center1_3d_y,eye_center1_3d_z,gaze_normal1_x,gaze_normal1_y,"
         "gaze_normal1_z\n";
  char buf[1024];
  // Head frame -> Pupil scene camera (x right, y down, z forward, mm).
  auto pupil = [](const Vec3f& v, double scale) { return Vec3d(v.x * scale, -v.y * scale, -v.z * scale); };
  for (const GazeSample& s : rec.samples) {
    const double t = 1000.0 + ToSeconds(s.time);
    const EyeSample& r = s.eye(Eye::kRight);  // Pupil eye 0
    const EyeSample& l = s.eye(Eye::kLeft);   // Pupil eye 1
    const bool ok = r.valid() && l.valid();
    const Vec3d p = ok && IsFinite(s.point_of_regard) ? pupil(s.point_of_regard, 1e3) : Vec3d(0, 0, 1);
    const Vec3d c0 = pupil(r.origin, 1e3), n0 = ok ? pupil(r.direction, 1.0) : Vec3d(0.0);
    const Vec3d c1 = pupil(l.origin, 1e3), n1 = ok ? pupil(l.direction, 1.0) : Vec3d(0.0);
    std::snprintf(buf, sizeof buf,
                  "%.6f,0,%.3f,0.5,0.5,%.6f-0 "
                  "%.6f-1,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f\n",
                  t, ok ? 0.99 : 0.0, t, t, p.x, p.y, p.z, c0.x, c0.y, c0.z, n0.x, n0.y, n0.z, c1.x, c1.y,
                  c1.z, n1.x, n1.y, n1.z);
    out << buf;
  }
  out.close();
  if (!out) return IoError(path.string() + ": write failed");
  return OkStatus();
}

}  // namespace regard::ingest
