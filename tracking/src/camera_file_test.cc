// Camera intrinsics files: regard's YAML (written and read back), Tobii Glasses 3's recording.g3,
// and what is refused.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "regard/testing/support.h"
#include "regard/tracking/camera.h"

namespace regard::tracking {
namespace {

std::string Error(const std::string& path) {
  auto c = ReadCameraIntrinsics(path);
  return c.ok() ? "" : c.status().message();
}

TEST(CameraFile, YamlReadsBackToTheSameDoubles) {
  const auto dir = regard::testing::TempDir();
  CameraIntrinsics c;
  c.width = 1088, c.height = 1080;
  c.fx = 766.1234567890123, c.fy = 765.9, c.cx = 543.25, c.cy = 539.75;
  c.distortion = {-0.12, 0.034, 1e-4, -2e-4, 0.001};
  const std::string path = (dir / "camera.yaml").string();
  regard::testing::WriteFile(path, CameraIntrinsicsYaml(c));
  auto back = ReadCameraIntrinsics(path);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->width, 1088);
  EXPECT_EQ(back->fx, c.fx);
  EXPECT_EQ(back->distortion, c.distortion);
  EXPECT_EQ(back->model, LensModel::kRadialTangential);
  c.model = LensModel::kFisheye, c.distortion = {0.1, -0.02, 0.003, -0.0004};
  regard::testing::WriteFile(path, CameraIntrinsicsYaml(c));
  ASSERT_TRUE(ReadCameraIntrinsics(path).ok());
  EXPECT_EQ(ReadCameraIntrinsics(path)->model, LensModel::kFisheye);
  // Typos and wrong values are named with their line.
  regard::testing::WriteFile(
      path, "width: 1280\nheight: 720\nfx: 900\nfy: 900\ncx: 640\ncy: 360\nmodle: fisheye\n");
  EXPECT_NE(Error(path).find("camera.yaml:7: modle: unknown key; did you mean 'model'?"), std::string::npos)
      << Error(path);
  regard::testing::WriteFile(path, "width: 1280\nheight: 720\nfx: wide\nfy: 900\ncx: 640\ncy: 360\n");
  EXPECT_NE(Error(path).find("camera.yaml:3: fx: expected a number (pixels)"), std::string::npos)
      << Error(path);
  regard::testing::WriteFile(path, "width: 1280\nheight: 720\nfx: 900\nfy: 900\ncx: 640\n");
  EXPECT_NE(Error(path).find("cy: missing (pixels)"), std::string::npos) << Error(path);
  regard::testing::WriteFile(
      path, "width: 1280\nheight: 720\nfx: 900\nfy: 900\ncx: 640\ncy: 360\ndistortion: [0.1, 0.2, 0.3]\n");
  EXPECT_NE(Error(path).find("distortion: the radial-tangential model takes 4, 5 or 8"), std::string::npos)
      << Error(path);
  regard::testing::WriteFile(path, "width: 1280\nheight: 720\nfx: -9\nfy: 900\ncx: 640\ncy: 360\n");
  EXPECT_NE(Error(path).find("fx, fy: must be > 0"), std::string::npos) << Error(path);
}

TEST(CameraFile, TobiiGlasses3RecordingCarriesTheSceneCamera) {
  const auto dir = regard::testing::TempDir();
  const std::string path = (dir / "recording.g3").string();
  regard::testing::WriteFile(path, R"({"uuid": "x", "scenecamera": {"file": "scenevideo.mp4",
    "camera-calibration": {"position": [0, 0, 0], "rotation": [[1,0,0],[0,1,0],[0,0,1]],
      "focal-length": [913.4, 912.8], "skew": 0, "principal-point": [958.2, 541.7],
      "radial-distortion": [0.11, -0.23, 0.09], "tangential-distortion": [0.0004, -0.0007],
      "resolution": [1920, 1080]}}})");
  auto c = ReadCameraIntrinsics(path);
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->width, 1920);
  EXPECT_EQ(c->height, 1080);
  EXPECT_EQ(c->fx, 913.4);
  EXPECT_EQ(c->cy, 541.7);
  // OpenCV's order: k1 k2 p1 p2 k3.
  EXPECT_EQ(c->distortion, (std::vector<double>{0.11, -0.23, 0.0004, -0.0007, 0.09}));
  regard::testing::WriteFile(path, R"({"scenecamera": {"camera-calibration": {"focal-length": [913.4]}}})");
  EXPECT_NE(Error(path).find("scenecamera.camera-calibration.focal-length: expected 2 numbers"),
            std::string::npos)
      << Error(path);
  regard::testing::WriteFile(path, R"({"scenecamera": {"file": "scenevideo.mp4"}})");
  EXPECT_NE(Error(path).find("scenecamera.camera-calibration: missing"), std::string::npos) << Error(path);
}

// Pupil Core's world.intrinsics as Pupil writes it (msgpack; its numbers nested in lists).
TEST(CameraFile, PupilCoreWorldIntrinsicsMsgpack) {
  const auto dir = regard::testing::TempDir();
  const std::string path = (dir / "world.intrinsics").string();
  const auto write = [&](const nlohmann::json& j) {
    const std::vector<std::uint8_t> bytes = nlohmann::json::to_msgpack(j);
    regard::testing::WriteFile(path, std::string(bytes.begin(), bytes.end()));
  };
  nlohmann::json cam = {{"camera_matrix", {{794.37, 0.0, 633.08}, {0.0, 793.86, 397.36}, {0.0, 0.0, 1.0}}},
                        {"dist_coefs", {{-0.3758, 0.1885, 0.0004, -0.0001, -0.0475}}},
                        {"resolution", {1280, 720}},
                        {"cam_type", "radial"}};
  write({{"version", 1}, {"(1280, 720)", cam}});
  auto c = ReadCameraIntrinsics(path);
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->width, 1280);
  EXPECT_EQ(c->fx, 794.37);
  EXPECT_EQ(c->fy, 793.86);
  EXPECT_EQ(c->cx, 633.08);
  EXPECT_EQ(c->cy, 397.36);
  EXPECT_EQ(c->distortion, (std::vector<double>{-0.3758, 0.1885, 0.0004, -0.0001, -0.0475}));
  cam["cam_type"] = "fisheye";
  cam["dist_coefs"] = {{0.1, -0.02, 0.003, -0.0004}};
  write({{"version", 1}, {"(1280, 720)", cam}});
  ASSERT_TRUE(ReadCameraIntrinsics(path).ok());
  EXPECT_EQ(ReadCameraIntrinsics(path)->model, LensModel::kFisheye);
  cam["camera_matrix"] = {{794.37, 0.0}, {0.0, 793.86}};
  write({{"version", 1}, {"(1280, 720)", cam}});
  EXPECT_NE(Error(path).find("camera_matrix: expected 3 rows of 3 numbers"), std::string::npos)
      << Error(path);
  write({{"version", 1}, {"(1280, 720)", cam}, {"(1920, 1080)", cam}});
  EXPECT_NE(Error(path).find("2 cameras"), std::string::npos) << Error(path);
  regard::testing::WriteFile(path, std::string("\x82\xa1x", 3));  // a msgpack map cut short
  EXPECT_NE(Error(path).find("not a msgpack map"), std::string::npos) << Error(path);
}

}  // namespace
}  // namespace regard::tracking
