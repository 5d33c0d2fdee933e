// A scene camera's intrinsics from a video of a printed ChArUco board (a chessboard with ArUco
// markers in its white squares, so that a board seen in part still counts), as `regard
// calibrate-camera` writes them: OpenCV's calibrateCamera (radial-tangential) or its fisheye model.
//
// Film the board from 30–80 cm, tilted by 30° or more in turn to each side, up and down, and moved
// into each corner of the picture; a minute is plenty. Views come from frames where enough of the
// board's inner corners were found, spread over the video; too few views, or views that all see the
// board from about the same direction (the focal length cannot be told from the distance then), are
// refused with the reason.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "regard/core/status.h"
#include "regard/tracking/camera.h"
#include "regard/tracking/scene_video.h"

namespace regard::tracking {

struct CharucoBoard {
  int squares_x = 7, squares_y = 5;  // chessboard squares across and down
  double square_m = 0.04;            // a square's side as printed (metres)
  double marker_m = 0.03;            // the ArUco marker's side inside a white square
  std::string family = "aruco4x4_50";
  std::string Check() const;  // "" or "field: rule"
  int InnerCorners() const { return (squares_x - 1) * (squares_y - 1); }
};

struct CameraCalibrationOptions {
  CharucoBoard board;
  LensModel model = LensModel::kRadialTangential;
  std::size_t max_views = 60;  // views spread evenly over those found (calibration time grows with them)
  std::size_t min_views = 10;  // fewer: refused
  int min_corners = 12;        // inner corners a frame must show to be a view
  // The views' board normals must differ by at least this much somewhere (degrees); less: refused.
  double min_tilt_spread_deg = 20;
  std::string Check() const;  // "" or "field: rule"
};

struct CameraCalibration {
  CameraIntrinsics camera;
  double rms_px = 0;           // the inner corners' reprojection RMS over the views used
  std::size_t frames = 0;      // frames read
  std::size_t found = 0;       // frames that showed enough of the board
  std::size_t views = 0;       // views used
  double tilt_spread_deg = 0;  // the largest angle between two views' board normals
};

// The camera's intrinsics from every frame of `video` (progress: frames read, frame count).
Result<CameraCalibration> CalibrateCamera(SceneVideoReader& video, const CameraCalibrationOptions& options,
                                          const std::function<void(std::size_t, std::size_t)>& progress = {});

// The board as printed: an 8-bit grey image `pixels_per_square` a square, with a white margin of
// one square (for tests and for printing).
Result<std::vector<std::uint8_t>> DrawCharucoBoard(const CharucoBoard& board, int pixels_per_square,
                                                   int* width, int* height);

}  // namespace regard::tracking
