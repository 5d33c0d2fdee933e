#include "regard/scene/poses.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace regard::scene {

std::string PoseFileOptions::Check() const {
  if (!std::isfinite(offset_ms)) return "offset_ms: must be finite";
  if (!(std::abs(drift_ppm) < 1e5)) return "drift_ppm: must be within ±100000";
  if (!(pupil_marker_size_m >= 0)) return "pupil_marker_size_m: must be >= 0";
  return "";
}

namespace {

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

bool Number(const std::string& s, double* v) {
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return !s.empty() && *end == '\0' && std::isfinite(*v);
}

Timestamp Align(double seconds, const PoseFileOptions& o) {
  return FromSeconds(seconds * (1.0 + o.drift_ppm * 1e-6) + o.offset_ms * 1e-3);
}

Status Add(std::map<std::string, TimedPoses>* out, const std::string& node, Timestamp t, const Rigid3d& pose,
           const std::string& where) {
  TimedPoses& p = (*out)[node];
  if (!p.time.empty() && t <= p.time.back())
    return ParseError(where + "time goes backward (or repeats) for node '" + node + "'");
  p.time.push_back(t);
  p.world_from_node.push_back(pose);
  return OkStatus();
}

Result<Quatd> Quaternion(double x, double y, double z, double w, const std::string& where) {
  const Quatd q(w, x, y, z);
  const double n = glm::length(q);
  if (!(n > 1e-6)) return ParseError(where + "the quaternion has zero length");
  return q / n;
}

}  // namespace

namespace {

// The file's poses as it gives them (in its own frame), times aligned.
Result<std::map<std::string, TimedPoses>> ParsePoseFile(const std::string& path, const PoseFileOptions& o) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return NotFound(path + ": cannot open the pose file");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  std::map<std::string, TimedPoses> out;
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return ParseError(path + ": empty pose file");
  if (text[first] == '[') {
    nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_array()) return ParseError(path + ": not a JSON array of poses");
    for (std::size_t i = 0; i < j.size(); ++i) {
      const nlohmann::json& e = j[i];
      const std::string where = path + ": [" + std::to_string(i) + "]: ";
      auto vec = [&](const char* key, std::size_t n, double* v) -> Status {
        if (!e.contains(key) || !e[key].is_array() || e[key].size() != n)
          return ParseError(where + key + ": expected an array of " + std::to_string(n) + " numbers");
        for (std::size_t k = 0; k < n; ++k) {
          if (!e[key][k].is_number()) return ParseError(where + key + ": expected numbers");
          v[k] = e[key][k].get<double>();
        }
        return OkStatus();
      };
      if (!e.is_object()) return ParseError(where + "expected an object");
      if (!e.contains("node") || !e["node"].is_string()) return ParseError(where + "node: expected a string");
      double seconds;
      if (e.contains("time_s") && e["time_s"].is_number()) {
        seconds = e["time_s"].get<double>();
      } else if (e.contains("time_ns") && e["time_ns"].is_number()) {
        seconds = e["time_ns"].get<double>() * 1e-9;
      } else {
        return ParseError(where + "expected time_s or time_ns (a number)");
      }
      double p[3], q[4];
      REGARD_RETURN_IF_ERROR(vec("position", 3, p));
      REGARD_RETURN_IF_ERROR(vec("rotation", 4, q));
      REGARD_ASSIGN_OR_RETURN(Quatd rot, Quaternion(q[0], q[1], q[2], q[3], where));
      REGARD_RETURN_IF_ERROR(Add(&out, e["node"].get<std::string>(), Align(seconds, o),
                                 Rigid3d{rot, Vec3d(p[0], p[1], p[2])}, where));
    }
    if (out.empty()) return ParseError(path + ": no poses");
    return out;
  }
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<std::string> header = Split(line);
  const bool pupil = !header.empty() && header[0] == "timestamp";
  if (pupil) {
    const std::vector<std::string> want = {"timestamp",     "rotation_x",    "rotation_y",   "rotation_z",
                                           "translation_x", "translation_y", "translation_z"};
    for (std::size_t c = 0; c < want.size(); ++c)
      if (c >= header.size() || header[c] != want[c])
        return ParseError(path + ":1: column " + std::to_string(c + 1) + ": expected '" + want[c] +
                          "' (Pupil's head_pose_tracker_poses.csv)");
    if (!(o.pupil_marker_size_m > 0))
      return InvalidArgument(path +
                             ": a Pupil head-pose export is in marker-size units: give the markers' edge "
                             "length in metres (--pupil-marker-size-m)");
  } else {
    const std::vector<std::string> want = {"node", "px", "py", "pz", "qx", "qy", "qz", "qw"};
    if (header.size() != 9 || (header[0] != "time_s" && header[0] != "time_ns"))
      return ParseError(path +
                        ":1: expected the header time_s,node,px,py,pz,qx,qy,qz,qw (or time_ns,...), got '" +
                        line + "'");
    for (std::size_t c = 0; c < want.size(); ++c)
      if (header[c + 1] != want[c])
        return ParseError(path + ":1: column " + std::to_string(c + 2) + ": expected '" + want[c] +
                          "', got '" + header[c + 1] + "'");
  }
  const bool ns = !pupil && header[0] == "time_ns";
  // OpenCV camera axes (x right, y down, z forward) to the head frame (x right, y up, -z forward).
  const Quatd cv_from_head(0, 1, 0, 0);
  int no = 1;
  while (std::getline(in, line)) {
    ++no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> c = Split(line);
    const std::string where = path + ":" + std::to_string(no) + ": ";
    const std::size_t need = pupil ? 7 : 9;
    if (c.size() < need)
      return ParseError(where + "expected " + std::to_string(need) + " fields, got " +
                        std::to_string(c.size()));
    double v[8];
    const std::size_t first_number = pupil ? 0 : 0;
    for (std::size_t k = 0, col = first_number; k < (pupil ? 7u : 8u); ++k, ++col) {
      if (!pupil && col == 1) ++col;  // the node name
      if (!Number(c[col], &v[k]))
        return ParseError(where + "column " + std::to_string(col + 1) + ": expected a number, got '" +
                          c[col] + "'");
    }
    if (pupil) {
      const Vec3d rv(v[1], v[2], v[3]);
      const double angle = glm::length(rv);
      const Quatd model_from_cv = angle > 0 ? glm::angleAxis(angle, rv / angle) : Quatd(1, 0, 0, 0);
      const Rigid3d pose{glm::normalize(model_from_cv * cv_from_head),
                         Vec3d(v[4], v[5], v[6]) * o.pupil_marker_size_m};
      REGARD_RETURN_IF_ERROR(Add(&out, "head", Align(v[0], o), pose, where));
    } else {
      REGARD_ASSIGN_OR_RETURN(Quatd rot, Quaternion(v[4], v[5], v[6], v[7], where));
      const double seconds = ns ? v[0] * 1e-9 : v[0];
      REGARD_RETURN_IF_ERROR(
          Add(&out, c[1], Align(seconds, o), Rigid3d{rot, Vec3d(v[1], v[2], v[3])}, where));
    }
  }
  if (out.empty()) return ParseError(path + ": no poses");
  return out;
}

}  // namespace

Result<std::map<std::string, TimedPoses>> ReadPoseFile(const std::string& path, const PoseFileOptions& o) {
  if (std::string e = o.Check(); !e.empty()) return InvalidArgument("pose file options: " + e);
  REGARD_ASSIGN_OR_RETURN(auto poses, ParsePoseFile(path, o));
  if (o.world_from_tracker)
    for (auto& [node, track] : poses)
      for (Rigid3d& pose : track.world_from_node) pose = o.world_from_tracker->Apply(pose);
  return poses;
}

Result<std::vector<PoseTrack>> ReadNodeTracks(const Scene& scene, const std::string& path,
                                              const PoseFileOptions& options) {
  REGARD_ASSIGN_OR_RETURN(auto poses, ReadPoseFile(path, options));
  std::vector<PoseTrack> tracks;
  for (const auto& [node, p] : poses) {
    const int n = scene.FindNode(node);
    if (n < 0) return InvalidArgument(path + ": node '" + node + "' is not in " + scene.source_file);
    tracks.push_back(PoseTrack{n, p.time, p.world_from_node});
  }
  return tracks;
}

std::vector<PoseSample> ToPoseSamples(const TimedPoses& poses) {
  std::vector<PoseSample> out;
  out.reserve(poses.time.size());
  for (std::size_t i = 0; i < poses.time.size(); ++i)
    out.push_back({poses.time[i], poses.world_from_node[i]});
  return out;
}

}  // namespace regard::scene
