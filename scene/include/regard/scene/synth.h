// Procedural scenes and looks for tests, benchmarks and examples: a supermarket shelf with products
// at real sizes, and viewers standing in front of it looking at them.
//
// The shelf stands on the floor (y = 0) along +X from x = 0, its front at z = 0 facing +Z (where the
// viewers stand); it has `bays` sections 1 m wide and 2 m high, `shelves` boards each, and a back
// panel. Products stand on the boards, fronts flush with the boards' edge: cereal boxes, tea boxes,
// cans, jars and bottles. Every product has its own non-overlapping UV layout (box faces and
// cylinder sides and caps laid out at one texel density, with gutters between the charts) and a
// label texture. Nodes are named `product_<bay>_<board>_<slot>_<kind>`, `shelf_*`, `floor`, and
// `fence_*`, `lattice_*` or `glass_pane` for the occluders, which stand `occluder_distance_m` in
// front of the shelf. The glass pane is see-through (alphaMode BLEND): rays pass it.
// Everything is deterministic from the seed.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "regard/core/status.h"
#include "regard/core/viewing_event.h"
#include "regard/scene/raycast.h"
#include "regard/scene/scene.h"
#include "regard/scene/targets.h"

namespace regard::scene {

enum class Occluder : std::uint8_t { kNone, kFence, kLattice, kGlass };
const char* ToString(Occluder o);
bool ParseOccluder(const std::string& s, Occluder* out);

struct SupermarketOptions {
  std::uint64_t seed = 1;
  int bays = 4;
  int shelves = 5;
  int products = 200;
  // Subdivides the products so that the whole scene has about this many triangles, the nearest
  // that one subdivision step allows (0: the least detail: boxes of 12 triangles, cylinders of 16
  // segments).
  std::size_t triangles = 0;
  Occluder occluder = Occluder::kNone;
  double occluder_distance_m = 0.25;
  int label_resolution = 128;  // pixels per side of each label texture
  std::string Check() const;
};

struct SupermarketInfo {
  int products = 0;
  std::size_t triangles = 0;  // over all nodes
  double width_m = 0, height_m = 0;
  int detail = 1;  // the subdivision chosen for the triangle budget
};

// Writes the scene as .glb (or .gltf with embedded data). Errors: bad options, a failed write.
Result<SupermarketInfo> WriteSupermarket(const SupermarketOptions& options, const std::string& path);

// The sphere a 360° video is shown on, seen from inside: one node "video" (UvSphere, inward, u
// around from +X toward +Z, v from the top: equirectangular) with a latitude-longitude grid as its
// picture, centred where the viewer's head is. The target for VR studies in 360° video.
struct VideoSphereOptions {
  double radius_m = 10.0;
  Vec3d centre{0.0};
  int slices = 96, stacks = 48;
  std::string Check() const;
};
// Writes it as .glb or .gltf; returns the triangle count.
Result<std::size_t> WriteVideoSphere(const VideoSphereOptions& options, const std::string& path);

// Viewers looking at targets: each look picks a target node at random, a point on it near its
// bounding box's centre (within `spread` of its half size), and a head standing `distance_m` in
// front of the shelf (z), at eye height, within `lateral_m` of the target's x; the head turns to
// the point, the eyes 63 mm apart converge on it; the point of regard is the first surface the
// cyclopean ray hits (another product, a fence bar, or the target). Durations are uniform in
// [duration_s]; looks follow one another in time from `start`.
struct LookOptions {
  std::uint64_t seed = 1;
  std::size_t count = 1000;
  double distance_m[2] = {0.8, 1.6};
  double eye_height_m[2] = {1.5, 1.75};
  double lateral_m = 0.6;
  double spread = 0.6;
  double duration_s[2] = {0.15, 0.5};
  double ipd_m = 0.063;
  Timestamp start = 0;
};

// `nodes`: the nodes to look at (each must have a mesh). Looks whose ray hits nothing are left out.
std::vector<ViewingEvent> SimulateLooks(const Scene& scene, const RayCaster& caster,
                                        const std::vector<int>& nodes, const LookOptions& options);

// The bakers' test and benchmark scene: a supermarket shelf, its products (nodes product_*) as
// targets, its ray caster (which holds its own copy of the geometry) and simulated fixations on the
// products.
struct Shelf {
  Scene scene;
  TargetSet targets;
  std::optional<RayCaster> caster;
  std::vector<ViewingEvent> looks;
  SupermarketInfo info;       // what WriteSupermarket made (MakeShelf only)
  double caster_build_s = 0;  // the seconds the ray caster took to build
};
// Loads the shelf at `path`: its targets, caster and looks.count looks (LookOptions).
Result<Shelf> LoadShelf(const std::string& path, const LookOptions& looks);
// Writes a shelf with `options` to `path`, then loads it (LoadShelf).
Result<Shelf> MakeShelf(const SupermarketOptions& options, const LookOptions& looks, const std::string& path);

}  // namespace regard::scene
