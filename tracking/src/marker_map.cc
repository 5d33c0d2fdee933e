#include "regard/tracking/marker_map.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "regard/scene/state.h"
#include "regard/tracking/markers.h"

namespace regard::tracking {

const Marker* MarkerMap::Find(const std::string& family, int id) const {
  for (const Marker& m : markers)
    if (m.id == id && m.family == family) return &m;
  return nullptr;
}

namespace {

constexpr char kPrefix[] = "marker_";

// family and id of a node named marker_<family>_<id>; false for other names. The id is the last
// `_`-separated part (families such as aruco4x4_50 hold a `_` of their own).
bool ParseMarkerName(const std::string& name, std::string* family, int* id) {
  if (name.rfind(kPrefix, 0) != 0) return false;
  const std::size_t last = name.rfind('_');
  if (last + 1 >= name.size() || last < sizeof(kPrefix) - 1) return false;
  *family = name.substr(sizeof(kPrefix) - 1, last - (sizeof(kPrefix) - 1));
  const char* begin = name.data() + last + 1;
  const char* end = name.data() + name.size();
  const auto [ptr, ec] = std::from_chars(begin, end, *id);
  return ec == std::errc() && ptr == end && !family->empty();
}

// The marker square of node `n`'s mesh, in the node's frame: centre and side.
Status SquareOf(const scene::Scene& s, const scene::Node& n, Vec3d* centre, double* side) {
  if (n.mesh < 0)
    return InvalidArgument("scene node '" + n.name + "': a marker node needs a mesh (its printed square)");
  const scene::Mesh& m = s.meshes[static_cast<std::size_t>(n.mesh)];
  if (m.positions.empty()) return InvalidArgument("scene node '" + n.name + "': its mesh has no vertices");
  Vec3d lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const Vec3f& p : m.positions) lo = glm::min(lo, Vec3d(p)), hi = glm::max(hi, Vec3d(p));
  const Vec3d size = hi - lo;
  *side = std::max(size.x, size.y);
  if (!(*side > 0) || !std::isfinite(*side))
    return InvalidArgument("scene node '" + n.name + "': its mesh spans no square in the node's x-y plane");
  if (size.z > 0.02 * *side)
    return InvalidArgument("scene node '" + n.name +
                           "': a marker's mesh must be flat in the node's x-y plane (it is " +
                           std::to_string(size.z) + " m deep)");
  if (std::abs(size.x - size.y) > 0.02 * *side)
    return InvalidArgument("scene node '" + n.name + "': a marker's mesh must be square (it is " +
                           std::to_string(size.x) + " × " + std::to_string(size.y) + " m)");
  *centre = 0.5 * (lo + hi);
  return OkStatus();
}

}  // namespace

Result<MarkerMap> MarkerMapFromScene(const scene::Scene& s) {
  MarkerMap map;
  const scene::SceneState rest = scene::RestState(s);
  for (std::size_t i = 0; i < s.nodes.size(); ++i) {
    const scene::Node& n = s.nodes[i];
    Marker m;
    if (!ParseMarkerName(n.name, &m.family, &m.id)) continue;
    if (!IsMarkerFamily(m.family))
      return InvalidArgument("scene node '" + n.name + "': unknown marker family '" + m.family +
                             "' (expected one of " + MarkerFamilyNames() + ")");
    if (const Marker* other = map.Find(m.family, m.id))
      return InvalidArgument("scene nodes '" + other->node + "' and '" + n.name + "' are both marker " +
                             m.family + " " + std::to_string(m.id) + "; each printed marker is one node");
    Vec3d c(0.0);
    double side = 0;
    REGARD_RETURN_IF_ERROR(SquareOf(s, n, &c, &side));
    const scene::Mat4d& w = rest.world_from_node[i];
    const double h = side / 2;
    const Vec3d local[4] = {c + Vec3d(-h, h, 0), c + Vec3d(h, h, 0), c + Vec3d(h, -h, 0),
                            c + Vec3d(-h, -h, 0)};
    for (int k = 0; k < 4; ++k) m.corners[static_cast<std::size_t>(k)] = Vec3d(w * glm::dvec4(local[k], 1.0));
    // The printed side in the world (the node's scale included).
    m.side_m = glm::distance(m.corners[0], m.corners[1]);
    m.node = n.name;
    map.markers.push_back(std::move(m));
  }
  if (map.markers.empty())
    return InvalidArgument(
        "the scene has no markers: name each printed marker's node marker_<family>_<id> (e.g. "
        "marker_apriltag36h11_3), its mesh the printed square in the node's x-y plane, facing +Z");
  return map;
}

}  // namespace regard::tracking
