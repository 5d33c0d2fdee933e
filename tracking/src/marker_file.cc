// The marker map's YAML file (marker_map.h, ReadMarkerMap).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

#include "regard/core/files.h"
#include "regard/core/suggest.h"
#include "regard/tracking/marker_map.h"
#include "regard/tracking/markers.h"

namespace regard::tracking {

namespace {

constexpr std::uint64_t kMaxBytes = 64u << 20;  // a map of thousands of markers is a few hundred KB

// Errors as "<file>:<line>: <key>: <what>".
struct Where {
  std::string path;
  Status Error(const YAML::Node& at, const std::string& key, const std::string& what) const {
    const YAML::Mark m = at.Mark();
    return ParseError(path + ":" + std::to_string(m.line + 1) + ": " + key + ": " + what);
  }
};

Result<Vec3d> Point(const Where& w, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence() || n.size() != 3) return w.Error(n, key, "expected [x, y, z] (metres)");
  Vec3d p(0.0);
  for (int k = 0; k < 3; ++k) {
    try {
      p[k] = n[static_cast<std::size_t>(k)].as<double>();
    } catch (const YAML::Exception&) {
      return w.Error(n, key, "expected [x, y, z] (metres), got a value that is not a number");
    }
    if (!std::isfinite(p[k])) return w.Error(n, key, "expected finite numbers");
  }
  return p;
}

// The corners of a square: four sides within 2 % of each other, the diagonals too, flat within 2 %.
std::string NotASquare(const std::array<Vec3d, 4>& c) {
  double sides[4], mean = 0;
  for (int k = 0; k < 4; ++k)
    mean += sides[k] =
        glm::distance(c[static_cast<std::size_t>(k)], c[static_cast<std::size_t>((k + 1) % 4)]);
  mean /= 4;
  if (!(mean > 0)) return "the corners coincide";
  for (double s : sides)
    if (std::abs(s - mean) > 0.02 * mean) return "the four sides differ by more than 2 % (not a square)";
  if (std::abs(glm::distance(c[0], c[2]) - glm::distance(c[1], c[3])) > 0.02 * mean)
    return "the diagonals differ by more than 2 % (not a square)";
  const Vec3d n = glm::normalize(glm::cross(c[1] - c[0], c[3] - c[0]));
  if (std::abs(glm::dot(c[2] - c[0], n)) > 0.02 * mean) return "the corners do not lie in one plane";
  return "";
}

Result<Marker> ParseMarker(const Where& w, const YAML::Node& n, std::size_t index) {
  const std::string at = "markers[" + std::to_string(index) + "]";
  if (!n.IsMap())
    return w.Error(n, at, "expected a map (family, id, and corners or centre/normal/up/side_m)");
  static const std::vector<std::string> kKeys = {"family", "id", "corners", "centre",
                                                 "normal", "up", "side_m"};
  for (const auto& kv : n) {
    const std::string key = kv.first.Scalar();
    if (std::find(kKeys.begin(), kKeys.end(), key) == kKeys.end())
      return w.Error(kv.first, at + "." + key, "unknown key" + DidYouMean(key, kKeys));
  }
  Marker m;
  if (!n["family"] || !n["family"].IsScalar())
    return w.Error(n, at + ".family", "missing (e.g. apriltag36h11)");
  m.family = n["family"].Scalar();
  if (!IsMarkerFamily(m.family))
    return w.Error(n["family"], at + ".family",
                   "unknown family '" + m.family + "' (expected one of " + MarkerFamilyNames() + ")");
  try {
    if (!n["id"]) return w.Error(n, at + ".id", "missing (the marker's number in its family)");
    m.id = n["id"].as<int>();
  } catch (const YAML::Exception&) {
    return w.Error(n["id"], at + ".id", "expected a whole number");
  }
  if (m.id < 0) return w.Error(n["id"], at + ".id", "must be >= 0");
  if (n["corners"]) {
    for (const char* k : {"centre", "normal", "up", "side_m"})
      if (n[k]) return w.Error(n[k], at + "." + k, "give corners or centre/normal/up/side_m, not both");
    const YAML::Node c = n["corners"];
    if (!c.IsSequence() || c.size() != 4)
      return w.Error(c, at + ".corners",
                     "expected four [x, y, z] (top-left, top-right, bottom-right, bottom-left)");
    for (std::size_t k = 0; k < 4; ++k) {
      REGARD_ASSIGN_OR_RETURN(m.corners[k], Point(w, c[k], at + ".corners"));
    }
    if (const std::string why = NotASquare(m.corners); !why.empty()) return w.Error(c, at + ".corners", why);
  } else {
    for (const char* k : {"centre", "normal", "up", "side_m"})
      if (!n[k]) return w.Error(n, at + "." + k, "missing (or give the four corners)");
    REGARD_ASSIGN_OR_RETURN(const Vec3d centre, Point(w, n["centre"], at + ".centre"));
    REGARD_ASSIGN_OR_RETURN(Vec3d normal, Point(w, n["normal"], at + ".normal"));
    REGARD_ASSIGN_OR_RETURN(Vec3d up, Point(w, n["up"], at + ".up"));
    double side = 0;
    try {
      side = n["side_m"].as<double>();
    } catch (const YAML::Exception&) {
      return w.Error(n["side_m"], at + ".side_m", "expected a number (metres)");
    }
    if (!(side > 0) || !std::isfinite(side))
      return w.Error(n["side_m"], at + ".side_m", "must be > 0 (metres)");
    if (!(glm::length(normal) > 0)) return w.Error(n["normal"], at + ".normal", "must not be zero");
    if (!(glm::length(up) > 0)) return w.Error(n["up"], at + ".up", "must not be zero");
    normal = glm::normalize(normal), up = glm::normalize(up);
    if (std::abs(glm::dot(normal, up)) > 0.02)
      return w.Error(n["up"], at + ".up", "must be at right angles to the normal (within about 1°)");
    up = glm::normalize(up - glm::dot(up, normal) * normal);
    const Vec3d right = glm::cross(up, normal), h = 0.5 * side * right, v = 0.5 * side * up;
    m.corners = {centre - h + v, centre + h + v, centre + h - v, centre - h - v};
  }
  m.side_m = glm::distance(m.corners[0], m.corners[1]);
  return m;
}

}  // namespace

Result<MarkerMap> ReadMarkerMap(const std::string& path) {
  REGARD_ASSIGN_OR_RETURN(const std::string text, ReadWholeFile(path, kMaxBytes));
  const Where w{path};
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return ParseError(path + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root.IsMap() || !root["markers"])
    return ParseError(path +
                      ": expected a map with a list under 'markers' (each: family, id, corners or "
                      "centre/normal/up/side_m)");
  for (const auto& kv : root)
    if (kv.first.Scalar() != "markers")
      return w.Error(kv.first, kv.first.Scalar(), "unknown key" + DidYouMean(kv.first.Scalar(), {"markers"}));
  const YAML::Node list = root["markers"];
  if (!list.IsSequence() || list.size() == 0)
    return w.Error(list, "markers", "expected a list of one marker or more");
  MarkerMap map;
  for (std::size_t i = 0; i < list.size(); ++i) {
    REGARD_ASSIGN_OR_RETURN(Marker m, ParseMarker(w, list[i], i));
    if (map.Find(m.family, m.id))
      return w.Error(list[i], "markers[" + std::to_string(i) + "]",
                     "marker " + m.family + " " + std::to_string(m.id) + " is listed twice");
    map.markers.push_back(std::move(m));
  }
  return map;
}

}  // namespace regard::tracking
