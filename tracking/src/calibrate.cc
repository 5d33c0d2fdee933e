// CalibrateCamera: the ChArUco board's inner corners in each view, then OpenCV's calibration.
#include "regard/tracking/calibrate.h"

#include <algorithm>
#include <cmath>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>

#include "aruco.h"
#include "regard/tracking/markers.h"

namespace regard::tracking {

std::string CharucoBoard::Check() const {
  if (squares_x < 3 || squares_y < 3 || squares_x > 100 || squares_y > 100)
    return "squares: each side must have 3 to 100 squares";
  if (!(square_m > 0)) return "square_m: must be > 0 (metres)";
  if (!(marker_m > 0) || !(marker_m < square_m)) return "marker_m: must be > 0 and smaller than square_m";
  if (!IsMarkerFamily(family))
    return "family: unknown '" + family + "' (expected one of " + MarkerFamilyNames() + ")";
  return "";
}

std::string CameraCalibrationOptions::Check() const {
  if (std::string e = board.Check(); !e.empty()) return "board." + e;
  if (min_views < 3) return "min_views: must be 3 or more";
  if (max_views < min_views) return "max_views: must be at least min_views";
  if (min_corners < 6) return "min_corners: must be 6 or more";
  if (!(min_tilt_spread_deg >= 0)) return "min_tilt_spread_deg: must be >= 0";
  return "";
}

namespace {

Result<cv::Ptr<cv::aruco::CharucoBoard>> BoardOf(const CharucoBoard& b) {
  REGARD_ASSIGN_OR_RETURN(cv::Ptr<cv::aruco::Dictionary> dict, internal::DictionaryOf(b.family));
  const int markers = b.squares_x * b.squares_y / 2;
  if (markers > dict->bytesList.rows)
    return InvalidArgument("board: " + std::to_string(markers) + " markers, more than the " +
                           std::to_string(dict->bytesList.rows) + " of " + b.family);
  return cv::aruco::CharucoBoard::create(b.squares_x, b.squares_y, static_cast<float>(b.square_m),
                                         static_cast<float>(b.marker_m), dict);
}

// One view: the board's inner corners found in a frame, by id.
struct View {
  std::vector<cv::Point2f> corners;
  std::vector<int> ids;
};

// The largest angle between two views' board normals (degrees), from their rotations.
double TiltSpread(const std::vector<cv::Mat>& rvecs) {
  std::vector<cv::Vec3d> normals;
  for (const cv::Mat& r : rvecs) {
    cv::Matx33d m;
    cv::Rodrigues(r, m);
    normals.emplace_back(m(0, 2), m(1, 2), m(2, 2));
  }
  double spread = 0;
  for (std::size_t i = 0; i < normals.size(); ++i)
    for (std::size_t j = i + 1; j < normals.size(); ++j)
      spread = std::max(spread, std::acos(std::clamp(normals[i].dot(normals[j]), -1.0, 1.0)));
  return spread * 180 / kPi;
}

// Up to `n` views spread evenly over `all`.
std::vector<View> Spread(const std::vector<View>& all, std::size_t n) {
  if (all.size() <= n) return all;
  std::vector<View> out;
  for (std::size_t k = 0; k < n; ++k) out.push_back(all[k * all.size() / n]);
  return out;
}

}  // namespace

Result<CameraCalibration> CalibrateCamera(SceneVideoReader& video, const CameraCalibrationOptions& options,
                                          const std::function<void(std::size_t, std::size_t)>& progress) {
  if (std::string e = options.Check(); !e.empty()) return InvalidArgument("calibrate camera: " + e);
  REGARD_ASSIGN_OR_RETURN(cv::Ptr<cv::aruco::CharucoBoard> board, BoardOf(options.board));
  cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  CameraCalibration out;
  std::vector<View> found;
  VideoFrame f;
  while (true) {
    REGARD_ASSIGN_OR_RETURN(const bool more, video.Next(&f));
    if (!more) break;
    ++out.frames;
    if (progress && out.frames % 30 == 0) progress(out.frames, video.frame_count());
    const cv::Mat gray(f.image.height, f.image.width, CV_8UC1, const_cast<std::uint8_t*>(f.image.pixels),
                       f.image.stride);
    std::vector<std::vector<cv::Point2f>> markers;
    std::vector<int> ids;
    cv::aruco::detectMarkers(gray, board->dictionary, markers, ids, params);
    if (ids.empty()) continue;
    View v;
    cv::aruco::interpolateCornersCharuco(markers, ids, gray, board, v.corners, v.ids);
    if (static_cast<int>(v.ids.size()) >= options.min_corners) found.push_back(std::move(v));
  }
  out.found = found.size();
  const std::string corners = std::to_string(options.min_corners) + " or more of the board's " +
                              std::to_string(options.board.InnerCorners()) + " inner corners";
  if (found.size() < options.min_views)
    return InvalidArgument(
        "calibrate camera: " + std::to_string(found.size()) + " of " + std::to_string(out.frames) +
        " frames showed " + corners + "; " + std::to_string(options.min_views) +
        " views or more are needed (is the board's size, squares and family that of the print?)");
  const std::vector<View> views = Spread(found, options.max_views);
  out.views = views.size();
  const cv::Size size(video.width(), video.height());
  cv::Mat k, d;
  std::vector<cv::Mat> rvecs, tvecs;
  if (options.model == LensModel::kFisheye) {
    std::vector<std::vector<cv::Point3d>> object(views.size());
    std::vector<std::vector<cv::Point2d>> image(views.size());
    for (std::size_t i = 0; i < views.size(); ++i)
      for (std::size_t c = 0; c < views[i].ids.size(); ++c) {
        const cv::Point3f& p = board->chessboardCorners[static_cast<std::size_t>(views[i].ids[c])];
        object[i].emplace_back(p.x, p.y, p.z);
        image[i].emplace_back(views[i].corners[c].x, views[i].corners[c].y);
      }
    out.rms_px = cv::fisheye::calibrate(object, image, size, k, d, rvecs, tvecs,
                                        cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC | cv::fisheye::CALIB_FIX_SKEW);
  } else {
    std::vector<std::vector<cv::Point2f>> corners_of;
    std::vector<std::vector<int>> ids_of;
    for (const View& v : views) corners_of.push_back(v.corners), ids_of.push_back(v.ids);
    out.rms_px = cv::aruco::calibrateCameraCharuco(corners_of, ids_of, board, size, k, d, rvecs, tvecs);
  }
  out.tilt_spread_deg = TiltSpread(rvecs);
  if (out.tilt_spread_deg < options.min_tilt_spread_deg)
    return InvalidArgument(
        "calibrate camera: the " + std::to_string(views.size()) + " views all see the board within " +
        std::to_string(static_cast<int>(out.tilt_spread_deg)) + "° of one direction (expected " +
        std::to_string(static_cast<int>(options.min_tilt_spread_deg)) +
        "° or more): the focal length cannot be told from the distance; tilt the board by 30° or "
        "more to each side, up and down");
  CameraIntrinsics& c = out.camera;
  c.width = size.width, c.height = size.height, c.model = options.model;
  c.fx = k.at<double>(0, 0), c.fy = k.at<double>(1, 1), c.cx = k.at<double>(0, 2), c.cy = k.at<double>(1, 2);
  c.distortion.assign(d.begin<double>(), d.end<double>());
  if (std::string e = c.Check(); !e.empty()) return Internal("calibrate camera: the fit gave " + e);
  if (progress) progress(out.frames, video.frame_count());
  return out;
}

Result<std::vector<std::uint8_t>> DrawCharucoBoard(const CharucoBoard& b, int pixels_per_square, int* width,
                                                   int* height) {
  if (std::string e = b.Check(); !e.empty()) return InvalidArgument("draw board: " + e);
  if (pixels_per_square < 8 || pixels_per_square > 1000)
    return InvalidArgument("draw board: pixels_per_square must be in [8, 1000]");
  REGARD_ASSIGN_OR_RETURN(cv::Ptr<cv::aruco::CharucoBoard> board, BoardOf(b));
  const cv::Size size((b.squares_x + 2) * pixels_per_square, (b.squares_y + 2) * pixels_per_square);
  cv::Mat img;
  board->draw(size, img, pixels_per_square, 1);
  *width = img.cols, *height = img.rows;
  return std::vector<std::uint8_t>(img.datastart, img.dataend);
}

}  // namespace regard::tracking
