#include "evalt/geometry/camera_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>

#include "evalt/core/error.hpp"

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

TEST(CameraModel, EquidistantMatchesOpenCVsFisheyeModelBothWays) {
  CameraModel c = dvxplorer(false);
  c.distortion_model = DistortionModel::equidistant;
  c.distortion = {-0.012, 0.004, -0.0011, 0.0002, 0};
  c.validate();
  const cv::Matx33d K(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  const cv::Vec4d k(c.distortion[0], c.distortion[1], c.distortion[2], c.distortion[3]);
  std::vector<cv::Point2d> normalised{{0.3, -0.2}, {-0.5, 0.4}, {0.05, 0.01}, {0.7, 0.6}}, pixels;
  cv::fisheye::distortPoints(normalised, pixels, K, k);
  for (std::size_t i = 0; i < normalised.size(); ++i) {
    const cv::Point2d p = c.project({normalised[i].x, normalised[i].y, 1.0});
    EXPECT_NEAR(p.x, pixels[i].x, 1e-9);
    EXPECT_NEAR(p.y, pixels[i].y, 1e-9);
    const Eigen::Vector3d a = c.ray(pixels[i]);
    EXPECT_NEAR(a.x(), normalised[i].x, 1e-9);
    EXPECT_NEAR(a.y(), normalised[i].y, 1e-9);
  }
  c.distortion[4] = 0.1;  // the model has four coefficients
  EXPECT_THROW(c.validate(), ConfigError);
}

}  // namespace
}  // namespace evalt
