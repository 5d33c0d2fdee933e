// The 3D point of regard of each viewing event, and the object it lands on:
//  - raycast: the first surface hit by the cyclopean (or dominant-eye) ray, optionally with an
//    angular tolerance (a cone) for small objects;
//  - vergence: where the two eye rays meet (no scene needed; no object);
//  - hybrid: every surface along the ray, and the vergence depth picks among them — for fences,
//    glass and lattice windows, where the first hit is not what the eyes converged on.
// Each event is evaluated against the scene as it was at its middle.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "regard/core/viewing_event.h"
#include "regard/gaze/rays.h"
#include "regard/gaze/vergence.h"
#include "regard/scene/raycast.h"
#include "regard/scene/state.h"

namespace regard::gaze {

enum class PorMethod : std::uint8_t { kRaycast, kVergence, kHybrid };
const char* ToString(PorMethod m);
bool ParsePorMethod(const std::string& name, PorMethod* m);  // raycast, vergence, hybrid

struct PorOptions {
  PorMethod method = PorMethod::kRaycast;
  RayEye eye = RayEye::kCyclopean;
  VergenceOptions vergence;
  bool use_cone = false;  // raycast/hybrid: assign misses within cone.tolerance_deg
  scene::ConeOptions cone;
  double max_distance_m = 100.0;    // rays end here
  std::size_t hybrid_max_hits = 8;  // surfaces along the ray that hybrid considers
  // A depth correction of the vergence estimate (from a calibration): 1/Z' = alpha/Z + beta.
  bool correct_depth = false;
  double depth_alpha = 1.0, depth_beta = 0.0;
  std::string Check() const;
};

struct PorSummary {
  std::size_t events =
      0;  // events considered (fixations, pursuits and dwell samples; not saccades or blinks)
  std::size_t located = 0;        // with a point of regard
  std::size_t on_object = 0;      // of those, on a scene object
  std::size_t no_head_pose = 0;   // events without a head pose
  std::size_t no_hit = 0;         // rays that hit nothing
  std::size_t back_face = 0;      // rays that met a one-sided surface from behind (eye inside an object?)
  std::size_t depth_flagged = 0;  // vergence estimates flagged (parallel, divergent, behind, too far)
};

// The scene side of the estimate: the scene, how it moves, its ray caster (updated per event),
// and which nodes are targets (empty: every node). Unused by the vergence method.
struct SceneView {
  const scene::Scene* scene = nullptr;
  const scene::Motion* motion = nullptr;
  scene::RayCaster* caster = nullptr;
  std::vector<char> accept;
};

// Fills point_of_regard, object, uv, local_point, depth_m, depth_sigma_m and por_status of each
// fixation, pursuit or dwell event. `view` may be null for the vergence method.
PorSummary LocateEvents(std::vector<ViewingEvent>* events, const SceneView* view, const PorOptions& options);

}  // namespace regard::gaze
