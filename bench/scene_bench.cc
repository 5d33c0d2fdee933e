// Scene and gaze speed, one core:
//   build/bench/scene_bench
//  - ray casts on ~850,000 triangles: seven 2CylinderEngine models (121,496 triangles each, scaled
//    from millimetres to metres) side by side as instances, against the same triangles as one flat
//    world-space mesh (the baseline, measured in the same run: the ratio is the cost of instancing);
//  - cone casts (1° tolerance) on the same scene;
//  - vergence estimates (projection method) on noisy ray pairs;
//  - scene-state updates for 100 tracked objects per event (evaluate + refit the top level).
// Needs ../shared/data (or REGARD_DATA_DIR) for the engine model.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "regard/gaze/vergence.h"
#include "regard/scene/raycast.h"
#include "regard/scene/scene.h"
#include "regard/scene/shapes.h"
#include "regard/scene/state.h"

namespace {

namespace fs = std::filesystem;
namespace sc = regard::scene;
using regard::Vec3d;

fs::path DataDir() {
  if (const char* e = std::getenv("REGARD_DATA_DIR")) return e;
  return fs::path(REGARD_SOURCE_DIR) / ".." / "shared" / "data";
}

// Seven engines, 1 m apart along x, under parent nodes that scale millimetres to metres.
const sc::Scene* Engines(bool flat) {
  static sc::Scene instanced, flattened;
  static bool loaded = false;
  if (!loaded) {
    loaded = true;
    auto e = sc::LoadScene(
        (DataDir() / "gltf-assimp-testmodels/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb")
            .string());
    if (!e.ok()) return nullptr;
    instanced = *e;
    instanced.roots.clear();
    const std::size_t n = e->nodes.size();
    for (int copy = 0; copy < 7; ++copy) {
      sc::Node parent;
      parent.name = "engine " + std::to_string(copy);
      parent.translation = Vec3d(copy * 1.0 - 3.0, 0, -2);
      parent.scale = Vec3d(0.001);
      const int p = static_cast<int>(instanced.nodes.size());
      instanced.nodes.push_back(parent);
      instanced.roots.push_back(p);
      const int offset = copy == 0 ? 0 : static_cast<int>(instanced.nodes.size());
      if (copy > 0)
        for (std::size_t i = 0; i < n; ++i) {
          sc::Node c = e->nodes[i];
          if (c.parent >= 0) c.parent += offset;
          for (int& ch : c.children) ch += offset;
          instanced.nodes.push_back(c);
        }
      for (int r : e->roots) {
        instanced.nodes[static_cast<std::size_t>(r + offset)].parent = p;
        instanced.nodes[static_cast<std::size_t>(p)].children.push_back(r + offset);
      }
    }
    // The same triangles, baked into one world-space mesh.
    const sc::SceneState st = sc::RestState(instanced);
    sc::Mesh all;
    std::vector<regard::Vec3f> world;
    for (std::size_t i = 0; i < instanced.nodes.size(); ++i) {
      if (instanced.nodes[i].mesh < 0) continue;
      const sc::Mesh& m = instanced.meshes[static_cast<std::size_t>(instanced.nodes[i].mesh)];
      sc::WorldPositions(instanced, st, static_cast<int>(i), &world);
      const auto base = static_cast<std::uint32_t>(all.positions.size());
      all.positions.insert(all.positions.end(), world.begin(), world.end());
      for (std::uint32_t k : m.indices) all.indices.push_back(base + k);
    }
    all.primitives.push_back(
        sc::Primitive{0, static_cast<std::uint32_t>(all.triangle_count()), -1, {false, false}});
    sc::AddNode(&flattened, all, "all", Vec3d(0.0));
  }
  return flat ? &flattened : &instanced;
}

std::vector<sc::Ray> Rays(std::size_t n) {
  // From a viewer 2 m in front of the row, toward random points over the row's extent.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> x(-3.5, 3.5), y(-0.2, 0.1);
  std::vector<sc::Ray> rays;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3d eye(0, 0, 0), target(x(rng), y(rng), -2);
    rays.push_back({eye, glm::normalize(target - eye)});
  }
  return rays;
}

void Cast(benchmark::State& state, bool flat) {
  const sc::Scene* s = Engines(flat);
  if (!s) return state.SkipWithError("2CylinderEngine.glb not found (REGARD_DATA_DIR)");
  auto rc = sc::RayCaster::Create(*s);
  const std::vector<sc::Ray> rays = Rays(1 << 16);
  std::size_t hits = 0, i = 0;
  for (auto _ : state) {
    hits += rc->Cast(rays[i++ & (rays.size() - 1)]).hit();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["triangles"] = static_cast<double>(rc->triangle_count());
  state.counters["hit_share"] = static_cast<double>(hits) / static_cast<double>(state.iterations());
}
void BM_RayCastInstances(benchmark::State& state) { Cast(state, false); }
void BM_RayCastFlatBaseline(benchmark::State& state) { Cast(state, true); }
BENCHMARK(BM_RayCastFlatBaseline);
BENCHMARK(BM_RayCastInstances);

void BM_ConeCast1Deg(benchmark::State& state) {
  const sc::Scene* s = Engines(false);
  if (!s) return state.SkipWithError("2CylinderEngine.glb not found (REGARD_DATA_DIR)");
  auto rc = sc::RayCaster::Create(*s);
  const std::vector<sc::Ray> rays = Rays(1 << 12);
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(rc->CastCone(rays[i++ & (rays.size() - 1)], sc::ConeOptions{}, {}));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ConeCast1Deg);

void BM_Vergence(benchmark::State& state) {
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0.0, 0.01);
  struct Pair {
    Vec3d ol, dl, orr, dr;
  };
  std::vector<Pair> pairs;
  for (int i = 0; i < 4096; ++i) {
    const Vec3d t(n(rng) * 50, n(rng) * 50, -1.0 - std::abs(n(rng)) * 100);
    const Vec3d ol(-0.0315, 0, 0), orr(0.0315, 0, 0);
    pairs.push_back({ol, glm::normalize(t - ol + Vec3d(n(rng), n(rng), 0)), orr,
                     glm::normalize(t - orr + Vec3d(n(rng), n(rng), 0))});
  }
  std::size_t i = 0, ok = 0;
  for (auto _ : state) {
    const Pair& p = pairs[i++ & 4095];
    const auto e = regard::gaze::Vergence(p.ol, p.dl, p.orr, p.dr);
    ok += e.ok();
    benchmark::DoNotOptimize(e.point);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["ok_share"] = static_cast<double>(ok) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_Vergence);

void BM_SceneUpdate100MovingObjects(benchmark::State& state) {
  // 100 small boxes-as-spheres (320 triangles each), each tracked at 90 Hz for 10 s; one event is
  // evaluating the scene at a time and refitting the ray caster.
  sc::Scene s;
  sc::Motion m;
  for (int k = 0; k < 100; ++k) {
    const int node =
        sc::AddNode(&s, sc::UvSphere(0.05, 16, 10), "object " + std::to_string(k), Vec3d(k * 0.1, 0, -2));
    sc::PoseTrack t;
    t.node = node;
    for (int f = 0; f < 900; ++f) {
      t.time.push_back(regard::FromSeconds(f / 90.0));
      t.world_from_node.push_back(
          regard::Rigid3d{glm::angleAxis(f * 0.01, Vec3d(0, 1, 0)), Vec3d(k * 0.1, 0.001 * f, -2)});
    }
    m.tracks.push_back(t);
  }
  auto rc = sc::RayCaster::Create(s);
  sc::SceneState st;
  regard::Timestamp t = 0;
  for (auto _ : state) {
    t = (t + regard::FromMilliseconds(7)) % regard::FromSeconds(10);
    sc::Evaluate(s, m, t, &st);
    rc->Update(st);
    benchmark::DoNotOptimize(rc->Cast(sc::Ray{Vec3d(0.0), Vec3d(0, 0, -1)}));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SceneUpdate100MovingObjects);

}  // namespace

BENCHMARK_MAIN();
