#include "regard/heatmap/bake.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#if REGARD_WITH_GL
#include "gl/baker.h"
#endif
#include "regard/core/files.h"
#include "regard/heatmap/cpu_baker.h"
#include "texel_surface.h"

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
  if (shadow_map_stride < 1 || shadow_map_stride > 64) return "shadow_map_stride: must be in [1, 64]";
  if (!(shadow_map_resolution >= 4 && shadow_map_resolution <= 4096))
    return "shadow_map_resolution: must be in [4, 4096]";
  if (jobs < 0 || jobs > 256) return "jobs: must be in [0 (one per core), 256]";
  return "";
}

AttentionSet& AttentionSet::operator+=(const AttentionSet& o) {
  if (textures.empty()) return *this = o;
  REGARD_CHECK(o.textures.size() == textures.size() || o.textures.empty());
  for (std::size_t i = 0; i < o.textures.size(); ++i) textures[i] += o.textures[i];
  return *this;
}

AttentionSet& AttentionSet::operator+=(AttentionSet&& o) {
  if (&o == this) return *this += static_cast<const AttentionSet&>(o);
  if (textures.empty()) return *this = std::move(o);
  REGARD_CHECK(o.textures.size() == textures.size() || o.textures.empty());
  for (std::size_t i = 0; i < o.textures.size(); ++i) textures[i] += std::move(o.textures[i]);
  return *this;
}

std::uint64_t EstimateBakeBytes(const scene::Scene& scene, const scene::TargetSet& targets,
                                const BakeOptions& options) {
  double bytes = 0;
  std::vector<char> surface(scene.meshes.size(), 0);
  for (const scene::Target& t : targets.targets) {
    const scene::Mesh& mesh = scene.meshes[static_cast<std::size_t>(t.mesh)];
    const int res = options.resolution > 0 ? options.resolution : internal::AutoResolution(mesh, options);
    const double texels = static_cast<double>(res) * res;
    const double share = std::clamp(internal::MeshAreas(mesh, options.uv_set).second, 0.0, 1.0);
    if (!surface[static_cast<std::size_t>(t.mesh)]) {
      surface[static_cast<std::size_t>(t.mesh)] = 1;
      bytes += 28.0 * share * texels;
    }
    bytes += 8.0 * share * texels + 5.0 * texels;
  }
  return static_cast<std::uint64_t>(std::min(bytes, 1.8e19));
}

std::uint64_t AvailableMemoryBytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  std::uint64_t limit = pages > 0 && page > 0
                            ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page)
                            : std::numeric_limits<std::uint64_t>::max();
  struct rlimit as {};
  if (::getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY)
    limit = std::min<std::uint64_t>(limit, as.rlim_cur);
  return limit;
}

std::uint64_t AllowedBakeBytes(const BakeOptions& options) {
  return options.max_memory_bytes > 0 ? options.max_memory_bytes : AvailableMemoryBytes();
}

const char* ToString(Visibility v) {
  switch (v) {
    case Visibility::kExact:
      return "exact";
    case Visibility::kShadowMap:
      return "shadowmap";
    case Visibility::kNone:
      return "none";
  }
  return "?";
}

const char* ToString(Backend b) {
  switch (b) {
    case Backend::kCpu:
      return "cpu";
    case Backend::kGl:
      return "gl";
    case Backend::kAuto:
      return "auto";
  }
  return "?";
}

std::string SettingsText(const BakeOptions& o, Backend backend) {
  std::string s = "backend=";
  s += ToString(backend);
  s += " kernel=";
  s += o.model.kernel == Kernel::kCone ? "cone" : "gaussian";
  s += " theta_deg=" + ExactText(o.model.theta_deg) + " cutoff_sigmas=" + ExactText(o.model.cutoff_sigmas);
  s += " along_depth=" + std::to_string(o.model.along_depth);
  s += " visibility=";
  s += ToString(o.visibility);
  s += " shadow_map_resolution=" + std::to_string(o.shadow_map_resolution);
  s += " shadow_map_stride=" + std::to_string(o.shadow_map_stride);
  s += " resolution=" + std::to_string(o.resolution) + " near_m=" + ExactText(o.near_m);
  s += " max_resolution=" + std::to_string(o.max_resolution) + " uv_set=" + std::to_string(o.uv_set);
  s += " whole_uv_space=" + std::to_string(o.whole_uv_space);
  return s;
}

bool ParseBackend(const std::string& s, Backend* out) {
  for (Backend b : {Backend::kCpu, Backend::kGl, Backend::kAuto})
    if (s == ToString(b)) return *out = b, true;
  return false;
}

Result<std::unique_ptr<Baker>> MakeBaker(Backend backend, const scene::Scene& scene,
                                         const scene::TargetSet& targets, scene::RayCaster* caster,
                                         const scene::Motion* motion, const BakeOptions& options,
                                         std::string* note) {
  const std::uint64_t need = EstimateBakeBytes(scene, targets, options), have = AllowedBakeBytes(options);
  if (need > have) {
    auto gb = [](std::uint64_t b) {
      char text[32];
      std::snprintf(text, sizeof text, "%.1f GB", static_cast<double>(b) / 1e9);
      return std::string(text);
    };
    return InvalidArgument("bake: " + std::to_string(targets.targets.size()) + " target(s) at " +
                           (options.resolution > 0 ? std::to_string(options.resolution) + "²"
                                                   : "the automatic resolution (at most " +
                                                         std::to_string(options.max_resolution) + "²)") +
                           " need about " + gb(need) + ", more than the " + gb(have) +
                           (options.max_memory_bytes > 0 ? " allowed" : " this machine has") +
                           "; lower the resolution (or max_resolution), bake fewer targets at once, or allow "
                           "more memory");
  }
  auto cpu = [&]() -> Result<std::unique_ptr<Baker>> {
    REGARD_ASSIGN_OR_RETURN(CpuBaker b, CpuBaker::Create(scene, targets, caster, motion, options));
    return std::unique_ptr<Baker>(std::make_unique<CpuBaker>(std::move(b)));
  };
  if (backend == Backend::kCpu) return cpu();
#if REGARD_WITH_GL
  auto gl = gl::MakeGlBaker(scene, targets, motion, options);
  if (gl.ok() || backend == Backend::kGl) {
    if (gl.ok() && note) *note = "baking on " + (*gl)->backend();
    return gl;
  }
  if (note) *note = "baking on the cpu: " + gl.status().message();
#else
  if (backend == Backend::kGl)
    return Unsupported("this build has no gl baker (built with -DREGARD_WITH_GL=OFF)");
  if (note) *note = "baking on the cpu: this build has no gl baker";
#endif
  return cpu();
}

bool ParseKernel(const std::string& name, Kernel* out) {
  if (name != "gaussian" && name != "cone") return false;
  *out = name == "cone" ? Kernel::kCone : Kernel::kGaussian3d;
  return true;
}

bool ParseVisibility(const std::string& s, Visibility* out) {
  for (Visibility v : {Visibility::kExact, Visibility::kShadowMap, Visibility::kNone})
    if (s == ToString(v)) return *out = v, true;
  return false;
}

BakeStats& BakeStats::operator+=(const BakeStats& o) {
  events += o.events, baked += o.baked, texel_updates += o.texel_updates;
  visibility_rays += o.visibility_rays, shadow_maps += o.shadow_maps, exact_fallbacks += o.exact_fallbacks;
  blocks_whole += o.blocks_whole, blocks_per_texel += o.blocks_per_texel, shadow_rays += o.shadow_rays;
  return *this;
}

}  // namespace regard::heatmap
