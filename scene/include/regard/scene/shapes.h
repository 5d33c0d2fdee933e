// Simple shapes built in code, for surfaces a study has no model of: the sphere a 360° video is
// shown on, a wall or a screen. Each has TEXCOORD_0 (equirectangular for the sphere: u around,
// v from the top), so it can be a target.
#pragma once

#include <string>

#include "regard/scene/scene.h"

namespace regard::scene {

// A UV sphere of `radius` metres around its node's origin; u = azimuth / 360° starting at +X and
// turning toward +Z, v = polar angle / 180° from +Y. Its triangles face outward (an object), or
// inward (`inward`: the surface a 360° video is shown on, seen from inside). Rays hit both sides;
// the front side matters where back faces get no attention.
Mesh UvSphere(double radius, int slices = 96, int stacks = 48, bool inward = false);

// A w × h metre rectangle in the node's x-y plane, facing +Z, UVs from (0, 0) at the lower left.
Mesh Rectangle(double width, double height);

// Appends a root node named `name` showing `mesh` at `translation`; returns the node's index.
int AddNode(Scene* scene, Mesh mesh, const std::string& name, const Vec3d& translation);

}  // namespace regard::scene
