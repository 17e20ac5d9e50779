#include "evalt/geometry/camera_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>

#include "evalt/core/error.hpp"
#include "test_util.hpp"

namespace evalt {
namespace {

CameraModel dvxplorer(bool distorted) {
  CameraModel c;
  c.resolution = {640, 480};
  c.fx = 580;
  c.fy = 585;
  c.cx = 318;
  c.cy = 243;
  if (distorted) c.distortion = {-0.28, 0.09, 0.0008, -0.0005, -0.012};
  c.tilt_deg = 45;
  return c;
}

TEST(CameraModel, PinholeRayIsExact) {
  const CameraModel c = dvxplorer(false);
  const Eigen::Vector3d a = c.ray({318 + 58, 243 - 117});
  EXPECT_DOUBLE_EQ(a.x(), 0.1);
  EXPECT_DOUBLE_EQ(a.y(), -0.2);
  EXPECT_DOUBLE_EQ(a.z(), 1.0);
  EXPECT_NEAR(c.direction({10, 20}).norm(), 1.0, 1e-15);
}

TEST(CameraModel, ProjectInvertsRayWithDistortion) {
  const CameraModel c = dvxplorer(true);
  for (int y = 0; y < 480; y += 40) {
    for (int x = 0; x < 640; x += 40) {
      const cv::Point2d p(x + 0.25, y + 0.75);
      const cv::Point2d back = c.project(c.ray(p));
      EXPECT_NEAR(back.x, p.x, 1e-6) << p;
      EXPECT_NEAR(back.y, p.y, 1e-6) << p;
    }
  }
}

TEST(CameraModel, RayMatchesOpenCVsUndistortion) {
  const CameraModel c = dvxplorer(true);
  const cv::Matx33d K(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  std::vector<cv::Point2d> pixels{{5, 5}, {320, 240}, {600, 30}, {100, 450}}, normalised;
  cv::undistortPoints(pixels, normalised, K, cv::Mat(c.distortion), cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-14));
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const Eigen::Vector3d a = c.ray(pixels[i]);
    EXPECT_NEAR(a.x(), normalised[i].x, 1e-8);
    EXPECT_NEAR(a.y(), normalised[i].y, 1e-8);
  }
}

TEST(CameraYaml, RoundTrips) {
  test::TempDir dir;
  CameraModel c = dvxplorer(true);
  c.R_cam_imu = Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  write_camera_yaml(dir / "camera.yaml", c);
  const CameraModel back = read_camera_yaml(dir / "camera.yaml");
  EXPECT_EQ(back.resolution, c.resolution);
  EXPECT_EQ(back.fx, c.fx);
  EXPECT_EQ(back.cy, c.cy);
  EXPECT_EQ(back.distortion, c.distortion);
  EXPECT_EQ(back.tilt_deg, 45);
  EXPECT_TRUE(back.R_cam_imu.isApprox(c.R_cam_imu, 1e-15));
}

TEST(CameraYaml, HandWrittenFileWithoutRotationGetsIdentity) {
  test::TempDir dir;
  const auto p = dir.write("camera.yaml",
                           "%YAML:1.0\nwidth: 346\nheight: 260\nfx: 250.5\nfy: 251\ncx: 173\ncy: 130\n"
                           "dist: [0, 0, 0, 0, 0]\ntilt_deg: 30\n");
  const CameraModel c = read_camera_yaml(p);
  EXPECT_EQ(c.resolution, cv::Size(346, 260));
  EXPECT_EQ(c.fx, 250.5);
  EXPECT_EQ(c.fy, 251.0);  // an integer where a real is expected is fine
  EXPECT_TRUE(c.R_cam_imu.isIdentity());
  EXPECT_FALSE(c.has_distortion());
}

TEST(CameraYaml, EveryBadValueNamesFileAndKey) {
  test::TempDir dir;
  const std::string good = "%YAML:1.0\nwidth: 640\nheight: 480\nfx: 580\nfy: 585\ncx: 318\ncy: 243\n"
                           "dist: [0, 0, 0, 0, 0]\ntilt_deg: 45\n";
  const auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  const std::pair<std::string, std::string> cases[] = {
      {replace("fx: 580\n", ""), "missing key 'fx'"},
      {replace("tilt_deg: 45\n", ""), "missing key 'tilt_deg'"},
      {replace("width: 640", "width: 640.5"), "key 'width' must be an integer"},
      {replace("fx: 580", "fx: abc"), "key 'fx' must be a number"},
      {replace("fx: 580", "fx: -580"), "fx must be in (0, 1e5)"},
      {replace("cx: 318", "cx: 900"), "cx must lie in [0, width]"},
      {replace("tilt_deg: 45", "tilt_deg: 120"), "tilt_deg must be -90..90"},
      {replace("dist: [0, 0, 0, 0, 0]", "dist: [0, 0, 0]"), "key 'dist' must be a sequence of 5"},
      {good + "R_cam_imu: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: [2, 0, 0, 0, 1, 0, 0, 0, 1]\n",
       "R_cam_imu must be a rotation matrix"},
      {good + "R_cam_imu: !!opencv-matrix\n  rows: 2\n  cols: 2\n  dt: d\n  data: [1, 0, 0, 1]\n",
       "key 'R_cam_imu' must be a 3x3 matrix"},
  };
  for (const auto& [text, expected] : cases) {
    const auto p = dir.write("camera.yaml", text);
    try {
      read_camera_yaml(p);
      ADD_FAILURE() << "accepted: " << expected;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("camera.yaml"), std::string::npos) << e.what();
    }
  }
}

TEST(CameraYaml, GarbageAndMissingFilesAreInputErrors) {
  test::TempDir dir;
  EXPECT_THROW(read_camera_yaml(dir / "absent.yaml"), InputError);
  EXPECT_THROW(read_camera_yaml(dir.write("bad.yaml", "%YAML:1.0\nfx: [1, 2\n  : : :\n")), InputError);
  EXPECT_THROW(read_camera_yaml(dir.write("bin.yaml", std::string("\x00\x01\x02\xff", 4))), InputError);
  EXPECT_THROW(read_camera_yaml(dir.write("empty.yaml", "")), InputError);
}

}  // namespace
}  // namespace evalt
