// Camera intrinsics files (camera.h, ReadCameraIntrinsics): regard's YAML, Pupil Core's
// world.intrinsics and Tobii Glasses 3's recording.g3.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "regard/core/files.h"
#include "regard/core/suggest.h"
#include "regard/tracking/camera.h"

namespace regard::tracking {

namespace {

constexpr std::uint64_t kMaxBytes = 16u << 20;  // a recording.g3 is a few KB

Status Checked(const std::string& path, CameraIntrinsics* c) {
  if (std::string e = c->Check(); !e.empty()) return ParseError(path + ": " + e);
  return OkStatus();
}

Result<CameraIntrinsics> FromYaml(const std::string& path, const std::string& text) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return ParseError(path + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  const auto error = [&](const YAML::Node& at, const std::string& key, const std::string& what) {
    return ParseError(path + ":" + std::to_string(at.Mark().line + 1) + ": " + key + ": " + what);
  };
  if (!root.IsMap())
    return ParseError(path + ": expected a map of width, height, fx, fy, cx, cy, model and distortion");
  static const std::vector<std::string> kKeys = {"width", "height", "fx",    "fy",
                                                 "cx",    "cy",     "model", "distortion"};
  for (const auto& kv : root)
    if (std::find(kKeys.begin(), kKeys.end(), kv.first.Scalar()) == kKeys.end())
      return error(kv.first, kv.first.Scalar(), "unknown key" + DidYouMean(kv.first.Scalar(), kKeys));
  CameraIntrinsics c;
  for (const char* key : {"width", "height"}) {
    if (!root[key]) return error(root, key, "missing (the image's pixels)");
    try {
      (key[0] == 'w' ? c.width : c.height) = root[key].as<int>();
    } catch (const YAML::Exception&) {
      return error(root[key], key, "expected a whole number of pixels");
    }
  }
  for (const auto& [key, value] :
       {std::pair{"fx", &c.fx}, std::pair{"fy", &c.fy}, std::pair{"cx", &c.cx}, std::pair{"cy", &c.cy}}) {
    if (!root[key]) return error(root, key, "missing (pixels)");
    try {
      *value = root[key].as<double>();
    } catch (const YAML::Exception&) {
      return error(root[key], key, "expected a number (pixels)");
    }
  }
  if (root["model"]) {
    const std::string m = root["model"].Scalar();
    if (m == "fisheye")
      c.model = LensModel::kFisheye;
    else if (m != "radial-tangential")
      return error(root["model"], "model", "expected radial-tangential or fisheye, got '" + Excerpt(m) + "'");
  }
  if (const YAML::Node d = root["distortion"]) {
    if (!d.IsSequence()) return error(d, "distortion", "expected a list of numbers (OpenCV's order)");
    for (std::size_t i = 0; i < d.size(); ++i) {
      try {
        c.distortion.push_back(d[i].as<double>());
      } catch (const YAML::Exception&) {
        return error(d[i], "distortion", "expected a list of numbers (OpenCV's order)");
      }
    }
  }
  REGARD_RETURN_IF_ERROR(Checked(path, &c));
  return c;
}

// Tobii Pro Glasses 3: recording.g3's scenecamera.camera-calibration.
Result<CameraIntrinsics> FromG3(const std::string& path, const std::string& text) {
  const nlohmann::json root = nlohmann::json::parse(text, nullptr, false);
  if (root.is_discarded()) return ParseError(path + ": not valid JSON");
  const std::string at = "scenecamera.camera-calibration";
  if (!root.is_object() || !root.contains("scenecamera") || !root["scenecamera"].is_object() ||
      !root["scenecamera"].contains("camera-calibration") ||
      !root["scenecamera"]["camera-calibration"].is_object())
    return ParseError(path + ": " + at +
                      ": missing (a Glasses 3 recording.g3 carries the scene camera's calibration there)");
  const nlohmann::json& cal = root["scenecamera"]["camera-calibration"];
  const auto numbers = [&](const char* key, std::size_t n, std::vector<double>* out) -> Status {
    const std::string where = path + ": " + at + "." + key + ": ";
    if (!cal.contains(key) || !cal[key].is_array() || cal[key].size() != n)
      return ParseError(where + "expected " + std::to_string(n) + " numbers");
    for (const auto& v : cal[key]) {
      if (!v.is_number()) return ParseError(where + "expected " + std::to_string(n) + " numbers");
      out->push_back(v.get<double>());
    }
    return OkStatus();
  };
  std::vector<double> focal, principal, radial, tangential, resolution;
  REGARD_RETURN_IF_ERROR(numbers("focal-length", 2, &focal));
  REGARD_RETURN_IF_ERROR(numbers("principal-point", 2, &principal));
  REGARD_RETURN_IF_ERROR(numbers("radial-distortion", 3, &radial));
  REGARD_RETURN_IF_ERROR(numbers("tangential-distortion", 2, &tangential));
  REGARD_RETURN_IF_ERROR(numbers("resolution", 2, &resolution));
  if (cal.contains("skew") && cal["skew"].is_number() &&
      std::abs(cal["skew"].get<double>()) > 1e-6 * focal[0])
    return ParseError(path + ": " + at + ".skew: " + ExactText(cal["skew"].get<double>()) +
                      " (a skewed pixel grid is not supported; expected 0)");
  CameraIntrinsics c;
  if (!(resolution[0] >= 1 && resolution[0] <= 1e5 && resolution[1] >= 1 && resolution[1] <= 1e5))
    return ParseError(path + ": " + at + ".resolution: expected two pixel counts");
  c.width = static_cast<int>(resolution[0]), c.height = static_cast<int>(resolution[1]);
  c.fx = focal[0], c.fy = focal[1], c.cx = principal[0], c.cy = principal[1];
  c.distortion = {radial[0], radial[1], tangential[0], tangential[1], radial[2]};
  REGARD_RETURN_IF_ERROR(Checked(path, &c));
  return c;
}

// A list of numbers, flattened one level (Pupil writes [[k1, k2, ...]] and rows of the matrix).
bool Numbers(const nlohmann::json& j, std::vector<double>* out) {
  if (!j.is_array()) return false;
  for (const auto& v : j) {
    if (v.is_array()) {
      if (!Numbers(v, out)) return false;
    } else if (v.is_number()) {
      out->push_back(v.get<double>());
    } else {
      return false;
    }
  }
  return true;
}

// Pupil Core's world.intrinsics (msgpack): {"version": 1, "(w, h)": {"camera_matrix": 3 × 3,
// "dist_coefs": [[...]], "resolution": [w, h], "cam_type": "radial" or "fisheye"}}; one camera
// resolution in the file.
Result<CameraIntrinsics> FromPupil(const std::string& path, const std::string& bytes) {
  const nlohmann::json root = nlohmann::json::from_msgpack(bytes, true, false);
  if (root.is_discarded() || !root.is_object())
    return ParseError(path + ": not a msgpack map (Pupil's world.intrinsics)");
  const nlohmann::json* cam = nullptr;
  std::size_t found = 0;
  for (const auto& [key, value] : root.items())
    if (!key.empty() && key.front() == '(' && value.is_object()) cam = &value, ++found;
  if (found != 1)
    return ParseError(path + ": " + std::to_string(found) +
                      " cameras (keys \"(width, height)\"); expected the scene camera's one");
  std::vector<double> k, d, res;
  if (!cam->contains("camera_matrix") || !Numbers((*cam)["camera_matrix"], &k) || k.size() != 9)
    return ParseError(path + ": camera_matrix: expected 3 rows of 3 numbers");
  if (!cam->contains("dist_coefs") || !Numbers((*cam)["dist_coefs"], &d))
    return ParseError(path + ": dist_coefs: expected a list of numbers");
  if (!cam->contains("resolution") || !Numbers((*cam)["resolution"], &res) || res.size() != 2 ||
      !(res[0] >= 1 && res[0] <= 1e5 && res[1] >= 1 && res[1] <= 1e5))
    return ParseError(path + ": resolution: expected [width, height]");
  CameraIntrinsics c;
  c.width = static_cast<int>(res[0]), c.height = static_cast<int>(res[1]);
  c.fx = k[0], c.cx = k[2], c.fy = k[4], c.cy = k[5];
  const std::string type = cam->value("cam_type", std::string("radial"));
  if (type == "fisheye")
    c.model = LensModel::kFisheye;
  else if (type != "radial")
    return ParseError(path + ": cam_type: expected radial or fisheye, got '" + Excerpt(type) + "'");
  c.distortion = d;
  REGARD_RETURN_IF_ERROR(Checked(path, &c));
  return c;
}

}  // namespace

Result<CameraIntrinsics> ReadCameraIntrinsics(const std::string& path) {
  REGARD_ASSIGN_OR_RETURN(const std::string text, ReadWholeFile(path, kMaxBytes));
  // A msgpack map (fixmap, map 16, map 32) is Pupil's; YAML and JSON begin with text.
  const auto first_byte = text.empty() ? 0 : static_cast<unsigned char>(text[0]);
  if ((first_byte >= 0x80 && first_byte <= 0x8f) || first_byte == 0xde || first_byte == 0xdf)
    return FromPupil(path, text);
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '{' && text.find("\"scenecamera\"") != std::string::npos)
    return FromG3(path, text);
  return FromYaml(path, text);
}

std::string CameraIntrinsicsYaml(const CameraIntrinsics& c) {
  std::string out = "width: " + std::to_string(c.width) + "\nheight: " + std::to_string(c.height) +
                    "\nfx: " + ExactText(c.fx) + "\nfy: " + ExactText(c.fy) + "\ncx: " + ExactText(c.cx) +
                    "\ncy: " + ExactText(c.cy) + "\nmodel: " + ToString(c.model) + "\ndistortion: [";
  for (std::size_t i = 0; i < c.distortion.size(); ++i) out += (i ? ", " : "") + ExactText(c.distortion[i]);
  return out + "]\n";
}

}  // namespace regard::tracking
