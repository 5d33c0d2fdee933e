// A scene camera: its intrinsics (pinhole and lens distortion, in OpenCV's models) and its frame.
//
// Frames: the camera's own frame here is OpenCV's — x right, y down, z forward (into the picture),
// metres — the frame that pixels are projected from. regard's head frame is a glTF camera's (x right,
// y up, −z forward); `HeadFromCamera()` turns one into the other. Pixels: (0, 0) is the centre of
// the top-left pixel (OpenCV's convention), x to the right, y down.
#pragma once

#include <string>
#include <vector>

#include "regard/core/geometry.h"
#include "regard/core/status.h"

namespace regard::tracking {

enum class LensModel : std::uint8_t {
  kRadialTangential,  // Brown–Conrady: k1 k2 p1 p2 [k3 [k4 k5 k6]] (OpenCV's default model)
  kFisheye,           // equidistant: k1 k2 k3 k4 (OpenCV's fisheye module)
};
const char* ToString(LensModel m);

struct CameraIntrinsics {
  int width = 0, height = 0;              // the image's pixels
  double fx = 0, fy = 0, cx = 0, cy = 0;  // focal lengths and principal point, pixels
  LensModel model = LensModel::kRadialTangential;
  std::vector<double> distortion;  // the model's coefficients in OpenCV's order; empty: none
  std::string Check() const;       // "" or "field: rule"
};

// A camera's intrinsics from a file, by its content:
//  - regard's YAML: `width`, `height`, `fx`, `fy`, `cx`, `cy` (pixels), `model` (radial-tangential,
//    the default, or fisheye) and `distortion` (the model's coefficients in OpenCV's order);
//  - Pupil Core's world.intrinsics (msgpack): its one camera's camera_matrix, dist_coefs, resolution
//    and cam_type (radial or fisheye);
//  - Tobii Pro Glasses 3's recording.g3 (JSON): scenecamera.camera-calibration's focal-length,
//    principal-point, radial-distortion (k1 k2 k3), tangential-distortion (p1 p2) and resolution.
// Errors name the file, the line where there is one, the key and what was expected.
Result<CameraIntrinsics> ReadCameraIntrinsics(const std::string& path);
// The intrinsics as regard's YAML (what ReadCameraIntrinsics reads back to the same doubles).
std::string CameraIntrinsicsYaml(const CameraIntrinsics& camera);

// The pixel a point in the camera frame (metres, z > 0) falls on, with the lens's distortion.
Vec2d Project(const CameraIntrinsics& camera, const Vec3d& point_in_camera);

// head_from_camera: OpenCV's camera frame into regard's head frame (y and z turned round).
Rigid3d HeadFromCamera();

}  // namespace regard::tracking
