#include "regard/gaze/por.h"

#include <cmath>

namespace regard::gaze {

const char* ToString(PorMethod m) {
  switch (m) {
    case PorMethod::kRaycast:
      return "raycast";
    case PorMethod::kVergence:
      return "vergence";
    case PorMethod::kHybrid:
      return "hybrid";
  }
  return "unknown";
}

bool ParsePorMethod(const std::string& name, PorMethod* m) {
  for (PorMethod x : {PorMethod::kRaycast, PorMethod::kVergence, PorMethod::kHybrid})
    if (name == ToString(x)) {
      *m = x;
      return true;
    }
  return false;
}

std::string PorOptions::Check() const {
  if (std::string e = vergence.Check(); !e.empty()) return "vergence." + e;
  if (std::string e = cone.Check(); !e.empty()) return "cone." + e;
  if (!(max_distance_m > 0)) return "max_distance_m: must be > 0";
  if (hybrid_max_hits < 1) return "hybrid_max_hits: must be >= 1";
  return "";
}

namespace {

void Clear(ViewingEvent* e) {
  e->point_of_regard.reset();
  e->object.clear();
  e->uv = Vec2d(kNaN);
  e->local_point = Vec3d(kNaN);
  e->depth_m = e->depth_sigma_m = kNaN;
}

// Whether the hit triangle's material has both sides as surfaces (glTF doubleSided).
bool DoubleSided(const scene::Hit& h, const scene::Scene& s) {
  const scene::Mesh& m = s.meshes[static_cast<std::size_t>(s.nodes[static_cast<std::size_t>(h.node)].mesh)];
  for (const scene::Primitive& p : m.primitives)
    if (h.triangle >= p.first_triangle && h.triangle < p.first_triangle + p.triangle_count)
      return p.material >= 0 && p.material < static_cast<int>(s.materials.size()) &&
             s.materials[static_cast<std::size_t>(p.material)].double_sided;
  return false;
}

void TakeHit(const scene::Hit& h, const scene::Scene& s, const Vec3d& eyes, ViewingEvent* e) {
  e->point_of_regard = h.point;
  e->object = s.nodes[static_cast<std::size_t>(h.node)].name;
  e->uv = Vec2d(h.uv);
  e->local_point = h.local_point;
  e->depth_m = glm::distance(h.point, eyes);
}

}  // namespace

PorSummary LocateEvents(std::vector<ViewingEvent>* events, const SceneView* view, const PorOptions& o) {
  REGARD_CHECK(o.Check().empty());
  REGARD_CHECK(o.method == PorMethod::kVergence || (view && view->scene && view->caster));
  PorSummary sum;
  scene::SceneState state;
  for (ViewingEvent& e : *events) {
    if (!IsLook(e.type)) continue;
    ++sum.events;
    Clear(&e);
    const WorldRays rays = RaysOf(e);
    if (!e.world_from_head) {
      ++sum.no_head_pose;
      e.por_status = PorStatus::kNoHeadPose;
      continue;
    }
    // Vergence in the world frame (methods vergence and hybrid).
    VergenceEstimate v;
    if (o.method != PorMethod::kRaycast) {
      if (rays.left && rays.right)
        v = Vergence(rays.left->origin, rays.left->direction, rays.right->origin, rays.right->direction,
                     o.vergence);
      if (v.ok() && o.correct_depth) {
        const double inv = o.depth_alpha / v.depth_m + o.depth_beta;
        if (inv > 0) {
          const Vec3d mid = 0.5 * (rays.left->origin + rays.right->origin);
          const double z = 1.0 / inv;
          v.point = mid + (v.point - mid) * (z / v.depth_m);
          v.depth_sigma_m *= (z / v.depth_m) * (z / v.depth_m);
          v.depth_m = z;
        } else {
          v.status = DepthStatus::kTooFar;
        }
      }
      if (!v.ok()) ++sum.depth_flagged;
    }
    if (o.method == PorMethod::kVergence) {
      if (!v.ok()) {
        e.por_status = rays.left && rays.right ? PorStatusOf(v.status) : PorStatus::kNeedsBothEyes;
        continue;
      }
      e.point_of_regard = v.point;
      e.depth_m = v.depth_m;
      e.depth_sigma_m = v.depth_sigma_m;
      e.por_status = PorStatus::kVergence;
      ++sum.located;
      continue;
    }
    const std::optional<scene::Ray>& ray = o.eye == RayEye::kLeft    ? rays.left
                                           : o.eye == RayEye::kRight ? rays.right
                                                                     : rays.cyclopean;
    if (!ray) {
      e.por_status = PorStatus::kNoGazeRay;
      continue;
    }
    if (view->motion) {
      scene::Evaluate(*view->scene, *view->motion, e.start + e.duration / 2, &state);
      view->caster->Update(state);
    }
    const Vec3d eyes = rays.left && rays.right ? 0.5 * (rays.left->origin + rays.right->origin) : ray->origin;
    scene::Hit hit;
    if (o.method == PorMethod::kHybrid && v.ok()) {
      // Among the surfaces along the ray, the one nearest the vergence depth (in units of its σ,
      // which only matters as a tie-break here: the nearest in metres is the nearest in σ).
      const std::vector<scene::Hit> all = view->caster->CastAll(*ray, o.hybrid_max_hits, o.max_distance_m);
      double best = std::numeric_limits<double>::infinity();
      for (const scene::Hit& h : all) {
        if (h.back_face && !DoubleSided(h, *view->scene)) continue;  // where a ray leaves an object
        const double miss = std::abs(glm::distance(h.point, eyes) - v.depth_m);
        if (miss < best) best = miss, hit = h;
      }
    }
    if (!hit.hit()) {
      // The first surface, target or not (a look at a wall is a look at the wall); with a cone, a
      // miss or a non-target hit goes to the target at the smallest angle within the tolerance.
      hit = view->caster->Cast(*ray, o.max_distance_m);
      const bool target =
          hit.hit() && (view->accept.empty() || view->accept[static_cast<std::size_t>(hit.node)]);
      if (o.use_cone && !target) {
        const scene::Hit c = view->caster->CastCone(*ray, o.cone, view->accept, o.max_distance_m);
        if (c.hit()) hit = c;
      }
    }
    if (!hit.hit()) {
      ++sum.no_hit;
      e.por_status = PorStatus::kNoHit;
      continue;
    }
    if (hit.back_face && !DoubleSided(hit, *view->scene)) {
      // The inside of a closed object or the back of a one-sided surface: no place a look can
      // land (the bakers give back faces nothing); most often a head pose inside the geometry, or
      // a model whose winding is turned round. Double-sided materials have no back.
      ++sum.back_face;
      e.por_status = PorStatus::kBackFace;
      continue;
    }
    TakeHit(hit, *view->scene, eyes, &e);
    if (v.ok()) e.depth_sigma_m = v.depth_sigma_m;
    e.por_status = o.method == PorMethod::kHybrid && v.ok() ? PorStatus::kHybrid : PorStatus::kRaycast;
    ++sum.located;
    ++sum.on_object;
  }
  return sum;
}

}  // namespace regard::gaze
