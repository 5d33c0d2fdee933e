// Baking viewing events into Attention Textures on the CPU — the reference baker.
//
// For each event with a point of regard p: the scene as it was at the event's middle; for each
// target node near p, every texel whose surface point x lies within k·σ of p (the texel surface's
// tiles and 8 × 8 blocks, each with a bounding sphere in the target's own frame, find them) gets
// d · exp(−|x − p|²/(2σ²)), if x faces at least one eye and that eye sees it (no surface between eye
// and x: `exact` visibility, a ray per eye and texel, with Embree; or a depth map per eye,
// `shadowmap`). Texel points are fixed in the target's own frame, so attention stays on the surface
// of an object that moves. A static scene's events are baked in the order of their points of regard
// (events on one object one after another), which changes the sums only by round-off.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "regard/core/status.h"
#include "regard/core/viewing_event.h"
#include "regard/heatmap/attention.h"
#include "regard/heatmap/texture.h"
#include "regard/scene/raycast.h"
#include "regard/scene/state.h"
#include "regard/scene/targets.h"

namespace regard::heatmap {

enum class Visibility : std::uint8_t {
  kExact,      // a ray from each eye to each texel point (Embree): the reference
  kShadowMap,  // a depth map per eye over the Gaussian's support (the paper's section 6.2)
  kNone,       // no occlusion test (for comparison: what a baker without occlusion paints)
};
const char* ToString(Visibility v);
bool ParseVisibility(const std::string& s, Visibility* out);

struct BakeOptions {
  AttentionModel model;
  Visibility visibility = Visibility::kExact;
  // Texels per side of every target's texture; 0: chosen per target from its surface area so that a
  // texel is at most σ/2 for a look from `near_m` away (σ = near_m · tan θ), as a power of two in
  // [16, max_resolution] — a scene is modelled no finer than its nearest look can resolve.
  int resolution = 512;
  double near_m = 0.5;
  int max_resolution = 2048;
  int uv_set = 0;
  // Shadow maps: pixels per side of each eye's depth map. The map spans the cone from the eye
  // around the sphere of k·σ about the point of regard (about 2·k·θ wide) and reaches to its far
  // side; a texel point is seen if it lies no farther than the map's depth at its pixel plus a
  // bias that grows with the pixel's footprint and the surface's slant.
  int shadow_map_resolution = 64;
  // Rays are cast on every `shadow_map_stride`-th pixel first; cells of that size whose corners
  // agree on one smooth surface (or on nothing) are filled in, the rest cast pixel by pixel. 1: cast
  // every pixel. Occluders thinner than the stride (in pixels) can slip between the corners.
  int shadow_map_stride = 4;
  // Threads; 0: one per core. Events are split into runs (7 a thread of an eighth of its share, then
  // smaller and smaller ones, so that the threads finish together), which the threads take as they
  // come free, each baked into a set of its own; the sets are summed in the runs' order, so a given
  // job count always gives the same result to the last bit (and any two agree to round-off).
  int jobs = 0;
  // The most memory a bake may take (bytes); 0: what this machine has (its physical memory, or the
  // address-space limit `ulimit -v` sets, whichever is less). MakeBaker estimates a bake's memory
  // from its targets and resolutions (EstimateBakeBytes) and refuses, with the figure, a bake that
  // cannot fit, before allocating any of it.
  std::uint64_t max_memory_bytes = 0;
  // The paper's per-event procedure, for comparison: every texel of each target that the support
  // reaches is evaluated (as a GPU pass over the target's whole UV space does), not only the texels
  // the grid finds near the point of regard. Same result, more work.
  bool whole_uv_space = false;
  std::string Check() const;
};

// The surface one texel of a resolution² texture stands for (m², in the mesh's own frame): the
// mesh's area over the share of UV space its charts cover, over resolution². Texel values are
// attention densities (seconds of looking at that point); a texel's value times its area is the
// attention mass it holds, which is what compares across targets of different resolutions.
double TexelArea(const scene::Mesh& mesh, int resolution, int uv_set = 0);

// An upper estimate of the memory a bake of `targets` takes (bytes): each mesh's texel surface
// (28 bytes a covered texel), and each target's texture (8 bytes a covered texel), coverage mask
// and exported float copy (5 bytes a texel of the whole resolution²). A texel is covered in the
// share of UV space the charts span.
std::uint64_t EstimateBakeBytes(const scene::Scene& scene, const scene::TargetSet& targets,
                                const BakeOptions& options);
// The memory this process may use (bytes): physical memory, or the address-space limit if lower.
std::uint64_t AvailableMemoryBytes();
// What bakes with `options` may take: its max_memory_bytes, or AvailableMemoryBytes() where that is 0.
std::uint64_t AllowedBakeBytes(const BakeOptions& options);

struct BakeStats {
  std::size_t events = 0, baked = 0;  // events considered, events that painted at least one texel
  std::size_t texel_updates = 0, visibility_rays = 0;
  std::size_t shadow_maps = 0;  // depth maps cast (visibility kShadowMap)
  std::size_t shadow_rays = 0;  // rays those maps took
  // Blocks of 8 × 8 texels within reach: settled whole (turned away, or facing an eye that sees all
  // of it), or tested texel by texel.
  std::size_t blocks_whole = 0, blocks_per_texel = 0;
  std::size_t exact_fallbacks = 0;  // events too close to their point of regard for a depth map: exact rays
  BakeStats& operator+=(const BakeStats& o);
};

// One texture per target (in the order of targets.targets).
struct AttentionSet {
  std::vector<std::string> names;
  std::vector<AttentionTexture> textures;
  AttentionSet& operator+=(const AttentionSet& other);  // same targets, same resolutions
  AttentionSet& operator+=(AttentionSet&& other);       // the same, taking over other's tiles
};

// What a baker does, whichever backend runs it: the CPU baker below, or the OpenGL one (the paper's
// GPU procedure on a headless context, MakeBaker). The rest of the program does not care which.
class Baker {
 public:
  virtual ~Baker() = default;
  // Bakes the events into `out` (created empty on first use, one texture per target).
  virtual BakeStats Bake(const std::vector<ViewingEvent>& events, AttentionSet* out) = 0;
  // The texels of target `i`'s texture that its UV charts cover (1) or not (0), resolution².
  virtual std::vector<std::uint8_t> Coverage(std::size_t i) const = 0;
  virtual std::string backend() const = 0;  // "cpu", or "gl (<the GL renderer>)"
  // What limits the bake on these targets, for a person to read (overlapping UVs, triangles of zero
  // area), one line per target and finding; empty when nothing does.
  virtual std::vector<std::string> warnings() const { return {}; }
  // A hook for a progress line: during Bake, called now and then with how many of the events it
  // was given have been finished since the call before (every one of them is counted once, those it
  // leaves out too), from the threads that bake, side by side: keep it cheap and safe to call from
  // several threads (an atomic add). Unset: nothing is called.
  void SetProgress(std::function<void(std::size_t events)> progress) { progress_ = std::move(progress); }

 protected:
  void Report(std::size_t events) const {
    if (progress_ && events > 0) progress_(events);
  }
  // In a bake's loop over its events: ReportAt(i) before event i reports every kReportEvery
  // events done; ReportEnd(count) after the loop reports the ones since the last report.
  static constexpr std::size_t kReportEvery = 16;
  void ReportAt(std::size_t i) const {
    if (i > 0 && i % kReportEvery == 0) Report(kReportEvery);
  }
  void ReportEnd(std::size_t count) const {
    if (count > 0) Report((count - 1) % kReportEvery + 1);
  }

 private:
  std::function<void(std::size_t)> progress_;
};

enum class Backend : std::uint8_t {
  kCpu,   // the reference baker (CpuBaker)
  kGl,    // OpenGL 4.5 on headless EGL; an error says why where there is none
  kAuto,  // gl where a context comes up and the options are ones it bakes, else cpu
};
const char* ToString(Backend b);
bool ParseBackend(const std::string& s, Backend* out);

// Every option that shapes a bake's textures, as one text ("backend=cpu kernel=gaussian
// theta_deg=1 ..."; doubles written so that any two differ): regard bake's provenance (the EXRs'
// regard:settings) and regard run's bake keys are both this. Threads, the memory limit and
// progress shape no texel and are left out.
std::string SettingsText(const BakeOptions& options, Backend backend);

// The baker for `backend`. With kAuto, `*note` (if given) says which one runs and why.
Result<std::unique_ptr<Baker>> MakeBaker(Backend backend, const scene::Scene& scene,
                                         const scene::TargetSet& targets, scene::RayCaster* caster,
                                         const scene::Motion* motion, const BakeOptions& options,
                                         std::string* note = nullptr);

}  // namespace regard::heatmap
