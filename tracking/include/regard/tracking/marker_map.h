// Where a room's printed fiducial markers are: each marker's four corners in the scene's world frame.
//
// From a scene (MarkerMapFromScene): every node named `marker_<family>_<id>` is a marker — family one
// of MarkerFamilies() (markers.h), e.g. `marker_apriltag36h11_3` or `marker_aruco4x4_50_12` — whose
// mesh is the printed square (its black border's outer edge, the white margin around it left out)
// in the node's own x-y plane, facing +Z (as scene/shapes.h's Rectangle and a Blender plane rotated
// upright). Its side is the larger extent of the mesh's x and y; a mesh that is not square (within
// 2 %) or not flat is refused, naming the node. Corners are in OpenCV's order as the marker is read:
// top-left, top-right, bottom-right, bottom-left, seen from the front with the node's +Y up.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "regard/core/geometry.h"
#include "regard/core/status.h"
#include "regard/scene/scene.h"

namespace regard::tracking {

struct Marker {
  std::string family;  // MarkerFamilies()' name
  int id = 0;
  std::array<Vec3d, 4> corners{};  // world, metres: top-left, top-right, bottom-right, bottom-left
  double side_m = 0;
  std::string node;  // the scene node it came from ("" where it came from elsewhere)
};

struct MarkerMap {
  std::vector<Marker> markers;
  // The marker of `family` with `id`, or null.
  const Marker* Find(const std::string& family, int id) const;
};

// The markers among the scene's nodes (at rest: the scene's own transforms, not its animations).
// A scene without any is an error that says how markers are named; two nodes for one marker, an
// unknown family or a bad mesh are errors naming the node.
Result<MarkerMap> MarkerMapFromScene(const scene::Scene& scene);

// A marker map from a YAML file (world frame, metres): a list under `markers`, each with `family`,
// `id` and either its four `corners` ([x, y, z] each, in Marker::corners' order) or its `centre`,
// the unit `normal` it faces along, its `up` (the printed top's direction, at right angles to the
// normal) and `side_m`:
//   markers:
//     - {family: apriltag36h11, id: 3, centre: [0, 1.3, -3.5], normal: [0, 0, 1], up: [0, 1, 0],
//        side_m: 0.15}
//     - family: apriltag36h11
//       id: 4
//       corners: [[-0.9, 1.4, -3.5], [-0.7, 1.4, -3.5], [-0.7, 1.2, -3.5], [-0.9, 1.2, -3.5]]
// Or, for a file whose name ends in .csv, a marker a row under one of two headers:
//   family,id,cx,cy,cz,nx,ny,nz,ux,uy,uz,side_m          (centre, normal, up, side)
//   family,id,tl_x,tl_y,tl_z,tr_x,...,bl_z                (the four corners, as above)
// Errors name the file, the line and the key (or column): an unknown key (with the nearest known
// one), an unknown family, a marker listed twice, corners that are not a square (sides and
// diagonals within 2 %, flat), a normal and up not at right angles (within about 1°).
Result<MarkerMap> ReadMarkerMap(const std::string& path);

}  // namespace regard::tracking
