#include "evalt/geometry/gyro_integrator.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <vector>

namespace evalt {
namespace {

std::vector<ImuSample> constant(Eigen::Vector3d w, std::int64_t from, std::int64_t to, std::int64_t step) {
  std::vector<ImuSample> s;
  for (std::int64_t t = from; t <= to; t += step) s.push_back({t, w.x(), w.y(), w.z(), 0, 0, 0});
  return s;
}

TEST(GyroIntegrator, ConstantRateGivesItsMeanAndExponential) {
  const Eigen::Vector3d w(0.3, -2.6, 1.1);
  const auto samples = constant(w, 0, 100'000, 1250);
  const auto r = GyroIntegrator().rotation(samples, 10'100, 30'700);  // ends between samples
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->mean_rate.isApprox(w, 1e-12));
  EXPECT_DOUBLE_EQ(r->interval_s, 0.0206);
  const Eigen::Quaterniond expected(Eigen::AngleAxisd(w.norm() * 0.0206, w.normalized()));
  EXPECT_TRUE(r->delta.isApprox(expected, 1e-12));
}

TEST(GyroIntegrator, LinearRampIsIntegratedExactly) {
  // gz rises linearly from 0 to 1 rad/s over 0..1 s; over [0.25, 0.75] the mean is 0.5.
  std::vector<ImuSample> s;
  for (int i = 0; i <= 10; ++i) s.push_back({i * 100'000, 0, 0, i / 10.0, 0, 0, 0});
  const auto r = GyroIntegrator().rotation(s, 250'000, 750'000);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->mean_rate.z(), 0.5, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(r->delta).angle(), 0.25, 1e-12);
}

TEST(GyroIntegrator, ComposesInTimeOrder) {
  // 0.5 s about x at 1 rad/s, then 0.5 s about y: the total is Rx * Ry, not Ry * Rx.
  std::vector<ImuSample> s = {
      {0, 1, 0, 0, 0, 0, 0}, {500'000, 1, 0, 0, 0, 0, 0}, {500'001, 0, 1, 0, 0, 0, 0}, {1'000'000, 0, 1, 0, 0, 0, 0}};
  const auto r = GyroIntegrator().rotation(s, 0, 1'000'000);
  ASSERT_TRUE(r);
  const Eigen::Quaterniond x(Eigen::AngleAxisd(0.5 + 0.5e-6, Eigen::Vector3d::UnitX()));
  const Eigen::Quaterniond y(Eigen::AngleAxisd(0.5 - 0.5e-6, Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(r->delta.isApprox(x * y, 1e-6));
  EXPECT_FALSE(r->delta.isApprox(y * x, 1e-3));
}

TEST(GyroIntegrator, ZeroRateIsExactlyTheIdentity) {
  const auto r = GyroIntegrator().rotation(constant({0, 0, 0}, 0, 50'000, 1250), 1000, 21'000);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->delta.w(), 1.0);
  EXPECT_EQ(r->delta.vec().norm(), 0.0);
  EXPECT_EQ(quaternion_exp(Eigen::Vector3d(1e-9, 0, 0)).vec().x(), 5e-10);
}

TEST(GyroIntegrator, AppliesBiasThenTheImuToCameraRotation) {
  GyroIntegratorConfig c;
  c.R_cam_imu = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  c.bias = Eigen::Vector3d(0.01, 0, 0);
  const auto r = GyroIntegrator(c).rotation(constant({1.01, 0, 0}, 0, 50'000, 1250), 0, 20'000);
  ASSERT_TRUE(r);
  // IMU x, bias removed, is camera y.
  EXPECT_TRUE(r->mean_rate.isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
}

TEST(GyroIntegrator, NoAnswerWhenTheSamplesDoNotCoverTheInterval) {
  const auto s = constant({1, 0, 0}, 10'000, 30'000, 1250);
  EXPECT_FALSE(GyroIntegrator().rotation(s, 5'000, 20'000));
  EXPECT_FALSE(GyroIntegrator().rotation(s, 20'000, 35'000));
  EXPECT_FALSE(GyroIntegrator().rotation(s, 20'000, 20'000));
  EXPECT_FALSE(GyroIntegrator().rotation({}, 0, 10));
  EXPECT_TRUE(GyroIntegrator().rotation(s, 10'000, 30'000));
}

}  // namespace
}  // namespace evalt
