#include "block_sight.h"

#include <algorithm>
#include <cmath>

namespace regard::heatmap::internal {

NodeEvent InNodeFrame(const internal::EventKernel& ek, const scene::Mat4d& w, const EventSight& sight,
                      scene::RayCaster* caster) {
  NodeEvent v;
  v.ek = &ek;
  v.world_from_node = &w;
  v.lin = glm::dmat3(w);
  v.vis = sight.vis;
  v.caster = caster;
  v.n_eyes = ek.n_eyes;
  const glm::dmat4 inv = glm::inverse(w);
  const double det = glm::determinant(v.lin);
  const double scale = std::cbrt(std::abs(det));
  const double flip = det < 0 ? -1.0 : 1.0;
  v.p = Vec3d(inv * glm::dvec4(ek.p, 1.0));
  Vec3d el[2] = {Vec3d(0.0), Vec3d(0.0)};
  for (int j = 0; j < ek.n_eyes; ++j) el[j] = Vec3d(inv * glm::dvec4(ek.eyes[j], 1.0));
  v.G = glm::transpose(v.lin) * v.lin;
  const glm::dmat3& G = v.G;
  v.uniform = std::abs(G[0][1]) + std::abs(G[0][2]) + std::abs(G[1][2]) < 1e-12 * scale * scale &&
              std::abs(G[0][0] - G[1][1]) + std::abs(G[0][0] - G[2][2]) < 1e-12 * scale * scale;
  const glm::dmat3 inv3(inv);
  const double frob =
      std::sqrt(glm::dot(inv3[0], inv3[0]) + glm::dot(inv3[1], inv3[1]) + glm::dot(inv3[2], inv3[2]));
  v.local_reach = v.uniform ? ek.reach / scale : ek.reach * frob;
  for (int j = 0; j < ek.n_eyes; ++j) {
    internal::ShadowEye& se = v.em[j].s;
    se.e[0] = static_cast<float>(el[j].x), se.e[1] = static_cast<float>(el[j].y),
    se.e[2] = static_cast<float>(el[j].z);
    se.flip = static_cast<float>(flip), se.scale = static_cast<float>(scale);
    if (sight.vis != Visibility::kShadowMap) continue;
    // The map frame from the node's frame: q = B x + c, in float for the texel loop.
    internal::DepthMap& m = sight.maps[j];
    const glm::dmat3 R = glm::transpose(glm::dmat3(m.right, m.up, m.axis));
    const glm::dmat3 B = R * v.lin;
    const Vec3d c = R * (Vec3d(w[3]) - m.eye);
    const glm::dmat3 NB = glm::transpose(glm::inverse(B));
    for (int r = 0; r < 3; ++r) {
      for (int col = 0; col < 3; ++col) {
        se.b[3 * r + col] = static_cast<float>(B[col][r]);
        v.em[j].nb[3 * r + col] = static_cast<float>(NB[col][r]);
      }
      se.c[r] = static_cast<float>(c[r]);
    }
    se.to_px = static_cast<float>(0.5 * m.n / m.tan_half);
    se.half_n = 0.5f * static_cast<float>(m.n);
    se.footprint = static_cast<float>(2 * m.tan_half / m.n);
    se.n = m.n;
    v.em[j].map = &m;
  }
  v.flip = static_cast<float>(flip);
  v.eyes[0] = Vec3f(el[0]), v.eyes[1] = Vec3f(el[1]);
  return v;
}

bool Unoccluded(internal::DepthMap& m, const internal::ShadowEye& e, const float* N,
                const TexelSurface::Block& b, internal::Isa isa) {
  const float *B = e.b, *C = e.c;
  const Vec3f& x = b.centre;
  const float qx = B[0] * x.x + B[1] * x.y + B[2] * x.z + C[0];
  const float qy = B[3] * x.x + B[4] * x.y + B[5] * x.z + C[1];
  const float qz = B[6] * x.x + B[7] * x.y + B[8] * x.z + C[2];
  const float r = b.radius;
  if (!(qz > 2 * r)) return false;
  // One division a block: the map's own factors are the eye's (to_px and its inverse, per_px).
  const float to_px = e.to_px, per_px = e.footprint, half = e.half_n;
  const float over_z = to_px / qz, u = qx * over_z + half, v = qy * over_z + half;
  // The sphere's image radius in pixels, r · to_px / (qz − r), from above: 1 / (1 − t) ≤ 1 + 2t
  // for t = r / qz ≤ 1/2.
  const float disc = r * over_z * (1 + 2 * r * over_z * per_px);
  // The range of pixels whose centres can lie within `disc` of (u, v), rounded by conversion
  // toward zero after clamping to [−1, n] (so that a block far off the map cannot overflow an int).
  auto ceil_in = [&](float t) {
    t = std::clamp(t, -1.0f, static_cast<float>(m.n));
    const auto k = static_cast<int>(t);
    return k + (static_cast<float>(k) < t);
  };
  auto floor_in = [&](float t) {
    t = std::clamp(t, -1.0f, static_cast<float>(m.n));
    const auto k = static_cast<int>(t);
    return k - (static_cast<float>(k) > t);
  };
  const int i0 = std::max(0, ceil_in(u - disc - 0.5f)), i1 = std::min(m.n - 1, floor_in(u + disc - 0.5f));
  const int j0 = std::max(0, ceil_in(v - disc - 0.5f)), j1 = std::min(m.n - 1, floor_in(v + disc - 0.5f));
  if (i1 < i0 || j1 < j0 || i1 - i0 > 16 || j1 - j0 > 16) return false;
  const float dist = std::sqrt(qx * qx + qy * qy + qz * qz);
  const float centre_ok = dist - 2 * r;
  // The pixels within the disc that are nearer than the centre allows or not worked out yet, in
  // row-major order: each is worked out (in that order, so that a failing block casts no more
  // than before) and, if nearer, held against the block's own depth along its ray.
  std::int32_t near_px[17 * 17];
  int listed = 0;
  if (!internal::DiscPixels(m.depths(), m.n, i0, i1, j0, j1, u, v, disc * disc, centre_ok, near_px, &listed,
                            isa))
    return false;
  // The plane across the block's mean normal, worked out for the first pixel that needs it.
  const bool flat = b.cos_spread >= 0.95f;
  float nx = 0, ny = 0, nz = 0, plane = 0;
  bool have_plane = false;
  for (int k = 0; k < listed; ++k) {
    const std::int32_t px = near_px[k];
    const float depth = m.AtPixel(px);
    if (depth >= centre_ok) continue;  // no nearer than the centre allows
    if (!flat) return false;
    if (!have_plane) {
      const Vec3f& a = b.axis;
      nx = N[0] * a.x + N[1] * a.y + N[2] * a.z, ny = N[3] * a.x + N[4] * a.y + N[5] * a.z,
      nz = N[6] * a.x + N[7] * a.y + N[8] * a.z;
      plane = nx * qx + ny * qy + nz * qz;  // n · q_c: the plane is n · q = plane
      have_plane = true;
    }
    // The pixel's ray q = t · (s, w, 1) / |(s, w, 1)|.
    const float s = (static_cast<float>(px % m.n) + 0.5f - half) * per_px,
                w = (static_cast<float>(px / m.n) + 0.5f - half) * per_px;
    const float along = nx * s + ny * w + nz;
    const float len = std::sqrt(s * s + w * w + 1);
    float own = std::abs(along) * (dist + r) * len > std::abs(plane) ? plane / along * len : dist + r;
    own = std::clamp(own, dist - 8 * r, dist + r);
    if (depth < own - 2 * r) return false;
  }
  return true;
}

std::uint64_t SeenTexels(const NodeEvent& v, const TexelSurface& surf, const TexelSurface::Block& block,
                         const Facing facing[2], std::uint64_t inside, bool block_tests, internal::Isa isa,
                         bool* whole, BakeStats* stats) {
  bool all_seen = false;
  int facing_seen = -1;
  if (v.vis == Visibility::kNone)
    for (int j = 0; j < v.n_eyes; ++j) all_seen = all_seen || facing[j] == Facing::kTowardAll;
  if (v.vis == Visibility::kShadowMap && block_tests)
    for (int j = 0; j < v.n_eyes && !all_seen; ++j) {
      if (facing[j] == Facing::kAwayAll || (facing[j] == Facing::kMixed && facing_seen >= 0)) continue;
      if (!Unoccluded(*v.em[j].map, v.em[j].s, v.em[j].nb, block, isa)) continue;
      if (facing[j] == Facing::kTowardAll)
        all_seen = true;
      else
        facing_seen = j;
    }
  *whole = all_seen;
  if (all_seen) return inside;
  std::uint64_t unseen = inside, seen = 0;
  const std::size_t f = block.first;
  if (v.vis != Visibility::kShadowMap) {
    for (std::uint64_t left = unseen; left; left &= left - 1)
      if (SeenTexel(v, surf, f + static_cast<std::size_t>(__builtin_ctzll(left)), stats))
        seen |= left & -left;
    return seen;
  }
  alignas(64) std::int32_t lookup_pixel[internal::kBlockTexels];
  alignas(64) float lookup_r[internal::kBlockTexels], lookup_bias[internal::kBlockTexels];
  for (int j = 0; j < v.n_eyes && unseen; ++j) {
    if (facing[j] == Facing::kAwayAll) continue;
    const internal::ShadowEye& m = v.em[j].s;
    if (j == facing_seen) {
      seen |= unseen & internal::FacingMask(&surf.px[f], &surf.py[f], &surf.pz[f], &surf.nx[f], &surf.ny[f],
                                            &surf.nz[f], m, isa);
      unseen &= ~seen;
      continue;
    }
    internal::ShadowLookups(&surf.px[f], &surf.py[f], &surf.pz[f], &surf.nx[f], &surf.ny[f], &surf.nz[f], m,
                            lookup_pixel, lookup_r, lookup_bias, isa);
    for (std::uint64_t left = unseen; left; left &= left - 1) {
      const int q = __builtin_ctzll(left);
      const std::int32_t px = lookup_pixel[q];
      if (px >= 0 && !(lookup_r[q] > v.em[j].map->AtPixel(px) + lookup_bias[q])) seen |= left & -left;
    }
    unseen &= ~seen;
  }
  return seen;
}
internal::Gaussian GaussianOf(const NodeEvent& v, const AttentionModel& model) {
  const internal::EventKernel& ek = *v.ek;
  const double k = model.cutoff_sigmas;
  // The line of sight in the node's frame: Δ_world · g = Δ_local · (linᵀ g).
  const Vec3d hl = glm::transpose(v.lin) * ek.gaze;
  const glm::dmat3& G = v.G;
  internal::Gaussian g;
  g.px = static_cast<float>(v.p.x), g.py = static_cast<float>(v.p.y), g.pz = static_cast<float>(v.p.z);
  g.gxx = static_cast<float>(G[0][0]), g.gyy = static_cast<float>(G[1][1]),
  g.gzz = static_cast<float>(G[2][2]), g.gxy = static_cast<float>(2 * G[0][1]),
  g.gxz = static_cast<float>(2 * G[0][2]), g.gyz = static_cast<float>(2 * G[1][2]);
  g.hx = static_cast<float>(hl.x), g.hy = static_cast<float>(hl.y), g.hz = static_cast<float>(hl.z);
  g.coef = static_cast<float>(ek.along_coef);
  g.cut2 = static_cast<float>(k * k * ek.sigma * ek.sigma);
  g.inv2s2 = static_cast<float>(1.0 / (2 * ek.sigma * ek.sigma));
  g.round = v.uniform && ek.along_coef == 0;
  return g;
}

}  // namespace regard::heatmap::internal
