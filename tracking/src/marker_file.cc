// The marker map's YAML file (marker_map.h, ReadMarkerMap).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>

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

// The corners of a square of `side` at `centre`, facing `normal`, its top toward `up`; "" or why not
// (a zero vector, up not at right angles to the normal within about 1°, a side not > 0).
std::string CornersFromCentre(const Vec3d& centre, Vec3d normal, Vec3d up, double side,
                              std::array<Vec3d, 4>* out, std::string* key) {
  if (!(side > 0) || !std::isfinite(side)) return *key = "side_m", "must be > 0 (metres)";
  if (!(glm::length(normal) > 0)) return *key = "normal", "must not be zero";
  if (!(glm::length(up) > 0)) return *key = "up", "must not be zero";
  normal = glm::normalize(normal), up = glm::normalize(up);
  if (std::abs(glm::dot(normal, up)) > 0.02)
    return *key = "up", "must be at right angles to the normal (within about 1°)";
  up = glm::normalize(up - glm::dot(up, normal) * normal);
  const Vec3d right = glm::cross(up, normal), h = 0.5 * side * right, v = 0.5 * side * up;
  *out = {centre - h + v, centre + h + v, centre + h - v, centre - h - v};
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
    std::string key;
    if (const std::string why = CornersFromCentre(centre, normal, up, side, &m.corners, &key); !why.empty())
      return w.Error(n[key], at + "." + key, why);
  }
  m.side_m = glm::distance(m.corners[0], m.corners[1]);
  return m;
}

// Markers from CSV: a header of one of the two forms, then a marker a row.
const std::vector<std::string> kCentreColumns = {"family", "id", "cx", "cy", "cz", "nx",
                                                 "ny",     "nz", "ux", "uy", "uz", "side_m"};
const std::vector<std::string> kCornerColumns = {"family", "id",   "tl_x", "tl_y", "tl_z", "tr_x", "tr_y",
                                                 "tr_z",   "br_x", "br_y", "br_z", "bl_x", "bl_y", "bl_z"};

std::string HeaderOf(const std::vector<std::string>& columns) {
  std::string out;
  for (const std::string& c : columns) out += (out.empty() ? "" : ",") + c;
  return out;
}

std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while (true) {
    const std::size_t end = std::min(line.find(',', at), line.size());
    std::string cell = line.substr(at, end - at);
    while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\r')) cell.pop_back();
    while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
    out.push_back(cell);
    if (end == line.size()) return out;
    at = end + 1;
  }
}

Result<MarkerMap> ReadMarkerCsv(const std::string& path, const std::string& text) {
  std::vector<std::string> lines;
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    lines.push_back(text.substr(at, end - at));
    at = end + 1;
  }
  if (lines.empty()) return ParseError(path + ": empty (expected a header and a marker a row)");
  const std::vector<std::string> header = Cells(lines[0]);
  const bool centre = header == kCentreColumns, corners = header == kCornerColumns;
  if (!centre && !corners)
    return ParseError(path + ":1: expected the header " + HeaderOf(kCentreColumns) +
                      " (centre, normal, up, side) or " + HeaderOf(kCornerColumns) + " (the corners)");
  MarkerMap map;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> c = Cells(lines[i]);
    if (c.size() == 1 && c[0].empty()) continue;
    const std::string where = path + ":" + std::to_string(i + 1) + ": ";
    if (c.size() != header.size())
      return ParseError(where + std::to_string(c.size()) + " columns, the header has " +
                        std::to_string(header.size()));
    Marker m;
    m.family = c[0];
    if (!IsMarkerFamily(m.family))
      return ParseError(where + "family: unknown '" + Excerpt(m.family) + "' (expected one of " +
                        MarkerFamilyNames() + ")");
    std::vector<double> v(c.size(), 0);
    for (std::size_t k = 1; k < c.size(); ++k) {
      const auto [end, ec] = std::from_chars(c[k].data(), c[k].data() + c[k].size(), v[k]);
      if (ec != std::errc() || end != c[k].data() + c[k].size() || !std::isfinite(v[k]))
        return ParseError(where + header[k] + ": expected a number, got '" + Excerpt(c[k]) + "'");
    }
    if (v[1] != std::floor(v[1]) || v[1] < 0 || v[1] > 1e6)
      return ParseError(where + "id: expected a whole number >= 0");
    m.id = static_cast<int>(v[1]);
    if (centre) {
      std::string key;
      const std::string why = CornersFromCentre(Vec3d(v[2], v[3], v[4]), Vec3d(v[5], v[6], v[7]),
                                                Vec3d(v[8], v[9], v[10]), v[11], &m.corners, &key);
      if (!why.empty()) return ParseError(where + key + ": " + why);
    } else {
      for (std::size_t k = 0; k < 4; ++k) m.corners[k] = Vec3d(v[2 + 3 * k], v[3 + 3 * k], v[4 + 3 * k]);
      if (const std::string why = NotASquare(m.corners); !why.empty())
        return ParseError(where + "corners: " + why);
    }
    m.side_m = glm::distance(m.corners[0], m.corners[1]);
    if (map.Find(m.family, m.id))
      return ParseError(where + "marker " + m.family + " " + std::to_string(m.id) + " is listed twice");
    map.markers.push_back(std::move(m));
  }
  if (map.markers.empty()) return ParseError(path + ": no marker (expected a marker a row after the header)");
  return map;
}

}  // namespace

Result<MarkerMap> ReadMarkerMap(const std::string& path) {
  REGARD_ASSIGN_OR_RETURN(const std::string text, ReadWholeFile(path, kMaxBytes));
  if (std::filesystem::path(path).extension() == ".csv") return ReadMarkerCsv(path, text);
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
