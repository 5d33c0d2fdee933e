// Camera calibration with planted truth: a ChArUco board rendered through a camera of known focal
// length, principal point and lens distortion, from views tilted every way, written as a video and
// calibrated back; and the videos it must refuse.
#include "regard/tracking/calibrate.h"

#include <gtest/gtest.h>

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "opencv_types.h"
#include "regard/testing/support.h"

namespace regard::tracking {
namespace {

namespace fs = std::filesystem;

CameraIntrinsics TrueCamera() {
  CameraIntrinsics c;
  c.width = 1280, c.height = 720, c.fx = 905, c.fy = 898, c.cx = 645.5, c.cy = 352.5;
  c.distortion = {-0.12, 0.05, 0.0005, -0.0003, 0};
  return c;
}

// world_from_camera (OpenCV's frame) at `eye`, looking at `at` with the picture's up toward +Y.
Rigid3d LookAt(const Vec3d& eye, const Vec3d& at) {
  const Vec3d z = glm::normalize(at - eye), x = glm::normalize(glm::cross(Vec3d(0, -1, 0), z)),
              y = glm::cross(z, x);
  return {glm::quat_cast(glm::dmat3(x, y, z)), eye};
}

// Renders the printed board as a camera sees it: the board's coordinates (OpenCV's, metres) are the
// world's x and y, its printed face toward −Z, and where each falls in the drawing is found from
// the drawing itself.
class BoardRenderer {
 public:
  explicit BoardRenderer(const CharucoBoard& b) : board_(b) {
    int w = 0, h = 0;
    image_ = *DrawCharucoBoard(b, 60, &w, &h);
    const cv::Mat img(h, w, CV_8UC1, image_.data());
    img_ = img;
    // Where the board's inner corners are in the drawn image: the drawn image's pixels from board
    // coordinates, by a homography.
    auto dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
    auto cb = cv::aruco::CharucoBoard::create(b.squares_x, b.squares_y, static_cast<float>(b.square_m),
                                              static_cast<float>(b.marker_m), dict);
    std::vector<std::vector<cv::Point2f>> markers;
    std::vector<int> ids, corner_ids;
    std::vector<cv::Point2f> corners;
    cv::aruco::detectMarkers(img, dict, markers, ids);
    cv::aruco::interpolateCornersCharuco(markers, ids, img, cb, corners, corner_ids);
    std::vector<cv::Point2f> board_xy;
    for (int id : corner_ids) {
      const cv::Point3f& p = cb->chessboardCorners[static_cast<std::size_t>(id)];
      board_xy.emplace_back(p.x, p.y);
    }
    found_ = corner_ids.size();
    pixel_from_board_ = cv::findHomography(board_xy, corners);
  }
  std::size_t corners_in_drawing() const { return found_; }

  // The frame the camera sees from world_from_camera, the board in the world's x-y plane at the
  // origin (its board coordinates = world x, y).
  cv::Mat Render(const CameraIntrinsics& cam, const Rigid3d& world_from_camera) const {
    constexpr int kSuper = 3;
    CameraIntrinsics hi = cam;
    hi.distortion.clear();
    hi.width *= kSuper, hi.height *= kSuper, hi.fx *= kSuper, hi.fy *= kSuper;
    hi.cx = kSuper * cam.cx + 0.5 * (kSuper - 1), hi.cy = kSuper * cam.cy + 0.5 * (kSuper - 1);
    const Rigid3d camera_from_world = world_from_camera.Inverse();
    const double w = board_.squares_x * board_.square_m, h = board_.squares_y * board_.square_m;
    std::vector<cv::Point2f> xy, px;
    for (const auto& [x, y] :
         {std::pair{-w, -h}, std::pair{2 * w, -h}, std::pair{2 * w, 2 * h}, std::pair{-w, 2 * h}}) {
      const Vec2d p = Project(hi, camera_from_world * Vec3d(x, y, 0));
      xy.emplace_back(static_cast<float>(x), static_cast<float>(y));
      px.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
    }
    const cv::Mat frame_from_board = cv::getPerspectiveTransform(xy, px);
    const cv::Mat frame_from_pixel = frame_from_board * pixel_from_board_.inv();
    cv::Mat big;
    cv::warpPerspective(img_, big, frame_from_pixel, cv::Size(hi.width, hi.height), cv::INTER_LINEAR,
                        cv::BORDER_CONSTANT, cv::Scalar(150));
    cv::Mat pinhole;
    cv::resize(big, pinhole, cv::Size(cam.width, cam.height), 0, 0, cv::INTER_AREA);
    // Through the lens: each output pixel samples the pinhole picture where its ray goes.
    if (map_x_.empty()) {
      std::vector<cv::Point2d> pixels;
      for (int v = 0; v < cam.height; ++v)
        for (int u = 0; u < cam.width; ++u) pixels.emplace_back(u, v);
      const std::vector<cv::Point2d> rays = internal::Normalized(cam, pixels);
      map_x_.create(cam.height, cam.width, CV_32FC1), map_y_.create(cam.height, cam.width, CV_32FC1);
      for (int v = 0; v < cam.height; ++v)
        for (int u = 0; u < cam.width; ++u) {
          const cv::Point2d& r = rays[static_cast<std::size_t>(v * cam.width + u)];
          map_x_.at<float>(v, u) = static_cast<float>(cam.fx * r.x + cam.cx);
          map_y_.at<float>(v, u) = static_cast<float>(cam.fy * r.y + cam.cy);
        }
    }
    cv::Mat out;
    cv::remap(pinhole, out, map_x_, map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(150));
    return out;
  }

 private:
  CharucoBoard board_;
  std::vector<std::uint8_t> image_;
  cv::Mat img_, pixel_from_board_;
  std::size_t found_ = 0;
  mutable cv::Mat map_x_, map_y_;
};

// A video of the board from `poses`.
fs::path WriteBoardVideo(const std::vector<Rigid3d>& poses, const std::string& name) {
  const CameraIntrinsics cam = TrueCamera();
  const BoardRenderer r{CharucoBoard{}};
  const fs::path path = regard::testing::TempDir() / name;
  cv::VideoWriter out(path.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 30,
                      cv::Size(cam.width, cam.height), false);
  for (const Rigid3d& p : poses) out.write(r.Render(cam, p));
  return path;
}

Result<CameraCalibration> Calibrate(const fs::path& video, LensModel model = LensModel::kRadialTangential) {
  REGARD_ASSIGN_OR_RETURN(SceneVideo v, FindSceneVideo(video));
  REGARD_ASSIGN_OR_RETURN(SceneVideoReader reader, SceneVideoReader::Open(v));
  CameraCalibrationOptions o;
  o.model = model;
  return CalibrateCamera(reader, o);
}

// 40 views from 0.4–0.6 m: the camera swung by up to ±35° about the board's centre each way, and
// aimed off the centre so that the board lands in every part of the picture.
std::vector<Rigid3d> TiltedViews() {
  std::vector<Rigid3d> poses;
  const Vec3d centre(0.14, 0.10, 0);
  int k = 0;
  for (double yaw : {-35.0, -20.0, 0.0, 20.0, 35.0})
    for (double pitch : {-30.0, -10.0, 10.0, 30.0}) {
      for (int aim = 0; aim < 2; ++aim, ++k) {
        const double d = 0.4 + 0.05 * (k % 5);
        const Vec3d dir(std::sin(DegToRad(yaw)) * std::cos(DegToRad(pitch)), std::sin(DegToRad(pitch)),
                        std::cos(DegToRad(yaw)) * std::cos(DegToRad(pitch)));
        const Vec3d off = aim == 0 ? Vec3d(0.06, 0.04, 0) : Vec3d(-0.06, -0.03, 0);
        poses.push_back(LookAt(centre - d * dir, centre + (k % 3 == 0 ? Vec3d(0.0) : off)));
      }
    }
  return poses;
}

TEST(CalibrateCamera, RecoversTheFocalLengthWithinAHalfPercentFromATiltedBoard) {
  const BoardRenderer r{CharucoBoard{}};
  ASSERT_EQ(r.corners_in_drawing(), 24u);  // the drawing is read back whole
  const fs::path video = WriteBoardVideo(TiltedViews(), "board.mkv");
  auto cal = Calibrate(video);
  ASSERT_TRUE(cal.ok()) << cal.status().message();
  const CameraIntrinsics truth = TrueCamera(), c = cal->camera;
  std::printf(
      "views %zu of %zu found in %zu frames, RMS %.3f px, tilt spread %.0f°; fx %.2f (%.2f), fy %.2f (%.2f), "
      "cx %.2f (%.2f), cy %.2f (%.2f), k1 %.4f (%.4f), k2 %.4f (%.4f)\n",
      cal->views, cal->found, cal->frames, cal->rms_px, cal->tilt_spread_deg, c.fx, truth.fx, c.fy, truth.fy,
      c.cx, truth.cx, c.cy, truth.cy, c.distortion[0], truth.distortion[0], c.distortion[1],
      truth.distortion[1]);
  EXPECT_EQ(cal->frames, 40u);
  EXPECT_LT(std::abs(c.fx / truth.fx - 1), 0.005);
  EXPECT_LT(std::abs(c.fy / truth.fy - 1), 0.005);
  EXPECT_NEAR(c.cx, truth.cx, 3);
  EXPECT_NEAR(c.cy, truth.cy, 3);
  EXPECT_NEAR(c.distortion[0], truth.distortion[0], 0.02);
  EXPECT_LT(cal->rms_px, 0.5);
  EXPECT_EQ(c.width, 1280);
}

TEST(CalibrateCamera, RefusesViewsTooFewOrAllFromOneDirection) {
  // The board face-on from 0.4–0.6 m, shifted about: the distance and the focal length trade off.
  std::vector<Rigid3d> face_on;
  for (int i = 0; i < 12; ++i)
    face_on.push_back(
        LookAt(Vec3d(0.14 + 0.02 * (i % 3), 0.10, -0.4 - 0.02 * i), Vec3d(0.14, 0.10 + 0.01 * (i % 4), 0)));
  auto alike = Calibrate(WriteBoardVideo(face_on, "face_on.mkv"));
  ASSERT_FALSE(alike.ok());
  EXPECT_NE(alike.status().message().find("views all see the board within"), std::string::npos)
      << alike.status().message();
  const std::vector<Rigid3d> all = TiltedViews();
  const std::vector<Rigid3d> few(all.begin(), all.begin() + 4);
  auto short_video = Calibrate(WriteBoardVideo(few, "few.mkv"));
  ASSERT_FALSE(short_video.ok());
  EXPECT_NE(short_video.status().message().find(
                "4 of 4 frames showed 12 or more of the board's 24 inner corners; 10 "
                "views or more are needed"),
            std::string::npos)
      << short_video.status().message();
}

}  // namespace
}  // namespace regard::tracking
