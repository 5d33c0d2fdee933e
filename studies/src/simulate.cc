#include "regard/studies/simulate.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "regard/core/files.h"
#include "regard/core/random.h"
#include "regard/ingest/synthetic.h"
#include "regard/scene/raycast.h"
#include "regard/scene/scene.h"
#include "regard/scene/state.h"

namespace regard::studies {
namespace {

namespace fs = std::filesystem;

struct Product {
  int node = -1;
  std::string name, kind;
  Vec3d lo{0.0}, hi{0.0};  // local box
};

// The head's rotation looking along f (x right, y up, −z forward), upright.
Quatd LookAlong(const Vec3d& f) {
  const Vec3d right = glm::normalize(glm::cross(f, Vec3d(0, 1, 0))), up = glm::cross(right, f);
  return glm::quat_cast(glm::dmat3(right, up, -f));
}

// A smooth step 0 → 1.
double Smooth(double u) { return 0.5 * (1.0 - std::cos(kPi * std::clamp(u, 0.0, 1.0))); }

}  // namespace

std::string StudySimulationOptions::Check() const {
  if (groups.empty()) return "groups: at least one";
  for (const SimulatedGroup& g : groups) {
    if (g.name.empty()) return "groups.name: must not be empty";
    if (g.participants < 1 || g.participants > 1000) return "groups.participants: must be in [1, 1000]";
    if (!(g.preference > 0)) return "groups.preference: must be > 0";
  }
  if (!(duration_s >= 2 && duration_s <= 3600)) return "duration_s: must be in [2, 3600]";
  if (!(rate_hz >= 10 && rate_hz <= 2000)) return "rate_hz: must be in [10, 2000]";
  if (!(noise_deg >= 0 && noise_deg < 5)) return "noise_deg: must be in [0, 5)";
  if (!(loss_share >= 0 && loss_share < 0.5)) return "loss_share: must be in [0, 0.5)";
  if (!(tracker_error_deg >= 0 && tracker_error_deg < 10)) return "tracker_error_deg: must be in [0, 10)";
  for (const SimulatedCondition& c : conditions) {
    if (c.name.empty() || c.name.find_first_of(",\"\n") != std::string::npos)
      return "conditions.name: must be a non-empty name without commas or quotes";
    if (!(c.preference > 0)) return "conditions.preference: must be > 0";
  }
  if (!conditions.empty() && !(trial_s >= 0.5)) return "trial_s: must be ≥ 0.5";
  return "";
}

Result<SimulatedStudy> SimulateStudy(const std::string& scene_path, const std::string& dir,
                                     const StudySimulationOptions& o) {
  if (std::string e = o.Check(); !e.empty()) return InvalidArgument("study simulation: " + e);
  REGARD_ASSIGN_OR_RETURN(scene::Scene sc, scene::LoadScene(scene_path));
  REGARD_ASSIGN_OR_RETURN(scene::RayCaster caster, scene::RayCaster::Create(sc));
  const scene::SceneState state = scene::RestState(sc);
  std::vector<Product> products;
  double xmin = std::numeric_limits<double>::max(), xmax = -xmin, zfront = -xmin;
  for (std::size_t n = 0; n < sc.nodes.size(); ++n) {
    const scene::Node& node = sc.nodes[n];
    if (node.mesh < 0 || node.name.rfind(o.node_prefix, 0) != 0) continue;
    Product p;
    p.node = static_cast<int>(n);
    p.name = node.name;
    p.kind = node.name.substr(node.name.rfind('_') + 1);
    p.lo = Vec3d(std::numeric_limits<double>::max()), p.hi = -p.lo;
    for (const Vec3f& v : sc.meshes[static_cast<std::size_t>(node.mesh)].positions)
      p.lo = glm::min(p.lo, Vec3d(v)), p.hi = glm::max(p.hi, Vec3d(v));
    const Vec3d c = Vec3d(state.world_from_node[n] * glm::dvec4(0.5 * (p.lo + p.hi), 1.0));
    xmin = std::min(xmin, c.x), xmax = std::max(xmax, c.x), zfront = std::max(zfront, c.z);
    products.push_back(std::move(p));
  }
  if (products.empty())
    return InvalidArgument(scene_path + ": no node named " + o.node_prefix + "* with a mesh to look at");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return IoError(dir + ": cannot create the folder: " + ec.message());

  SimulatedStudy out;
  const double dt = 1.0 / o.rate_hz;
  const Vec3d eye_pos[2] = {Vec3d(-0.0315, 0, 0), Vec3d(0.0315, 0, 0)};
  int index = 0;
  std::string trials_csv = "participant,trial,condition,start_s,end_s\n";
  for (const SimulatedGroup& group : o.groups) {
    for (int k = 0; k < group.participants; ++k, ++index) {
      std::mt19937_64 g(static_cast<std::uint64_t>(o.seed) * 1'000'003ULL +
                        static_cast<std::uint64_t>(index));
      SimulatedParticipant part;
      char id[64];
      std::snprintf(id, sizeof id, "%s-%02d", group.name.c_str(), k + 1);
      part.id = id;
      part.group = group.name;
      part.age = 20 + Below(g, 41);
      // The walk: along the shelf (either way), at one distance and eye height, with a slow sway.
      const bool leftward = U01(g) < 0.5;
      const double x0 = leftward ? xmax + 0.1 : xmin - 0.1, x1 = leftward ? xmin - 0.1 : xmax + 0.1;
      const double dist = Uniform(g, 0.9, 1.4), height = Uniform(g, 1.5, 1.75),
                   phase = Uniform(g, 0, 2 * kPi);
      // First, when asked, a calibration: 9 targets on a grid 1 m ahead (±12°) and 2 held out for
      // validation, 0.8 s each; then the walk along the shelf.
      const double cal_s = o.calibrate ? 11 * 1.05 + 0.2 : 0.0;
      const double total_s = cal_s + o.duration_s;
      auto head_at = [&](double t) {
        const double u = std::max(0.0, t - cal_s) / o.duration_s;
        return Vec3d(x0 + (x1 - x0) * u + 0.03 * std::sin(2 * kPi * 0.4 * t + phase),
                     height + 0.01 * std::sin(2 * kPi * 1.8 * t),
                     zfront + dist + 0.05 * std::sin(0.3 * t + phase));
      };
      // The plan: fixations on visible product points, saccades between them.
      // The choice weights: the group's preference, or in a condition with its own, that one's.
      auto weights = [&](const std::string& kind, double preference) {
        std::vector<double> w(products.size());
        for (std::size_t i = 0; i < products.size(); ++i) w[i] = products[i].kind == kind ? preference : 1.0;
        return w;
      };
      std::vector<std::vector<double>> weight_of = {weights(group.preferred_kind, group.preference)};
      for (const SimulatedCondition& c : o.conditions)
        weight_of.push_back(c.preferred_kind.empty() ? weight_of[0] : weights(c.preferred_kind, c.preference));
      // The condition at time t (0: the group's own, before the trials or without conditions).
      auto condition_at = [&](double t) -> std::size_t {
        if (o.conditions.empty() || t < cal_s) return 0;
        return 1 + static_cast<std::size_t>(std::floor((t - cal_s) / o.trial_s)) % o.conditions.size();
      };
      struct Fixation {
        double start, end;  // s
        Vec3d point, aim;   // the target, and where the head points meanwhile
        std::string node;
      };
      std::vector<Fixation> plan;
      Vec3d aim = head_at(0) + Vec3d(0, -0.3, -dist);
      std::string targets_csv = "name,x,y,z,start_s,end_s,held_out\n";
      if (o.calibrate) {
        const Vec3d c = head_at(0) + Vec3d(0, -0.1, -1.0);
        const double deg[11][2] = {{-12, -12}, {0, -12}, {12, -12}, {-12, 0}, {0, 0}, {12, 0},
                                   {-12, 12},  {0, 12},  {12, 12},  {-6, 6},  {6, -6}};
        double t = 0.2;
        for (int j = 0; j < 11; ++j) {
          const Vec3d q = c + Vec3d(std::tan(DegToRad(deg[j][0])), std::tan(DegToRad(deg[j][1])), 0.0);
          plan.push_back({t, t + 0.8, q, c, ""});
          char row[160];
          std::snprintf(row, sizeof row, "%s%d,%.6f,%.6f,%.6f,%.3f,%.3f,%d\n", j < 9 ? "grid" : "check",
                        j + 1, q.x, q.y, q.z, t, t + 0.8, j < 9 ? 0 : 1);
          targets_csv += row;
          t += 1.05;
        }
        aim = c;
      }
      for (double t = cal_s + 0.2; t < total_s;) {
        const Vec3d h = head_at(t);
        // A product by preference, then a point on it that the eye line reaches.
        std::optional<scene::Hit> hit;
        std::size_t chosen = 0;
        const std::vector<double>& weight = weight_of[condition_at(t)];
        const double total = std::accumulate(weight.begin(), weight.end(), 0.0);
        for (int tries = 0; tries < 40 && !hit; ++tries) {
          double r = U01(g) * total;
          chosen = 0;
          while (chosen + 1 < products.size() && (r -= weight[chosen]) >= 0) ++chosen;
          const Product& p = products[chosen];
          const Vec3d c = 0.5 * (p.lo + p.hi), half = 0.5 * (p.hi - p.lo);
          const Vec3d local = c + 0.7 * half * Vec3d(Uniform(g, -1, 1), Uniform(g, -1, 1), Uniform(g, -1, 1));
          const Vec3d q =
              Vec3d(state.world_from_node[static_cast<std::size_t>(p.node)] * glm::dvec4(local, 1.0));
          const scene::Hit hh = caster.Cast(scene::Ray{h, glm::normalize(q - h)});
          if (hh.hit() && hh.node == p.node && hh.distance < 3.0) hit = hh;
        }
        if (!hit) {
          t += 0.3;
          continue;
        }
        const double dur = Uniform(g, 0.18, 0.6);
        const Vec3d new_aim = aim + 0.5 * (hit->point - aim);
        const double amp =
            plan.empty() ? 10.0 : RadToDeg(AngleBetween(plan.back().point - h, hit->point - h));
        const double saccade = (2.2 * amp + 21.0) / 1e3;
        const double start = (plan.empty() ? t : plan.back().end + saccade);
        if (start + dur > total_s) break;
        plan.push_back({start, start + dur, hit->point, new_aim, products[chosen].name});
        aim = new_aim;
        t = start + dur;
      }
      // Blinks: every 2–6 s, 100–250 ms.
      std::vector<std::pair<double, double>> blinks;
      for (double t = Uniform(g, 1, 4); t < total_s; t += Uniform(g, 2, 6))
        blinks.push_back({t, t + Uniform(g, 0.1, 0.25)});
      Recording rec;
      rec.info.format = "synthetic";
      rec.samples.Configure(Eye::kLeft, field::kRay | field::kPupil);
      rec.samples.Configure(Eye::kRight, field::kRay | field::kPupil);
      rec.samples.ConfigureExtras(/*point_of_regard=*/true, /*confidence=*/false);
      std::string poses = "time_s,node,px,py,pz,qx,qy,qz,qw\n";
      const auto n = static_cast<std::int64_t>(std::floor(total_s * o.rate_hz));
      // The tracker's own error, which the calibration is to find: a rotation per eye.
      const Quatd error[2] = {glm::angleAxis(DegToRad(o.tracker_error_deg), Vec3d(0, 1, 0)) *
                                  glm::angleAxis(DegToRad(0.5 * o.tracker_error_deg), Vec3d(1, 0, 0)),
                              glm::angleAxis(DegToRad(-o.tracker_error_deg), Vec3d(0, 1, 0)) *
                                  glm::angleAxis(DegToRad(0.5 * o.tracker_error_deg), Vec3d(1, 0, 0))};
      std::size_t f = 0, b = 0;
      int lost_eye = -1, lost_left = 0;
      for (std::int64_t i = 0; i < n; ++i) {
        const double t = static_cast<double>(i) * dt;
        while (f < plan.size() && t >= plan[f].end) ++f;
        while (b < blinks.size() && t >= blinks[b].second) ++b;
        const bool blink = b < blinks.size() && t >= blinks[b].first;
        // Where the eyes and the head point: on the fixation, or moving to the next one.
        Vec3d target, head_aim;
        bool fixating = false;
        if (f >= plan.size()) {
          target = plan.empty() ? aim : plan.back().point, head_aim = plan.empty() ? aim : plan.back().aim;
        } else if (t >= plan[f].start) {
          target = plan[f].point, head_aim = plan[f].aim, fixating = true;
        } else {
          const Fixation& next = plan[f];
          const Vec3d from = f > 0 ? plan[f - 1].point : next.point,
                      from_aim = f > 0 ? plan[f - 1].aim : next.aim;
          const double since = f > 0 ? plan[f - 1].end : 0.0;
          const double u = Smooth((t - since) / std::max(1e-6, next.start - since));
          target = from + u * (next.point - from), head_aim = from_aim + u * (next.aim - from_aim);
        }
        Rigid3d head;
        head.translation = head_at(t);
        head.rotation = LookAlong(glm::normalize(head_aim - head.translation));
        const Rigid3d head_from_world = head.Inverse();
        char line[256];
        std::snprintf(line, sizeof line, "%.6f,head,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f,%.9f\n", t,
                      head.translation.x, head.translation.y, head.translation.z, head.rotation.x,
                      head.rotation.y, head.rotation.z, head.rotation.w);
        poses += line;
        if (fixating && !blink && !plan[f].node.empty()) part.dwell_s[plan[f].node] += dt;
        if (lost_left == 0 && U01(g) < o.loss_share / 4) lost_eye = Below(g, 2), lost_left = 2 + Below(g, 5);
        GazeSample s;
        s.time = FromSeconds(t);
        const Vec3d local_target = head_from_world * target;
        for (int e = 0; e < 2; ++e) {
          EyeSample& es = s.eyes[static_cast<std::size_t>(e)];
          es.origin = Vec3f(eye_pos[e]);
          es.pupil = 3.5f;
          if (blink) {
            es.status = SampleStatus::kBlink;
            continue;
          }
          if (lost_left > 0 && e == lost_eye) {
            es.status = SampleStatus::kLoss;
            continue;
          }
          const Quatd q = glm::angleAxis(DegToRad(Normal(g, o.noise_deg)), Vec3d(0, 1, 0)) *
                          glm::angleAxis(DegToRad(Normal(g, o.noise_deg)), Vec3d(1, 0, 0));
          es.direction =
              Vec3f(glm::inverse(error[e]) * glm::normalize(q * glm::normalize(local_target - eye_pos[e])));
          es.status = SampleStatus::kValid;
        }
        if (lost_left > 0) --lost_left;
        if (!blink) s.point_of_regard = Vec3f(local_target);
        rec.samples.Append(s);
      }
      for (const Fixation& x : plan) part.fixations += !x.node.empty();
      part.calibration_s = cal_s;
      for (int trial = 0; !o.conditions.empty() && cal_s + trial * o.trial_s < total_s; ++trial) {
        char row[256];
        std::snprintf(row, sizeof row, "%s,%d,%s,%.3f,%.3f\n", part.id.c_str(), trial + 1,
                      o.conditions[static_cast<std::size_t>(trial) % o.conditions.size()].name.c_str(),
                      cal_s + trial * o.trial_s, std::min(total_s, cal_s + (trial + 1) * o.trial_s));
        trials_csv += row;
      }
      const fs::path pdir = fs::path(dir) / part.id;
      fs::create_directories(pdir, ec);
      if (ec) return IoError(pdir.string() + ": cannot create the folder: " + ec.message());
      REGARD_RETURN_IF_ERROR(ingest::WriteTobiiG3(rec, pdir / "gazedata.gz"));
      REGARD_RETURN_IF_ERROR(WriteFileAtomically(pdir / "head_poses.csv", poses));
      if (o.calibrate)
        REGARD_RETURN_IF_ERROR(WriteFileAtomically(pdir / "calibration_targets.csv", targets_csv));
      out.participants.push_back(std::move(part));
    }
  }
  // The study file.
  std::string scene_rel = fs::relative(fs::absolute(scene_path), fs::absolute(dir), ec).string();
  if (ec || scene_rel.empty()) scene_rel = fs::absolute(scene_path).string();
  std::string y;
  y += "# A simulated study (regard simulate-study, seed " + std::to_string(o.seed) +
       "): groups prefer one kind of product each.\n";
  y += "study: supermarket\n";
  y += "scene:\n  file: " + scene_rel + "\n  targets: [\"" + o.node_prefix + "*\"]\n";
  if (!o.conditions.empty()) {
    REGARD_RETURN_IF_ERROR(WriteFileAtomically(fs::path(dir) / "trials.csv", trials_csv));
    y += "defaults:\n  trials: {table: trials.csv}   # trials of " + std::to_string(o.trial_s) +
         " s taking the conditions in turn\n";
  }
  y += "participants:\n";
  for (const SimulatedParticipant& p : out.participants) {
    y += "  - id: " + p.id + "\n";
    y += "    attributes: {group: " + p.group + ", age: " + std::to_string(p.age) + "}\n";
    y += "    recording: " + p.id + "/gazedata.gz\n    format: tobii-g3\n";
    y += "    head_poses: " + p.id + "/head_poses.csv\n";
    if (o.calibrate) {
      char a[64];
      std::snprintf(a, sizeof a, "%.2f", p.calibration_s);
      y += "    calibration_targets: " + p.id + "/calibration_targets.csv\n";
      y += "    analysis_start_s: " + std::string(a) + "   # after the calibration\n";
    }
  }
  y += "pipeline:\n  fixations: {preset: tobii-glasses}\n  gaze: {method: raycast}\n  baker: {visibility: "
       "exact}\n";
  y += "subgroups:\n";
  for (const SimulatedGroup& g : o.groups) y += "  " + g.name + "s: group == \"" + g.name + "\"\n";
  if (o.groups.size() >= 2 || o.conditions.size() >= 2) y += "comparisons:\n";
  if (o.groups.size() >= 2) y += "  - [" + o.groups[0].name + "s, " + o.groups[1].name + "s]\n";
  if (o.conditions.size() >= 2)
    y += "  - {conditions: [" + o.conditions[0].name + ", " + o.conditions[1].name + "]}   # within participants\n";
  y += "statistics: {permutations: 200, seed: 1}\n";
  out.study_file = (fs::path(dir) / "study.yaml").string();
  REGARD_RETURN_IF_ERROR(WriteFileAtomically(out.study_file, y));
  return out;
}

}  // namespace regard::studies
