#include "regard/heatmap/bake.h"

#include <algorithm>
#include <cmath>

#include "regard/scene/uv_raster.h"

namespace regard::heatmap {

std::string AttentionModel::Check() const {
  if (!(theta_deg > 0 && theta_deg < 45)) return "theta_deg: must be in (0, 45)";
  if (!(cutoff_sigmas > 0)) return "cutoff_sigmas: must be > 0";
  return "";
}

double AttentionModel::DroppedMass() const { return std::exp(-cutoff_sigmas * cutoff_sigmas / 2); }

std::string BakeOptions::Check() const {
  if (std::string e = model.Check(); !e.empty()) return "model." + e;
  if (!(resolution >= 0 && resolution <= 16384)) return "resolution: must be in [0 (automatic), 16384]";
  if (!(near_m > 0)) return "near_m: must be > 0";
  if (!(max_resolution >= 16 && max_resolution <= 16384)) return "max_resolution: must be in [16, 16384]";
  if (uv_set != 0 && uv_set != 1) return "uv_set: must be 0 or 1";
  return "";
}

AttentionSet& AttentionSet::operator+=(const AttentionSet& o) {
  if (textures.empty()) return *this = o;
  REGARD_CHECK(o.textures.size() == textures.size() || o.textures.empty());
  for (std::size_t i = 0; i < o.textures.size(); ++i) textures[i] += o.textures[i];
  return *this;
}

int AutoResolution(const scene::Mesh& m, const BakeOptions& o) {
  const std::vector<Vec2f>& uv = m.uv[o.uv_set];
  double area = 0, uv_area = 0;
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const std::uint32_t* i = &m.indices[3 * t];
    area += 0.5 * glm::length(glm::cross(Vec3d(m.positions[i[1]]) - Vec3d(m.positions[i[0]]),
                                         Vec3d(m.positions[i[2]]) - Vec3d(m.positions[i[0]])));
    if (!uv.empty())
      uv_area +=
          0.5 * std::abs(scene::Cross2(Vec2d(uv[i[1]]) - Vec2d(uv[i[0]]), Vec2d(uv[i[2]]) - Vec2d(uv[i[0]])));
  }
  uv_area = std::clamp(uv_area, 1e-6, 1.0);
  const double texel = 0.5 * o.near_m * std::tan(DegToRad(o.model.theta_deg));
  const double need = std::sqrt(area / uv_area) / texel;
  int res = 16;
  while (res < o.max_resolution && res < need) res *= 2;
  return std::min(res, o.max_resolution);
}

TexelSurface BuildTexelSurface(const scene::Mesh& m, int res, int uv_set) {
  TexelSurface s;
  s.resolution = res;
  const std::vector<Vec2f>& uv = m.uv[uv_set];
  if (uv.empty()) return s;
  std::vector<char> taken(static_cast<std::size_t>(res) * res, 0);
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const std::uint32_t* i = &m.indices[3 * t];
    if (!IsFinite(uv[i[0]]) || !IsFinite(uv[i[1]]) || !IsFinite(uv[i[2]])) continue;
    const Vec3d p0(m.positions[i[0]]), p1(m.positions[i[1]]), p2(m.positions[i[2]]);
    const Vec3d n = glm::cross(p1 - p0, p2 - p0);
    if (!(glm::length(n) > 0)) continue;
    const Vec3f normal(glm::normalize(n));
    const double r = res;
    scene::RasterizeTriangle(Vec2d(uv[i[0]]) * r, Vec2d(uv[i[1]]) * r, Vec2d(uv[i[2]]) * r, res,
                             [&](int x, int y, const Vec3d& w) {
                               const std::size_t k = static_cast<std::size_t>(y) * res + x;
                               if (taken[k]) return;
                               taken[k] = 1;
                               s.texel.push_back(static_cast<std::int32_t>(k));
                               s.point.push_back(Vec3f(w.x * p0 + w.y * p1 + w.z * p2));
                               s.normal.push_back(normal);
                             });
  }
  if (s.point.empty()) return s;
  Vec3d lo(s.point[0]), hi(s.point[0]);
  for (const Vec3f& p : s.point) lo = glm::min(lo, Vec3d(p)), hi = glm::max(hi, Vec3d(p));
  // About four points a cell.
  const Vec3d ext = glm::max(hi - lo, Vec3d(1e-9));
  const double volume_cells = static_cast<double>(s.point.size()) / 4.0;
  double cell = std::cbrt(ext.x * ext.y * ext.z / volume_cells);
  cell = std::max({cell, ext.x / 512, ext.y / 512, ext.z / 512, 1e-9});
  s.cell = cell;
  s.grid_origin = lo;
  s.nx = std::max(1, static_cast<int>(std::ceil(ext.x / cell)));
  s.ny = std::max(1, static_cast<int>(std::ceil(ext.y / cell)));
  s.nz = std::max(1, static_cast<int>(std::ceil(ext.z / cell)));
  const std::size_t cells = static_cast<std::size_t>(s.nx) * s.ny * s.nz;
  std::vector<std::int32_t> cell_of(s.point.size());
  s.cell_start.assign(cells + 1, 0);
  for (std::size_t p = 0; p < s.point.size(); ++p) {
    const Vec3d q = (Vec3d(s.point[p]) - lo) / cell;
    const int i = std::min(s.nx - 1, static_cast<int>(q.x)), j = std::min(s.ny - 1, static_cast<int>(q.y)),
              k = std::min(s.nz - 1, static_cast<int>(q.z));
    cell_of[p] = static_cast<std::int32_t>((static_cast<std::size_t>(k) * s.ny + j) * s.nx + i);
    ++s.cell_start[static_cast<std::size_t>(cell_of[p]) + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) s.cell_start[c + 1] += s.cell_start[c];
  s.order.resize(s.point.size());
  std::vector<std::int32_t> fill(s.cell_start.begin(), s.cell_start.end() - 1);
  for (std::size_t p = 0; p < s.point.size(); ++p)
    s.order[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of[p])]++)] =
        static_cast<std::int32_t>(p);
  return s;
}

Result<CpuBaker> CpuBaker::Create(const scene::Scene& scene, const scene::TargetSet& targets,
                                  scene::RayCaster* caster, const scene::Motion* motion,
                                  const BakeOptions& options) {
  if (std::string e = options.Check(); !e.empty()) return InvalidArgument("bake options: " + e);
  if (!caster && options.visibility == Visibility::kExact)
    return InvalidArgument("bake: exact visibility needs a ray caster");
  CpuBaker b;
  b.scene_ = &scene;
  b.targets_ = &targets;
  b.caster_ = caster;
  b.motion_ = motion;
  b.options_ = options;
  b.surfaces_.resize(scene.meshes.size());
  b.bounds_.resize(scene.meshes.size());
  for (const scene::Target& t : targets.targets) {
    const auto m = static_cast<std::size_t>(t.mesh);
    if (b.surfaces_[m].resolution) continue;
    const int res = options.resolution > 0 ? options.resolution : AutoResolution(scene.meshes[m], options);
    b.surfaces_[m] = BuildTexelSurface(scene.meshes[m], res, options.uv_set);
    const TexelSurface& s = b.surfaces_[m];
    Vec3d c(0.0);
    for (const Vec3f& p : s.point) c += Vec3d(p);
    if (!s.point.empty()) c /= static_cast<double>(s.point.size());
    double r = 0;
    for (const Vec3f& p : s.point) r = std::max(r, glm::distance(Vec3d(p), c));
    b.bounds_[m] = {c, r};
  }
  return b;
}

BakeStats CpuBaker::Bake(const std::vector<ViewingEvent>& events, AttentionSet* out) {
  const std::vector<scene::Target>& targets = targets_->targets;
  if (out->textures.empty()) {
    for (const scene::Target& t : targets) {
      out->names.push_back(t.name);
      out->textures.emplace_back(surfaces_[static_cast<std::size_t>(t.mesh)].resolution);
    }
  }
  BakeStats stats;
  scene::SceneState state = scene::RestState(*scene_);
  if (caster_) caster_->Update(state);
  const AttentionModel& model = options_.model;
  const double tan_theta = std::tan(DegToRad(model.theta_deg));
  const double k = model.cutoff_sigmas;
  for (const ViewingEvent& e : events) {
    if (e.type == EventKind::kSaccade || e.type == EventKind::kBlink || !e.point_of_regard ||
        !e.world_from_head)
      continue;
    ++stats.events;
    const Vec3d p = *e.point_of_regard;
    const double d = e.duration_s();
    // The eyes in the world; without eye origins, the head frame's origin.
    Vec3d eyes[2];
    int n_eyes = 0;
    for (int i = 0; i < 2; ++i)
      if (IsFinite(e.eye_origin[static_cast<std::size_t>(i)]))
        eyes[n_eyes++] = *e.world_from_head * e.eye_origin[static_cast<std::size_t>(i)];
    if (n_eyes == 0) eyes[n_eyes++] = e.world_from_head->translation;
    const Vec3d centre = n_eyes == 2 ? 0.5 * (eyes[0] + eyes[1]) : eyes[0];
    const double dist = glm::distance(p, centre);
    if (!(dist > 0)) continue;
    const double sigma = dist * tan_theta;
    if (motion_) {
      scene::Evaluate(*scene_, *motion_, e.start + e.duration / 2, &state);
      if (caster_) caster_->Update(state);
    }
    const Vec3d gaze = (p - centre) / dist;
    const double cos_cut = std::cos(DegToRad(model.theta_deg * k));
    bool painted = false;
    for (std::size_t ti = 0; ti < targets.size(); ++ti) {
      const scene::Target& target = targets[ti];
      const TexelSurface& surf = surfaces_[static_cast<std::size_t>(target.mesh)];
      const auto& [bc, br] = bounds_[static_cast<std::size_t>(target.mesh)];
      AttentionTexture& tex = out->textures[ti];
      for (int node : target.nodes) {
        const scene::Mat4d& w = state.world_from_node[static_cast<std::size_t>(node)];
        const double lengths[3] = {glm::length(Vec3d(w[0])), glm::length(Vec3d(w[1])),
                                   glm::length(Vec3d(w[2]))};
        const double scale = std::max({lengths[0], lengths[1], lengths[2]});
        const Vec3d wc = Vec3d(w * glm::dvec4(bc, 1.0));
        // Skip a node whose bounding sphere lies outside the kernel's support.
        const bool gaussian = model.kernel == Kernel::kGaussian3d;
        const double reach = k * sigma;
        if (gaussian) {
          if (glm::distance(wc, p) > br * scale + reach) continue;
        } else {
          const Vec3d to_c = wc - centre;
          const double along = glm::dot(to_c, gaze);
          const double off = std::sqrt(std::max(0.0, glm::dot(to_c, to_c) - along * along));
          if (along + br * scale < 0 ||
              off - br * scale > std::max(0.0, along + br * scale) * std::tan(DegToRad(model.theta_deg * k)))
            continue;
        }
        const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(glm::dmat3(w)));
        auto world = [&](std::size_t i) { return Vec3d(w * glm::dvec4(Vec3d(surf.point[i]), 1.0)); };
        // Adds `weight` at texel point i (world position x) if it faces an eye that sees it.
        auto paint = [&](std::size_t i, const Vec3d& x, double weight) {
          const Vec3d n = normal_matrix * Vec3d(surf.normal[i]);
          bool seen = false;
          for (int j = 0; j < n_eyes && !seen; ++j) {
            if (glm::dot(n, eyes[j] - x) <= 0) continue;  // a back face for this eye
            if (options_.visibility == Visibility::kExact) {
              ++stats.visibility_rays;
              if (caster_->Occluded(eyes[j], x)) continue;
            }
            seen = true;
          }
          if (!seen) return;
          const std::int32_t t = surf.texel[i];
          tex.Add(t % surf.resolution, t / surf.resolution, weight);
          ++stats.texel_updates;
          painted = true;
        };
        if (gaussian) {
          const double min_scale = std::min({lengths[0], lengths[1], lengths[2]});
          const Vec3d local = Vec3d(glm::inverse(w) * glm::dvec4(p, 1.0));
          const double inv2s2 = 1.0 / (2 * sigma * sigma);
          surf.ForEachNear(local, reach / min_scale, [&](std::int32_t i) {
            const auto pi = static_cast<std::size_t>(i);
            const Vec3d x = world(pi);
            const double r2 = glm::dot(x - p, x - p);
            if (r2 > reach * reach) return;
            paint(pi, x, d * std::exp(-r2 * inv2s2));
          });
        } else {
          // The angular kernel: every texel within k·θ of the gaze direction, at any depth.
          const double inv2t2 = 1.0 / (2 * DegToRad(model.theta_deg) * DegToRad(model.theta_deg));
          for (std::size_t i = 0; i < surf.point.size(); ++i) {
            const Vec3d x = world(i);
            const Vec3d v = glm::normalize(x - centre);
            if (glm::dot(v, gaze) < cos_cut) continue;
            const double a = AngleBetween(v, gaze);
            paint(i, x, d * std::exp(-a * a * inv2t2));
          }
        }
      }
    }
    stats.baked += painted;
  }
  return stats;
}

}  // namespace regard::heatmap
