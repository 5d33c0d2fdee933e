// World gaze rays: the head pose (world_from_head) times the eye-in-head rays, per eye and
// cyclopean (from the midpoint of the eyes along the mean of their directions).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "regard/core/viewing_event.h"
#include "regard/scene/raycast.h"

namespace regard::gaze {

// Which ray lands on the scene: the cyclopean one, or the dominant eye's.
enum class RayEye : std::uint8_t { kCyclopean, kLeft, kRight };
// "cyclopean", "left", "right"; and the eye of a name (false for a name that is none).
const char* ToString(RayEye eye);
bool ParseRayEye(const std::string& name, RayEye* out);

struct WorldRays {
  std::optional<scene::Ray> left, right, cyclopean;  // world frame, unit directions
};

// The rays of a viewing event. Needs its head pose; without eye origins the rays start at the head
// frame's origin; without per-eye directions the cyclopean ray follows the event's mean direction.
// Returns no rays when the event has no head pose (eye-in-head data alone cannot reach the scene).
WorldRays RaysOf(const ViewingEvent& event);

}  // namespace regard::gaze
