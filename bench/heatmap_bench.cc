// Attention Texture baking on the CPU:
//   build/bench/heatmap_bench
// The scene: a supermarket shelf from regard synth-scene with 200 products and ~850,000
// triangles, every product a target at 512² texels, 6,000 simulated fixations from 0.8–1.6 m.
//  - BM_Bake/<visibility>/<jobs>/<resolution>/<shadow map size>/<warm>: events per second (exact on
//    the first 600 looks: it is the slow reference); resolution 0 is the automatic policy (a texel of
//    σ/2 at 0.5 m); visibility 0 exact, 1 shadowmap, 2 none; warm 0: the block pool given back to the
//    system first, so every block is fresh memory (a process's first bake), 1: after one untimed bake
//    of the same looks (a later bake in the same process, as a study's participants after the
//    first: the pool hands out the freed blocks again);
//  - BM_BakeAgainstPaperBaseline: the same 600 looks baked twice in one run, by the grid (only
//    texels near the point of regard) and by the paper's per-event procedure (every texel of each
//    target the support reaches), shadow maps, one thread, both after an untimed bake (warm);
//    `ratio` = paper time / ours;
//  - BM_BakeGlAgainstCpu: 300 looks, shadow maps, automatic resolution, on the gl baker (the GL
//    renderer in the label) and the cpu baker (one thread) in one run; `gl_over_cpu` = cpu time / gl.
//  - BM_Render: reviewer renders of the shelf (1280 × 800, 4 samples) after one upload of the set.
//  - BM_TouchBlocks/<warm>: what the blocks of BM_Bake's 512² textures (295,936 blocks, 144.5 MB)
//    cost to allocate and touch alone, with nothing baked: warm 0 from memory fresh from the system
//    (run it by itself, in a process of its own, for what a first bake's blocks cost: memory the
//    process gave back just before is cheaper on virtual machines), 1 from the pool's kept chunks.
//    BM_Bake's cold minus its warm time is about this benchmark's cold minus its warm.
// Counters: events/s, texel updates per event, the textures' and surfaces' memory, peak RSS.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>

#include "regard/heatmap/bake.h"
#include "regard/heatmap/cpu_baker.h"
#include "regard/heatmap/render.h"
#include "regard/scene/synth.h"
#include "regard/scene/targets.h"

namespace {

namespace fs = std::filesystem;
namespace sc = regard::scene;
namespace hm = regard::heatmap;

using Shelf = sc::Shelf;

const Shelf& TheShelf() {
  static Shelf s = [] {
    // A file of this process's own: benchmarks run side by side must not read each other's half-written
    // scene.
    const fs::path path =
        fs::temp_directory_path() / ("regard_heatmap_bench_" + std::to_string(getpid()) + ".glb");
    sc::SupermarketOptions o;
    o.triangles = 800'000;
    sc::LookOptions lo;
    lo.count = 6000;
    auto made = sc::MakeShelf(o, lo, path.string());
    fs::remove(path);
    if (!made.ok()) {
      std::fprintf(stderr, "heatmap_bench: the benchmark's shelf: %s\n", made.status().message().c_str());
      std::exit(1);
    }
    return std::move(*made);
  }();
  return s;
}

// A hash of every texel's value (FNV-1a over the targets' indices, texel coordinates and the doubles'
// bits, non-zero texels only): two bakes that agree to the last bit have the same hash.
std::string TextureHash(const hm::AttentionSet& set) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](std::uint64_t v) {
    for (int b = 0; b < 8; ++b) h = (h ^ (v >> (8 * b) & 0xFF)) * 1099511628211ull;
  };
  for (std::size_t i = 0; i < set.textures.size(); ++i) {
    const hm::AttentionTexture& t = set.textures[i];
    for (int y = 0; y < t.resolution(); ++y)
      for (int x = 0; x < t.resolution(); ++x)
        if (const double v = t.At(x, y); v != 0) {
          std::uint64_t bits = 0;
          std::memcpy(&bits, &v, sizeof bits);
          mix(i << 32 | static_cast<std::uint64_t>(y) << 16 | static_cast<std::uint64_t>(x));
          mix(bits);
        }
  }
  char text[20];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

double PeakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

void BM_Bake(benchmark::State& state) {
  const Shelf& s = TheShelf();
  hm::BakeOptions o;
  o.visibility = static_cast<hm::Visibility>(state.range(0));
  o.jobs = static_cast<int>(state.range(1));
  o.resolution = static_cast<int>(state.range(2));
  o.shadow_map_resolution = static_cast<int>(state.range(3));
  const bool warm = state.range(4) != 0;
  std::vector<regard::ViewingEvent> looks = s.looks;
  if (o.visibility == hm::Visibility::kExact) looks.resize(600);
  auto baker = hm::CpuBaker::Create(s.scene, s.targets, const_cast<sc::RayCaster*>(&*s.caster), nullptr, o);
  if (warm) {
    hm::AttentionSet before;
    baker->Bake(looks, &before);
  } else {
    hm::AttentionTexture::ReleaseFreeBlocks();
  }
  hm::BakeStats st;
  std::size_t set_bytes = 0;
  std::string hash;
  for (auto _ : state) {
    hm::AttentionSet set;
    st = baker->Bake(looks, &set);
    state.PauseTiming();
    set_bytes = 0;
    for (const auto& t : set.textures) set_bytes += t.bytes();
    hash = TextureHash(set);
    state.ResumeTiming();
    benchmark::DoNotOptimize(set.textures.data());
  }
  std::string label = hm::ToString(o.visibility);
  if (o.visibility == hm::Visibility::kShadowMap)
    label.append(" ").append(std::to_string(o.shadow_map_resolution)).append("²");
  label.append(", ").append(o.resolution ? std::to_string(o.resolution) + "²"
                                         : std::string("automatic resolution"));
  label.append(warm ? ", warm" : ", cold");
  label.append(", ").append(std::to_string(s.info.triangles)).append(" triangles, ");
  label.append(std::to_string(s.targets.targets.size())).append(" targets, textures ").append(hash);
  state.SetLabel(label);
  state.counters["events_per_s"] =
      benchmark::Counter(static_cast<double>(looks.size()), benchmark::Counter::kIsRate);
  state.counters["texels_per_event"] =
      static_cast<double>(st.texel_updates) / static_cast<double>(looks.size());
  state.counters["blocks_whole"] =
      static_cast<double>(st.blocks_whole) / static_cast<double>(st.blocks_whole + st.blocks_per_texel);
  state.counters["rays_per_event"] =
      static_cast<double>(st.visibility_rays + st.shadow_rays) / static_cast<double>(looks.size());
  if (st.shadow_maps)
    state.counters["rays_per_map"] =
        static_cast<double>(st.shadow_rays) / static_cast<double>(st.shadow_maps);
  state.counters["textures_MB"] = static_cast<double>(set_bytes) / 1e6;
  state.counters["surfaces_MB"] = static_cast<double>(baker->surface_bytes()) / 1e6;
  state.counters["peak_rss_MB"] = PeakRssMb();
}
BENCHMARK(BM_Bake)
    ->ArgsProduct({{static_cast<long>(hm::Visibility::kShadowMap), static_cast<long>(hm::Visibility::kNone),
                    static_cast<long>(hm::Visibility::kExact)},
                   {1, 2},
                   {512},
                   {64},
                   {0}})
    ->Args({static_cast<long>(hm::Visibility::kShadowMap), 1, 512, 64, 1})
    ->Args({static_cast<long>(hm::Visibility::kShadowMap), 2, 512, 64, 1})
    ->Args({static_cast<long>(hm::Visibility::kNone), 2, 512, 64, 1})
    ->Args({static_cast<long>(hm::Visibility::kShadowMap), 2, 512, 32, 0})  // coarser maps: the trade-off
    ->Args({static_cast<long>(hm::Visibility::kShadowMap), 2, 0, 64, 0})
    ->Args({static_cast<long>(hm::Visibility::kShadowMap), 2, 0, 64, 1})
    ->Args({static_cast<long>(hm::Visibility::kExact), 2, 0, 64, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

void BM_BakeAgainstPaperBaseline(benchmark::State& state) {
  const Shelf& s = TheShelf();
  std::vector<regard::ViewingEvent> looks(s.looks.begin(), s.looks.begin() + 600);
  auto time = [&](bool whole) {
    hm::BakeOptions o;
    o.visibility = hm::Visibility::kShadowMap;
    o.jobs = 1;
    o.whole_uv_space = whole;
    auto baker = hm::CpuBaker::Create(s.scene, s.targets, const_cast<sc::RayCaster*>(&*s.caster), nullptr, o);
    hm::AttentionSet set;
    const auto t0 = std::chrono::steady_clock::now();
    baker->Bake(looks, &set);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  // Both timed bakes find their blocks in the pool (an untimed bake of the paper's procedure first,
  // which touches the most): otherwise the first pays for fresh memory and the second does not.
  double ours = 0, paper = 0;
  for (auto _ : state) {
    time(true);
    ours = time(false);
    paper = time(true);
  }
  state.counters["ours_events_per_s"] = static_cast<double>(looks.size()) / ours;
  state.counters["paper_events_per_s"] = static_cast<double>(looks.size()) / paper;
  state.counters["ratio"] = paper / ours;
}
BENCHMARK(BM_BakeAgainstPaperBaseline)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

// The gl baker against the cpu baker in one run: the same 300 looks, shadow maps, automatic
// resolution. Prints the GL renderer (llvmpipe on a machine without a GPU).
void BM_BakeGlAgainstCpu(benchmark::State& state) {
  const Shelf& s = TheShelf();
  std::vector<regard::ViewingEvent> looks(s.looks.begin(), s.looks.begin() + 300);
  hm::BakeOptions o;
  o.visibility = hm::Visibility::kShadowMap;
  o.resolution = 0;
  o.jobs = 1;
  std::string renderer;
  auto time = [&](hm::Backend b) {
    auto baker = hm::MakeBaker(b, s.scene, s.targets, const_cast<sc::RayCaster*>(&*s.caster), nullptr, o);
    if (!baker.ok()) {
      state.SkipWithError(baker.status().ToString().c_str());
      return 0.0;
    }
    if (b == hm::Backend::kGl) renderer = (*baker)->backend();
    hm::AttentionSet set;
    const auto t0 = std::chrono::steady_clock::now();
    (*baker)->Bake(looks, &set);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  double cpu = 0, gl = 0;
  for (auto _ : state) {
    cpu = time(hm::Backend::kCpu);
    gl = time(hm::Backend::kGl);
  }
  if (gl <= 0) return;
  state.SetLabel(renderer + ", one cpu thread");
  state.counters["cpu_events_per_s"] = static_cast<double>(looks.size()) / cpu;
  state.counters["gl_events_per_s"] = static_cast<double>(looks.size()) / gl;
  state.counters["gl_over_cpu"] = cpu / gl;
}
BENCHMARK(BM_BakeGlAgainstCpu)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

// Reviewer renders of the shelf: the set uploaded once (SetAttention: 200 textures, seam-dilated),
// then pictures from the automatic scene camera at 1280 × 800, 4 samples; `upload_s` beside
// `pictures_per_s`.
void BM_Render(benchmark::State& state) {
  const Shelf& s = TheShelf();
  std::vector<regard::ViewingEvent> looks(s.looks.begin(), s.looks.begin() + 600);
  hm::BakeOptions o;
  o.visibility = hm::Visibility::kNone;
  o.resolution = 0;
  auto baker = hm::CpuBaker::Create(s.scene, s.targets, const_cast<sc::RayCaster*>(&*s.caster), nullptr, o);
  hm::AttentionSet set;
  baker->Bake(looks, &set);
  auto r = hm::Renderer::Create(s.scene, s.targets, hm::RenderOptions{});
  if (!r.ok()) return state.SkipWithError(r.status().ToString().c_str());
  const auto t0 = std::chrono::steady_clock::now();
  if (regard::Status a = (*r)->SetAttention(&set, 0); !a.ok())
    return state.SkipWithError(a.ToString().c_str());
  const double upload = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const sc::SceneState rest = sc::RestState(s.scene);
  const hm::Camera cam = hm::AutoCameras(s.scene, s.targets, rest, &set, 1.6, 0).at(0);
  for (auto _ : state) benchmark::DoNotOptimize((*r)->Render(cam, rest));
  state.SetLabel((*r)->renderer());
  state.counters["upload_s"] = upload;
  state.counters["pictures_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Render)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();

void BM_TouchBlocks(benchmark::State& state) {
  // 4352² texels: 136 × 136 tiles of 16 blocks, as many blocks as BM_Bake's 200 textures at 512²
  // hold (blocks_allocated, 295,936).
  constexpr int kResolution = 4352;
  const bool warm = state.range(0) != 0;
  std::size_t bytes = 0;
  auto touch = [&bytes] {
    // One texel of each 8 × 8 block, in the blocks' order in memory (tile by tile of 32 × 32).
    hm::AttentionTexture t(kResolution);
    for (int ty = 0; ty < kResolution; ty += 32)
      for (int tx = 0; tx < kResolution; tx += 32)
        for (int by = 0; by < 32; by += 8)
          for (int bx = 0; bx < 32; bx += 8) t.Add(tx + bx, ty + by, 1);
    bytes = t.blocks_allocated() * 64 * sizeof(double);
    benchmark::DoNotOptimize(t.At(0, 0));
  };
  if (warm)
    touch();
  else
    hm::AttentionTexture::ReleaseFreeBlocks();
  for (auto _ : state) touch();
  state.SetLabel(warm ? "warm: the pool's kept chunks" : "cold: memory fresh from the system");
  state.counters["MB"] = static_cast<double>(bytes) / (1 << 20);
}
BENCHMARK(BM_TouchBlocks)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
