#include "regard/heatmap/cpu_baker.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>

#include "block_kernel.h"
#include "block_sight.h"
#include "depth_map.h"
#include "event_kernel.h"
#include "runs.h"
#include "texel_surface.h"

namespace regard::heatmap {

using internal::TexelSurface;

namespace {

using internal::EventSight;
using internal::Facing;
using internal::GaussianOf;
using internal::NodeEvent;

// Sorts events along a Morton (Z-order) curve through their points of regard, on a grid of 1 cm
// cells over their bounding box; stable, so that events in one cell keep their order.
void SpatialOrder(std::vector<const ViewingEvent*>* events) {
  if (events->size() < 2) return;
  Vec3d lo(std::numeric_limits<double>::infinity());
  for (const ViewingEvent* e : *events) lo = glm::min(lo, *e->point_of_regard);
  constexpr double kCell = 0.01;
  constexpr std::uint32_t kMax = (1u << 21) - 1;
  auto spread = [](std::uint64_t v) {  // the 21 bits of v, two zero bits after each
    v &= 0x1FFFFF;
    v = (v | v << 32) & 0x1F00000000FFFFull;
    v = (v | v << 16) & 0x1F0000FF0000FFull;
    v = (v | v << 8) & 0x100F00F00F00F00Full;
    v = (v | v << 4) & 0x10C30C30C30C30C3ull;
    v = (v | v << 2) & 0x1249249249249249ull;
    return v;
  };
  std::vector<std::pair<std::uint64_t, const ViewingEvent*>> keyed;
  keyed.reserve(events->size());
  for (const ViewingEvent* e : *events) {
    const Vec3d q = (*e->point_of_regard - lo) / kCell;
    auto cell = [&](double c) {
      return static_cast<std::uint64_t>(std::min(static_cast<double>(kMax), std::max(0.0, c)));
    };
    keyed.emplace_back(spread(cell(q.x)) | spread(cell(q.y)) << 1 | spread(cell(q.z)) << 2, e);
  }
  std::stable_sort(keyed.begin(), keyed.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t i = 0; i < keyed.size(); ++i) (*events)[i] = keyed[i].second;
}

// Each target node's bounding sphere in the world, target by target: once for a static scene,
// again for each event of a moving one.
struct NodeSpheres {
  struct Sphere {
    Vec3d centre;
    double radius;
  };
  std::vector<Sphere> spheres;
  std::vector<std::size_t> first;  // first[t]: the first of target t's nodes
  void Place(const std::vector<scene::Target>& targets, const std::vector<std::pair<Vec3d, double>>& bounds,
             const scene::SceneState& state) {
    spheres.clear();
    first.resize(targets.size());
    for (std::size_t ti = 0; ti < targets.size(); ++ti) {
      first[ti] = spheres.size();
      const auto& [bc, br] = bounds[static_cast<std::size_t>(targets[ti].mesh)];
      for (int node : targets[ti].nodes) {
        const scene::Mat4d& w = state.world_from_node[static_cast<std::size_t>(node)];
        const glm::dmat3 lin(w);
        spheres.push_back({Vec3d(w * glm::dvec4(bc, 1.0)),
                           br * std::max({glm::length(lin[0]), glm::length(lin[1]), glm::length(lin[2])})});
      }
    }
  }
  const Sphere& Of(std::size_t target, std::size_t node) const { return spheres[first[target] + node]; }
};

// Whether the kernel's support can reach a node's bounding sphere: within reach of the point of
// regard (the Gaussian), or within the cone of k · θ about the line of sight (the angular kernel).
bool InReach(const internal::EventKernel& ek, const AttentionModel& model, const NodeSpheres::Sphere& s) {
  if (model.kernel == Kernel::kGaussian3d) return !(glm::distance(s.centre, ek.p) > s.radius + ek.reach);
  const Vec3d to_c = s.centre - ek.centre;
  const double along = glm::dot(to_c, ek.gaze);
  const double off = std::sqrt(std::max(0.0, glm::dot(to_c, to_c) - along * along));
  return !(along + s.radius < 0 ||
           off - s.radius >
               std::max(0.0, along + s.radius) * std::tan(DegToRad(model.theta_deg * model.cutoff_sigmas)));
}

// The 3D Gaussian's step on one node: the tiles and blocks within the support (all of them over
// the whole UV space), those turned away from every eye settled whole, the weights of each block,
// the texels an eye sees (SeenTexels), and duration × weight added to the texture's block with
// one vector add. Returns whether any texel was painted.
bool BakeGaussian(const NodeEvent& v, const TexelSurface& surf, const BakeOptions& options, double duration,
                  internal::Isa isa, AttentionTexture* tex, BakeStats* stats) {
  const internal::Gaussian g = GaussianOf(v, options.model);
  const bool block_tests = !options.whole_uv_space;
  const auto rl = static_cast<float>(v.local_reach);
  auto near = [&](const Vec3f& c, float radius) {
    const float dx = c.x - g.px, dy = c.y - g.py, dz = c.z - g.pz, r = radius + rl;
    return dx * dx + dy * dy + dz * dz <= r * r;
  };
  bool painted = false;
  alignas(64) float weights[internal::kBlockTexels];
  for (const TexelSurface::Tile& tile : surf.tiles) {
    if (block_tests && !near(tile.centre, tile.radius)) continue;
    // A tile turned away from every eye is settled whole (its blocks within reach counted as
    // such); one that faces an eye all over settles that eye's facing for its blocks.
    Facing tile_facing[2] = {Facing::kMixed, Facing::kMixed};
    if (block_tests) {
      bool all_back = true;
      for (int j = 0; j < v.n_eyes; ++j)
        all_back = (tile_facing[j] = FacingOf(tile, v.eyes[j], v.flip)) == Facing::kAwayAll && all_back;
      if (all_back) {
        for (std::uint32_t bi = tile.first_block; bi < tile.block_end; ++bi)
          stats->blocks_whole += near(surf.blocks[bi].centre, surf.blocks[bi].radius);
        continue;
      }
    }
    for (std::uint32_t bi = tile.first_block; bi < tile.block_end; ++bi) {
      const TexelSurface::Block& block = surf.blocks[bi];
      Facing facing[2] = {Facing::kMixed, Facing::kMixed};
      if (block_tests) {
        if (!near(block.centre, block.radius)) continue;
        bool all_back = true;
        for (int j = 0; j < v.n_eyes; ++j) {
          facing[j] = tile_facing[j] != Facing::kMixed ? tile_facing[j] : FacingOf(block, v.eyes[j], v.flip);
          all_back = all_back && facing[j] == Facing::kAwayAll;
        }
        if (all_back) {
          ++stats->blocks_whole;
          continue;
        }
      }
      // The weights of the block's 64 slots (0 in those no chart covers), and the mask of those
      // within the cut.
      const std::uint64_t inside = internal::GaussianWeights(&surf.px[block.first], &surf.py[block.first],
                                                             &surf.pz[block.first], g, weights, isa);
      if (!inside) continue;
      // The texture's block, on its way into cache while the visibility tests run.
      if (const double* values = internal::TextureBlocks::IfAny(*tex, block.block))
        for (int line = 0; line < 8; ++line) __builtin_prefetch(values + 8 * line, 1);
      bool whole = false;
      const std::uint64_t seen = SeenTexels(v, surf, block, facing, inside, block_tests, isa, &whole, stats);
      ++(whole ? stats->blocks_whole : stats->blocks_per_texel);
      if (!whole) {
        if (!seen) continue;
        for (std::uint64_t left = ~seen; left; left &= left - 1) weights[__builtin_ctzll(left)] = 0.0f;
      }
      // The block's 64 texels are the 64 values of one block of the texture: one vector add.
      internal::AddScaled(weights, duration, internal::TextureBlocks::Data(*tex, block.block), isa);
      stats->texel_updates += static_cast<std::size_t>(internal::Popcount(seen));
      painted = true;
    }
  }
  return painted;
}

// The angular kernel's step on one node: every covered texel within k · θ of the line of sight,
// at any depth, that an eye sees, gets duration · e^(−a²/(2θ²)), a its angle from the line of
// sight. Returns whether any texel was painted.
bool BakeCone(const NodeEvent& v, const TexelSurface& surf, const AttentionModel& model, double duration,
              AttentionTexture* tex, BakeStats* stats) {
  const internal::EventKernel& ek = *v.ek;
  const double cos_cut = std::cos(DegToRad(model.theta_deg * model.cutoff_sigmas));
  const double inv2t2 = 1.0 / (2 * DegToRad(model.theta_deg) * DegToRad(model.theta_deg));
  bool painted = false;
  for (std::size_t i = 0; i < surf.slots(); ++i) {
    if (!surf.Covered(i)) continue;
    const Vec3d x = Vec3d(*v.world_from_node * glm::dvec4(surf.px[i], surf.py[i], surf.pz[i], 1.0));
    const Vec3d dir = glm::normalize(x - ek.centre);
    if (glm::dot(dir, ek.gaze) < cos_cut) continue;
    if (!SeenTexel(v, surf, i, stats)) continue;
    const double a = AngleBetween(dir, ek.gaze);
    const std::uint32_t t = surf.texel[i];
    const std::uint32_t tx = t & 0xFFFF, ty = t >> 16;
    tex->Add(static_cast<int>(tx), static_cast<int>(ty), duration * std::exp(-a * a * inv2t2));
    ++stats->texel_updates;
    painted = true;
  }
  return painted;
}

}  // namespace

Result<CpuBaker> CpuBaker::Create(const scene::Scene& scene, const scene::TargetSet& targets,
                                  scene::RayCaster* caster, const scene::Motion* motion,
                                  const BakeOptions& options) {
  if (std::string e = options.Check(); !e.empty()) return InvalidArgument("bake options: " + e);
  if (!caster && options.visibility != Visibility::kNone)
    return InvalidArgument(std::string("bake: ") + ToString(options.visibility) +
                           " visibility needs a ray caster");
  CpuBaker b;
  b.scene_ = &scene;
  b.targets_ = &targets;
  b.caster_ = caster;
  b.motion_ = motion;
  b.options_ = options;
  b.surfaces_.resize(scene.meshes.size());
  b.bounds_.resize(scene.meshes.size());
  std::vector<std::size_t> built;  // meshes with a surface of their own
  for (const scene::Target& t : targets.targets) {
    const auto m = static_cast<std::size_t>(t.mesh);
    if (b.surfaces_[m]) continue;
    const scene::Mesh& mesh = scene.meshes[m];
    const int res = options.resolution > 0 ? options.resolution : internal::AutoResolution(mesh, options);
    // Meshes with the same triangles and UVs (one product in several colours) share a surface.
    for (std::size_t o : built) {
      const scene::Mesh& other = scene.meshes[o];
      if (b.surfaces_[o]->resolution == res && other.indices == mesh.indices &&
          other.positions == mesh.positions && other.uv[options.uv_set] == mesh.uv[options.uv_set]) {
        b.surfaces_[m] = b.surfaces_[o];
        b.bounds_[m] = b.bounds_[o];
        break;
      }
    }
    if (b.surfaces_[m]) continue;
    auto s = std::make_shared<const TexelSurface>(internal::BuildTexelSurface(mesh, res, options.uv_set));
    b.bounds_[m] = internal::BoundingSphere(*s);
    b.surfaces_[m] = std::move(s);
    built.push_back(m);
  }
  return b;
}

std::vector<std::uint8_t> CpuBaker::Coverage(std::size_t i) const {
  return internal::CoverageOf(*surfaces_[static_cast<std::size_t>(targets_->targets[i].mesh)]);
}

std::vector<std::string> CpuBaker::warnings() const {
  std::vector<std::string> out;
  for (const scene::Target& t : targets_->targets) {
    const TexelSurface& s = *surfaces_[static_cast<std::size_t>(t.mesh)];
    const std::size_t claimed = s.texels + s.overlapped;
    if (claimed > 0 && static_cast<double>(s.overlapped) > 0.01 * static_cast<double>(claimed)) {
      char share[16];
      std::snprintf(share, sizeof share, "%.1f",
                    100.0 * static_cast<double>(s.overlapped) / static_cast<double>(claimed));
      out.push_back(
          t.name + ": " + share +
          " % of the texels its triangles cover are covered twice (overlapping UVs): "
          "the surface behind the later triangles gets no attention of its own; give it its own UV space "
          "(regard scene --uv-images shows where)");
    }
    if (s.degenerate > 0)
      out.push_back(t.name + ": " + std::to_string(s.degenerate) +
                    " triangle(s) of zero area are left out (no surface to paint)");
  }
  return out;
}

std::size_t CpuBaker::surface_bytes(std::size_t i) const {
  return surfaces_[static_cast<std::size_t>(targets_->targets[i].mesh)]->bytes();
}

std::size_t CpuBaker::surface_bytes() const {
  std::vector<const TexelSurface*> seen;
  std::size_t bytes = 0;
  for (const auto& s : surfaces_)
    if (s && std::find(seen.begin(), seen.end(), s.get()) == seen.end())
      seen.push_back(s.get()), bytes += s->bytes();
  return bytes;
}

BakeStats CpuBaker::Bake(const std::vector<ViewingEvent>& events, AttentionSet* out) {
  const std::vector<scene::Target>& targets = targets_->targets;
  auto init = [&](AttentionSet* set) {
    if (!set->textures.empty()) return;
    for (const scene::Target& t : targets) {
      set->names.push_back(t.name);
      set->textures.emplace_back(surfaces_[static_cast<std::size_t>(t.mesh)]->resolution);
    }
  };
  init(out);
  std::vector<const ViewingEvent*> todo;
  for (const ViewingEvent& e : events)
    if (internal::Bakeable(e)) todo.push_back(&e);
  Report(events.size() - todo.size());
  // In a static scene, events on one object follow each other (the sum does not depend on the
  // order beyond round-off), so that its tiles and texel points stay in cache from one event to the
  // next, and each thread's run covers its own part of the scene. A moving scene keeps time order.
  if (!motion_) SpatialOrder(&todo);
  int jobs =
      options_.jobs > 0 ? options_.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  jobs = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(jobs), todo.size() / 8 + 1));
  // Moving scenes change the ray caster for every event: each further job needs its own.
  std::vector<std::optional<scene::RayCaster>> casters(static_cast<std::size_t>(jobs));
  if (jobs > 1 && motion_ && caster_)
    for (std::size_t j = 1; j < casters.size(); ++j) {
      auto c = scene::RayCaster::Create(*scene_);
      if (!c.ok()) {
        jobs = 1;
        break;
      }
      casters[j].emplace(std::move(*c));
    }
  if (jobs == 1) return BakeRun(todo.data(), todo.size(), caster_, out);
  // The events in runs, each one stretch of the spatial order, taken by whichever thread is free
  // (one part of the scene can cost far more than another, and one core can run slower than
  // another), each baked into a set of its own. The sets are added to `out` in the order of the
  // runs, as soon as every earlier one is in (so that few are held at once), and the result does
  // not depend on which thread baked which run.
  const std::vector<std::size_t> bounds = internal::RunBounds(todo.size(), static_cast<std::size_t>(jobs));
  const std::size_t runs = bounds.size() - 1;
  std::vector<AttentionSet> parts(runs);
  std::vector<BakeStats> stats(runs);
  std::vector<char> done(runs, 0);
  std::atomic<std::size_t> next{0};
  std::mutex merging;
  std::size_t merged = 0;
  BakeStats total;
  std::vector<std::thread> threads;
  for (std::size_t j = 0; j < static_cast<std::size_t>(jobs); ++j) {
    scene::RayCaster* c = j == 0 || !casters[j] ? caster_ : &*casters[j];
    threads.emplace_back([&, c] {
      for (std::size_t k = next++; k < runs; k = next++) {
        init(&parts[k]);
        const std::size_t first = bounds[k], last = bounds[k + 1];
        stats[k] = BakeRun(todo.data() + first, last - first, c, &parts[k]);
        const std::lock_guard<std::mutex> lock(merging);
        done[k] = 1;
        for (; merged < runs && done[merged]; ++merged) {
          *out += std::move(parts[merged]);
          parts[merged] = AttentionSet{};
          total += stats[merged];
        }
      }
    });
  }
  for (std::thread& t : threads) t.join();
  return total;
}

BakeStats CpuBaker::BakeRun(const ViewingEvent* const* events, std::size_t count, scene::RayCaster* caster,
                            AttentionSet* out) const {
  const std::vector<scene::Target>& targets = targets_->targets;
  const AttentionModel& model = options_.model;
  const internal::Isa isa = internal::BestIsa();
  BakeStats stats;
  scene::SceneState state = scene::RestState(*scene_);
  if (caster && motion_) caster->Update(state);
  NodeSpheres spheres;
  spheres.Place(targets, bounds_, state);
  internal::DepthMap maps[2];
  for (std::size_t ei = 0; ei < count; ++ei) {
    ReportAt(ei);
    const ViewingEvent& e = *events[ei];
    ++stats.events;
    internal::EventKernel ek;
    if (!internal::KernelOf(e, model, &ek)) continue;
    if (motion_) {
      scene::Evaluate(*scene_, *motion_, e.start + e.duration / 2, &state);
      if (caster) caster->Update(state);
      spheres.Place(targets, bounds_, state);
    }
    EventSight sight{options_.visibility, false, maps};
    bool painted = false;
    for (std::size_t ti = 0; ti < targets.size(); ++ti) {
      const scene::Target& target = targets[ti];
      const TexelSurface& surf = *surfaces_[static_cast<std::size_t>(target.mesh)];
      if (surf.blocks.empty()) continue;
      for (std::size_t ni = 0; ni < target.nodes.size(); ++ni) {
        if (!InReach(ek, model, spheres.Of(ti, ni))) continue;
        sight.Prepare(caster, ek, options_, &stats);
        const NodeEvent v =
            InNodeFrame(ek, state.world_from_node[static_cast<std::size_t>(target.nodes[ni])], sight, caster);
        AttentionTexture* tex = &out->textures[ti];
        painted |= model.kernel == Kernel::kGaussian3d
                       ? BakeGaussian(v, surf, options_, e.duration_s(), isa, tex, &stats)
                       : BakeCone(v, surf, model, e.duration_s(), tex, &stats);
      }
    }
    sight.Finish(ek, &stats);
    stats.baked += painted;
  }
  ReportEnd(count);
  return stats;
}

}  // namespace regard::heatmap
