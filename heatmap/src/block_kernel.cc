// The shared templates are always inlined, so no vector ever crosses a call: the warning about
// the ABI of 32-byte vectors in builds without AVX does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

#include "block_kernel.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace regard::heatmap::internal {
namespace {

int WeightsPortable(const float* x, const float* y, const float* z, const Gaussian& g, float* w) {
  int in = 0;
  for (int i = 0; i < kBlockTexels; ++i) {
    const float r2 = Radius2(g, x[i] - g.px, y[i] - g.py, z[i] - g.pz);
    const bool inside = r2 <= g.cut2;
    w[i] = inside ? ExpNeg(r2 * g.inv2s2) : 0.0f;
    in += inside;
  }
  return in;
}

void AddScaledPortable(const float* w, double scale, double* out) {
  for (int i = 0; i < kBlockTexels; ++i) out[i] += scale * static_cast<double>(w[i]);
}

void ShadowLookupsPortable(const float* x, const float* y, const float* z, const float* nx, const float* ny,
                           const float* nz, const ShadowEye& m, std::int32_t* pixel, float* r, float* bias) {
  for (int i = 0; i < kBlockTexels; ++i)
    pixel[i] = ShadowPoint(m, x[i], y[i], z[i], nx[i], ny[i], nz[i], &r[i], &bias[i]);
}

#if defined(__x86_64__)
using V8f = float __attribute__((vector_size(32)));
using V8i = std::int32_t __attribute__((vector_size(32)));
using V4d = double __attribute__((vector_size(32)));

__attribute__((target("avx2,fma"), always_inline)) inline V8f Load8(const float* p) {
  V8f v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// ExpNeg on eight values.
__attribute__((target("avx2,fma"), always_inline)) inline V8f ExpNeg8(V8f t) {
  const V8f x = -(t < kMaxT ? t : kMaxT);
  const V8f y = x * kLog2e + 0.5f;
  V8i n = __builtin_convertvector(y, V8i);   // toward zero
  n += __builtin_convertvector(n, V8f) > y;  // −1 where that rounded up: the floor
  const V8f nf = __builtin_convertvector(n, V8f);
  const V8f e = ExpSmall(x - nf * kLn2Hi - nf * kLn2Lo);
  return e * reinterpret_cast<V8f>((n + 127) << 23);
}

__attribute__((target("avx2,fma"))) int WeightsAvx2(const float* x, const float* y, const float* z,
                                                    const Gaussian& g, float* w) {
  V8i in = {};
  for (int i = 0; i < kBlockTexels; i += 8) {
    const V8f r2 = Radius2(g, Load8(x + i) - g.px, Load8(y + i) - g.py, Load8(z + i) - g.pz);
    const V8i inside = r2 <= g.cut2;  // −1 or 0
    const V8f v = inside ? ExpNeg8(r2 * g.inv2s2) : V8f{};
    std::memcpy(w + i, &v, sizeof v);
    in -= inside;
  }
  int count = 0;
  for (int k = 0; k < 8; ++k) count += in[k];
  return count;
}

// Toward zero (out of range or NaN: the least int), then clamped to [0, hi].
__attribute__((target("avx2,fma"), always_inline)) inline V8i ClampedPixel(V8f v, std::int32_t hi) {
  const auto k = reinterpret_cast<V8i>(_mm256_cvttps_epi32(reinterpret_cast<__m256>(v)));
  const V8i lo = k < 0 ? V8i{} : k;
  return lo > hi ? V8i{} + hi : lo;
}

__attribute__((target("avx2,fma"))) void ShadowLookupsAvx2(const float* x, const float* y, const float* z,
                                                           const float* nx, const float* ny, const float* nz,
                                                           const ShadowEye& m, std::int32_t* pixel, float* r,
                                                           float* bias) {
  // ShadowPoint, eight points a step.
  for (int i = 0; i < kBlockTexels; i += 8) {
    const V8f px = Load8(x + i), py = Load8(y + i), pz = Load8(z + i);
    const V8f facing = m.flip * (Load8(nx + i) * (m.e[0] - px) + Load8(ny + i) * (m.e[1] - py) +
                                 Load8(nz + i) * (m.e[2] - pz));
    const V8f qx = m.b[0] * px + m.b[1] * py + m.b[2] * pz + m.c[0];
    const V8f qy = m.b[3] * px + m.b[4] * py + m.b[5] * pz + m.c[1];
    const V8f qz = m.b[6] * px + m.b[7] * py + m.b[8] * pz + m.c[2];
    const V8f to_px = m.to_px / (qz > 1e-30f ? qz : V8f{} + 1e-30f);
    const V8i pi = ClampedPixel(qx * to_px + m.half_n, m.n - 1),
              pj = ClampedPixel(qy * to_px + m.half_n, m.n - 1);
    const V8f d2 = qx * qx + qy * qy + qz * qz;
    const V8f ri = reinterpret_cast<V8f>(_mm256_sqrt_ps(reinterpret_cast<__m256>(d2)));
    const V8f fa = facing * m.scale, floor_a = 0.03f * ri;
    const V8f a = fa > floor_a ? fa : floor_a;
    const V8f slant = (d2 - a * a) / (a * ri);
    const V8f bi = ri * (1e-4f + m.footprint * (0.5f + slant));
    const V8i p = (facing > 0.0f) & (qz > 0.0f) ? pj * m.n + pi : V8i{} - 1;
    std::memcpy(pixel + i, &p, sizeof p);
    std::memcpy(r + i, &ri, sizeof ri);
    std::memcpy(bias + i, &bi, sizeof bi);
  }
}

__attribute__((target("avx2,fma"))) void AddScaledAvx2(const float* w, double scale, double* out) {
  for (int i = 0; i < kBlockTexels; i += 8) {
    const V8f v = Load8(w + i);
    V4d lo, hi;
    std::memcpy(&lo, out + i, sizeof lo);
    std::memcpy(&hi, out + i + 4, sizeof hi);
    lo += scale * __builtin_convertvector(__builtin_shufflevector(v, v, 0, 1, 2, 3), V4d);
    hi += scale * __builtin_convertvector(__builtin_shufflevector(v, v, 4, 5, 6, 7), V4d);
    std::memcpy(out + i, &lo, sizeof lo);
    std::memcpy(out + i + 4, &hi, sizeof hi);
  }
}
#endif

}  // namespace

Isa BestIsa() {
#if defined(__x86_64__)
  static const Isa best =
      __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") ? Isa::kAvx2 : Isa::kPortable;
  return best;
#else
  return Isa::kPortable;
#endif
}

const char* ToString(Isa isa) { return isa == Isa::kAvx2 ? "avx2" : "portable"; }

int GaussianWeights(const float* x, const float* y, const float* z, const Gaussian& g, float* w, Isa isa) {
#if defined(__x86_64__)
  if (isa == Isa::kAvx2) return WeightsAvx2(x, y, z, g, w);
#endif
  return WeightsPortable(x, y, z, g, w);
}

void ShadowLookups(const float* x, const float* y, const float* z, const float* nx, const float* ny,
                   const float* nz, const ShadowEye& m, std::int32_t* pixel, float* r, float* bias, Isa isa) {
#if defined(__x86_64__)
  if (isa == Isa::kAvx2) return ShadowLookupsAvx2(x, y, z, nx, ny, nz, m, pixel, r, bias);
#endif
  ShadowLookupsPortable(x, y, z, nx, ny, nz, m, pixel, r, bias);
}

void AddScaled(const float* w, double scale, double* out, Isa isa) {
#if defined(__x86_64__)
  if (isa == Isa::kAvx2) return AddScaledAvx2(w, scale, out);
#endif
  AddScaledPortable(w, scale, out);
}

}  // namespace regard::heatmap::internal
