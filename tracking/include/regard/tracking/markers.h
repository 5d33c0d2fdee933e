// Fiducial markers in a camera image: ArUco and AprilTag families (OpenCV's aruco), corners found
// to subpixel precision.
//
// Family names: aruco4x4_50, aruco4x4_100, aruco4x4_250, aruco4x4_1000 (and 5x5, 6x6, 7x7 likewise),
// aruco_original, apriltag16h5, apriltag25h9, apriltag36h10, apriltag36h11 (Pupil Labs' head pose
// tracker prints apriltag36h11).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "regard/core/geometry.h"
#include "regard/core/status.h"

namespace regard::tracking {

bool IsMarkerFamily(const std::string& family);
std::string MarkerFamilyNames();  // every family, comma-separated (for messages)

// An 8-bit grey image, row-major, `stride` bytes a row; not owned.
struct GrayImage {
  int width = 0, height = 0;
  std::size_t stride = 0;
  const std::uint8_t* pixels = nullptr;
};

// One marker seen: its id and its four corners in the image (pixels, (0, 0) the centre of the
// top-left pixel), in the order of Marker::corners (top-left, top-right, bottom-right, bottom-left
// of the marker as printed).
struct MarkerSighting {
  int id = 0;
  std::array<Vec2d, 4> corners{};
};

struct DetectOptions {
  // Corners refined to subpixel precision on the image's gradients (OpenCV's CORNER_REFINE_SUBPIX);
  // false: the contour's corners as found.
  bool subpixel = true;
  // The refinement's window: pixels on each side of a corner. Small, so that on markers a few dozen
  // pixels wide the window stays within the black border and its white margin: with OpenCV's 5, the
  // code's cells next to the border pulled corners of 35-pixel markers 0.8 px off; with 3, 0.26 px
  // at most (tracking/src/pose_test.cc).
  int window_px = 3;
  std::string Check() const;  // "" or "field: rule"
};

// The markers of `family` in the image, in the order found. An unknown family or an empty image
// is an error. Markers are found by their black border against a white margin around it: print
// them with a margin of two cells or more (with one cell, against a mid-grey wall, some 35-pixel
// markers were missed).
Result<std::vector<MarkerSighting>> DetectMarkers(const GrayImage& image, const std::string& family,
                                                  const DetectOptions& options = {});

// The marker of `family` with `id` as printed: `pixels` a side (the black border included, no
// white margin), row-major, 0 black and 255 white. For test scenes and printouts.
Result<std::vector<std::uint8_t>> DrawMarker(const std::string& family, int id, int pixels);

}  // namespace regard::tracking
