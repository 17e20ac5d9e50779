#include "evalt/geometry/frames.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "support/exact_flight.hpp"

namespace evalt {
namespace {

constexpr double deg = std::numbers::pi / 180;

TEST(Frames, CameraAxesInTheBody) {
  const Eigen::Matrix3d R = R_body_cam(45 * deg);
  // Optical axis: forward and down by the tilt; image right: right wing; image down: down and back.
  EXPECT_TRUE((R * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d(std::cos(45 * deg), 0, std::sin(45 * deg))));
  EXPECT_TRUE((R * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_TRUE((R * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d(-std::sin(45 * deg), 0, std::cos(45 * deg))));
  EXPECT_TRUE((R.transpose() * R).isIdentity(1e-12));
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  // Straight down at 90 degrees.
  EXPECT_TRUE((R_body_cam(90 * deg) * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitZ()));
}

TEST(Frames, RollRightWingDownAndPitchNoseUp) {
  // Positive roll puts the right wing (body +y) below the horizon: world z (down) > 0.
  EXPECT_GT((R_world_body(20 * deg, 0) * Eigen::Vector3d::UnitY()).z(), 0.3);
  // Positive pitch raises the nose (body +x) above the horizon: world z < 0.
  EXPECT_LT((R_world_body(0, 10 * deg) * Eigen::Vector3d::UnitX()).z(), -0.17);
}

TEST(Frames, TheGroundNormalInTheCameraLeansTowardsTheLoweredWingAndTheRaisedNose) {
  // Level, a camera straight down sees the ground along its axis; 45 degrees down, half way
  // between its axis and its image's down (the body's down and back).
  EXPECT_TRUE(ground_normal_cam(0, 0, R_body_cam(90 * deg)).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_TRUE(ground_normal_cam(0, 0, R_body_cam(45 * deg)).isApprox(Eigen::Vector3d(0, 1, 1).normalized(), 1e-12));
  // Right wing down by 30 degrees: the ground is towards the right of a downward camera (its
  // image x is the right wing), by the roll's sine.
  const Eigen::Vector3d rolled = ground_normal_cam(30 * deg, 0, R_body_cam(90 * deg));
  EXPECT_NEAR(rolled.x(), std::sin(30 * deg), 1e-12);
  EXPECT_NEAR(rolled.y(), 0, 1e-12);
  // Nose up by 10 degrees: the ground moves towards the tail, which is the image's +y for a
  // camera looking straight down (its image y is the body's -x).
  const Eigen::Vector3d pitched = ground_normal_cam(0, 10 * deg, R_body_cam(90 * deg));
  EXPECT_NEAR(pitched.y(), std::sin(10 * deg), 1e-12);
  EXPECT_NEAR(pitched.x(), 0, 1e-12);
  EXPECT_NEAR(pitched.norm(), 1, 1e-12);
}

TEST(Frames, AgreeWithTheThesisMatrixAndTheTestsOwnConstruction) {
  for (const double roll : {-40.0, 0.0, 25.0}) {
    for (const double pitch : {-10.0, 5.0}) {
      const double r = roll * deg, p = pitch * deg;
      Eigen::Matrix3d thesis;  // thesis section 4.5.1, written out
      thesis << std::cos(p), std::sin(p) * std::sin(r), std::sin(p) * std::cos(r), 0, std::cos(r), -std::sin(r),
          -std::sin(p), std::cos(p) * std::sin(r), std::cos(p) * std::cos(r);
      EXPECT_TRUE(R_world_body(r, p).isApprox(thesis, 1e-12));
      EXPECT_TRUE(R_world_body(r, p).isApprox(test::body_to_world(r, p, 0), 1e-12));
    }
  }
  EXPECT_TRUE(R_body_cam(0.3).isApprox(test::cam_to_body(0.3), 1e-12));
}

}  // namespace
}  // namespace evalt
