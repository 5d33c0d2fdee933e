#include "regard/scene/targets.h"

#include <fnmatch.h>
#include <stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "names.h"
#include "regard/scene/uv_raster.h"

namespace regard::scene {

namespace {

// Some triangle of the mesh spans an area (in its own frame).
bool HasArea(const Mesh& m) {
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const Vec3d a(m.positions[m.indices[3 * t]]), b(m.positions[m.indices[3 * t + 1]]),
        c(m.positions[m.indices[3 * t + 2]]);
    if (glm::length(glm::cross(b - a, c - a)) > 0) return true;
  }
  return false;
}

}  // namespace

Result<TargetSet> SelectTargets(const Scene& scene, const TargetOptions& o) {
  if (o.uv_set != 0 && o.uv_set != 1) return InvalidArgument("targets: uv_set must be 0 or 1");
  TargetSet set;
  set.target_of_node.assign(scene.nodes.size(), -1);
  std::vector<char> matched(o.patterns.size(), 0);
  std::map<int, int> by_mesh;
  std::vector<std::string> no_uv;  // default selection: nodes left out for lack of UVs
  std::vector<std::string> no_area;  // nodes whose every triangle is degenerate
  const std::string uv = "TEXCOORD_" + std::to_string(o.uv_set);
  for (std::size_t i = 0; i < scene.nodes.size(); ++i) {
    const Node& node = scene.nodes[i];
    bool chosen = o.patterns.empty();
    for (std::size_t p = 0; p < o.patterns.size(); ++p)
      if (fnmatch(o.patterns[p].c_str(), node.name.c_str(), 0) == 0) chosen = true, matched[p] = 1;
    if (!chosen) continue;
    const bool explicit_choice = !o.patterns.empty();
    const Mesh* mesh = node.mesh >= 0 ? &scene.meshes[static_cast<std::size_t>(node.mesh)] : nullptr;
    if (!mesh || mesh->triangle_count() == 0) {
      if (explicit_choice && mesh)
        return InvalidArgument(scene.source_file + ": target node '" + node.name + "' has no triangles");
      continue;  // a pattern may match group nodes; they carry no surface
    }
    if (!mesh->HasUv(o.uv_set)) {
      if (explicit_choice)
        return InvalidArgument(
            scene.source_file + ": target node '" + node.name + "' (mesh '" + mesh->name + "') has no " + uv +
            " on every primitive, so it cannot hold an Attention Texture " +
            "(unwrap it, e.g. Blender's Smart UV Project); left out of the targets it still occludes");
      no_uv.push_back("'" + node.name + "'");
      continue;
    }
    if (!HasArea(*mesh)) {
      no_area.push_back("'" + node.name + "'");
      continue;
    }
    int index;
    if (o.share_instances && by_mesh.count(node.mesh)) {
      index = by_mesh[node.mesh];
    } else {
      index = static_cast<int>(set.targets.size());
      set.targets.push_back(Target{o.share_instances ? mesh->name : node.name, node.mesh, {}});
      by_mesh[node.mesh] = index;
    }
    set.targets[static_cast<std::size_t>(index)].nodes.push_back(static_cast<int>(i));
    set.target_of_node[i] = index;
  }
  if (!no_uv.empty())
    set.warnings.push_back(std::to_string(no_uv.size()) + " node(s) have no " + uv + " and are not targets " +
                           "(they still occlude): " + internal::FirstNames(no_uv));
  if (!no_area.empty())
    set.warnings.push_back(std::to_string(no_area.size()) + " node(s) have no surface area (every triangle " +
                           "degenerate), so nothing can be seen on them; not targets: " + internal::FirstNames(no_area));
  for (std::size_t p = 0; p < o.patterns.size(); ++p)
    if (!matched[p]) {
      std::string names;
      int listed = 0;
      for (const Node& n : scene.nodes)
        if (n.mesh >= 0 && listed++ < 8) names += (names.empty() ? "" : ", ") + n.name;
      return InvalidArgument(scene.source_file + ": target pattern '" + o.patterns[p] +
                             "' matches no node (nodes with meshes include: " + names + ")");
    }
  return set;
}

std::string UvCheckOptions::Check() const {
  if (uv_set != 0 && uv_set != 1) return "uv_set: must be 0 or 1";
  if (!(resolution >= 16 && resolution <= 8192)) return "resolution: must be in [16, 8192]";
  if (!(warn_overlap_share >= 0 && warn_overlap_share <= 1)) return "warn_overlap_share: must be in [0, 1]";
  return "";
}

namespace {

// Area of the part of triangle (a, b, c) inside the unit square (Sutherland-Hodgman clipping).
double AreaInsideUnitSquare(const Vec2d& a, const Vec2d& b, const Vec2d& c) {
  std::vector<Vec2d> poly = {a, b, c}, next;
  auto clip = [&](int axis, double bound, bool keep_below) {
    next.clear();
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Vec2d& p = poly[i];
      const Vec2d& q = poly[(i + 1) % poly.size()];
      const bool pin = keep_below ? p[axis] <= bound : p[axis] >= bound;
      const bool qin = keep_below ? q[axis] <= bound : q[axis] >= bound;
      if (pin) next.push_back(p);
      if (pin != qin) next.push_back(p + (q - p) * ((bound - p[axis]) / (q[axis] - p[axis])));
    }
    poly.swap(next);
  };
  clip(0, 0.0, false), clip(0, 1.0, true), clip(1, 0.0, false), clip(1, 1.0, true);
  double area = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2d& p = poly[i];
    const Vec2d& q = poly[(i + 1) % poly.size()];
    area += p.x * q.y - q.x * p.y;
  }
  return std::abs(area) / 2;
}

}  // namespace

UvReport CheckUvs(const Mesh& mesh, const UvCheckOptions& o, std::vector<std::uint8_t>* rgb) {
  REGARD_CHECK(o.Check().empty());
  UvReport r;
  const std::vector<Vec2f>& uv = mesh.uv[o.uv_set];
  const int res = o.resolution;
  std::vector<std::uint16_t> count(static_cast<std::size_t>(res) * res, 0);
  const std::size_t nt = mesh.triangle_count();
  std::vector<double> area(nt);
  auto px = [&](std::uint32_t v) { return Vec2d(uv[v]) * static_cast<double>(res); };
  auto texel = [&](int x, int y) -> std::uint16_t& { return count[static_cast<std::size_t>(y) * res + x]; };
  double outside = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t* i = &mesh.indices[3 * t];
    area[t] = 0.5 * glm::length(glm::cross(Vec3d(mesh.positions[i[1]]) - Vec3d(mesh.positions[i[0]]),
                                           Vec3d(mesh.positions[i[2]]) - Vec3d(mesh.positions[i[0]])));
    r.surface_m2 += area[t];
    if (uv.empty() || !IsFinite(uv[i[0]]) || !IsFinite(uv[i[1]]) || !IsFinite(uv[i[2]])) continue;
    const Vec2d a(uv[i[0]]), b(uv[i[1]]), c(uv[i[2]]);
    const double uv_area = std::abs(Cross2(b - a, c - a)) / 2;
    if (uv_area == 0) {
      ++r.degenerate;
      continue;
    }
    outside += area[t] * (1 - std::min(1.0, AreaInsideUnitSquare(a, b, c) / uv_area));
    RasterizeTriangle(px(i[0]), px(i[1]), px(i[2]), res, [&](int x, int y, const Vec3d&) {
      std::uint16_t& n = texel(x, y);
      if (n < 65535) ++n;
    });
  }
  // Each triangle's share of texels that others cover too (a triangle too small for a texel centre
  // is judged by the texel under its centroid).
  double overlap = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    const std::uint32_t* i = &mesh.indices[3 * t];
    if (uv.empty() || !IsFinite(uv[i[0]]) || !IsFinite(uv[i[1]]) || !IsFinite(uv[i[2]])) continue;
    std::size_t own = 0, shared = 0;
    RasterizeTriangle(px(i[0]), px(i[1]), px(i[2]), res, [&](int x, int y, const Vec3d&) {
      ++own;
      shared += texel(x, y) > 1;
    });
    if (own == 0) {
      const Vec2d c = (px(i[0]) + px(i[1]) + px(i[2])) / 3.0;
      if (!(c.x >= 0 && c.y >= 0 && c.x < res && c.y < res)) continue;  // in double: UVs may be 1e38
      const int x = static_cast<int>(c.x), y = static_cast<int>(c.y);
      own = 1;
      shared = texel(x, y) > 0;  // another triangle covers the texel this one falls in
    }
    overlap += area[t] * static_cast<double>(shared) / static_cast<double>(own);
  }
  if (r.surface_m2 > 0) {
    r.overlap_share = overlap / r.surface_m2;
    r.outside_share = outside / r.surface_m2;
  }
  r.warn = r.overlap_share > o.warn_overlap_share || r.outside_share > 0;
  if (rgb) {
    rgb->assign(static_cast<std::size_t>(res) * res * 3, 0);
    for (int y = 0; y < res; ++y)
      for (int x = 0; x < res; ++x) {
        const std::uint16_t n = texel(x, y);
        std::uint8_t* p = &(*rgb)[(static_cast<std::size_t>(y) * res + x) * 3];
        if (n == 1) p[0] = p[1] = p[2] = 150;
        if (n > 1) p[0] = 230, p[1] = 20, p[2] = 20;
      }
  }
  return r;
}

Status WritePng(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgb) {
  REGARD_CHECK(rgb.size() == static_cast<std::size_t>(width) * height * 3);
  if (!stbi_write_png(path.c_str(), width, height, 3, rgb.data(), width * 3))
    return IoError(path + ": cannot write the PNG image");
  return OkStatus();
}

}  // namespace regard::scene
