#include "evalt/geometry/camera_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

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

/// A 160x120 camera with a 71.6 degree horizontal field of view (the simulator's): its corner
/// lies 0.895 from the axis in normalised units.
CameraModel wide(std::array<double, 5> distortion) {
  CameraModel c;
  c.resolution = {160, 120};
  c.fx = c.fy = 80 / std::tan(35.8 * std::numbers::pi / 180);
  c.cx = 79.5;
  c.cy = 59.5;
  c.distortion = distortion;
  return c;
}

double worst_round_trip_px(const CameraModel& c) {
  double worst = 0;
  for (int y = 0; y < c.resolution.height; ++y) {
    for (int x = 0; x < c.resolution.width; ++x) {
      const cv::Point2d back = c.project(c.ray({x + 0.0, y + 0.0}));
      const double e = std::hypot(back.x - x, back.y - y);
      if (!(e <= worst)) worst = e;  // NaN too
    }
  }
  return worst;
}

TEST(CameraModel, RayConvergesWhereTheFixedPointDoesNot) {
  // Strong barrel distortion near its fold (r_d = r - 0.18 r^3 peaks at 0.907, the corner is at
  // 0.895) and strong pincushion: the fixed point contracts by 0.7 or worse per step there, too
  // slowly for its 50 steps.
  for (const double k1 : {-0.18, 1.5}) {
    const CameraModel c = wide({k1, 0, 0, 0, 0});
    EXPECT_NO_THROW(c.validate()) << k1;
    EXPECT_LT(worst_round_trip_px(c), 1e-7) << k1;
  }
  // With tangential terms and the higher radial ones.
  const CameraModel c = wide({1.2, 0.4, 0.004, -0.003, 0.2});
  EXPECT_LT(worst_round_trip_px(c), 1e-7);
}

TEST(CameraModel, ValidateRefusesADistortionThatLeavesPixelsWithoutARay) {
  // r - 0.25 r^3 peaks at r_d = 0.770: no ray reaches the pixels beyond, the corners among them.
  const CameraModel folded = wide({-0.25, 0, 0, 0, 0});
  EXPECT_TRUE(std::isnan(folded.ray({0, 0}).x()));
  EXPECT_FALSE(std::isnan(folded.ray({79.5, 59.5}).x()));
  try {
    folded.validate();
    ADD_FAILURE() << "validate accepted a folded distortion";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("the distortion folds back inside the image: no ray reaches pixel (0, 0)"),
              std::string::npos)
        << e.what();
  }
  // A fold and a second rising branch beyond it: the border's rays lie on that branch, and some
  // pixels inside have two.
  CameraModel twice = wide({-0.95, 0.40, 0, 0, 0});
  twice.fx = twice.fy = 60;
  try {
    twice.validate();
    ADD_FAILURE() << "validate accepted a distortion that folds and rises again";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("its radial map turns at"), std::string::npos) << e.what();
  }
  // A large image, whose border is sampled: its far corner is checked all the same.
  CameraModel large;
  large.resolution = {4000, 3000};
  large.fx = large.fy = 6492.75;
  large.distortion = {-0.25, 0, 0, 0, 0};
  EXPECT_TRUE(std::isnan(large.ray({3999, 2999}).x()));
  EXPECT_THROW(large.validate(), ConfigError);
  // k2 > 0 keeps the same k1 monotone: accepted, and exact.
  const CameraModel unfolded = wide({-0.25, 0.1, 0, 0, 0});
  EXPECT_NO_THROW(unfolded.validate());
  EXPECT_LT(worst_round_trip_px(unfolded), 1e-7);
  // Equidistant: a pixel beyond 90 degrees from the axis has no ray with z = 1.
  CameraModel fisheye = wide({0, 0, 0, 0, 0});
  fisheye.distortion_model = DistortionModel::equidistant;
  fisheye.fx = fisheye.fy = 40;  // the corner at 2.5 rad
  fisheye.distortion = {1e-9, 0, 0, 0, 0};
  EXPECT_TRUE(std::isnan(fisheye.ray({0, 0}).x()));
  EXPECT_THROW(fisheye.validate(), ConfigError);
  fisheye.fx = fisheye.fy = 80;  // the corner at 1.25 rad
  EXPECT_NO_THROW(fisheye.validate());
}

}  // namespace
}  // namespace evalt
