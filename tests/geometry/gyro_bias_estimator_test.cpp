#include "evalt/geometry/gyro_bias_estimator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include <Eigen/Geometry>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

constexpr double deg = std::numbers::pi / 180;

/// The camera's true attitude, camera to world, at t: a turn about a fixed axis at a constant
/// rate (camera frame), from a tilted start.
Eigen::Matrix3d attitude(const Eigen::Vector3d& w_cam, double t) {
  const Eigen::Matrix3d start = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  return start * Eigen::AngleAxisd(w_cam.norm() * t, w_cam.normalized()).toRotationMatrix();
}

/// What the gyro integrates over [t, t + dt]: the true rate plus the bias.
CameraRotation gyro_rotation(const Eigen::Vector3d& w_cam, const Eigen::Vector3d& bias, double dt) {
  CameraRotation r;
  r.mean_rate = w_cam + bias;
  r.delta = quaternion_exp(r.mean_rate * dt);
  r.interval_s = dt;
  return r;
}

TEST(GyroBiasEstimator, LearnsABiasInATurnFromExactAttitudes) {
  // A 12 deg/s turn, mostly about the camera's z; the gyro reads 0.5, -0.3 and 0.2 deg/s too much.
  const Eigen::Vector3d w(0.03, -0.05, 0.2), bias = Eigen::Vector3d(0.5, -0.3, 0.2) * deg;
  GyroBiasEstimator estimator({.enabled = true, .rotation_sigma = 0});  // an exact gyro
  const double dt = 0.02;
  for (int k = 0; k <= 300; ++k) estimator.update(gyro_rotation(w, bias, dt), attitude(w, k * dt));
  ASSERT_TRUE(estimator.learnt());
  EXPECT_EQ(estimator.spans(), 3);  // 6 s in spans of 2
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(estimator.bias_cam()[i] / deg, bias[i] / deg, 0.005) << "axis " << i;
  // Taken out, the mean rate is the true one and the increment the true rotation.
  const CameraRotation c = estimator.corrected(gyro_rotation(w, bias, dt));
  EXPECT_NEAR((c.mean_rate - w).norm() / deg, 0, 0.005);
  const Eigen::Matrix3d truth = attitude(w, 0).transpose() * attitude(w, dt);
  EXPECT_NEAR(Eigen::AngleAxisd(c.delta.toRotationMatrix().transpose() * truth).angle() / deg, 0, 1e-4);
}

TEST(GyroBiasEstimator, LearnsItWhenTheAxisOfRotationChangesWithinASpan) {
  // A roll at 20 deg/s about the camera's x for 0.5 s, then a turn at 15 deg/s about its z:
  // the increments no longer commute, so the order of the products matters.
  const Eigen::Vector3d w1(0.35, 0, 0), w2(0, 0, 0.26), bias = Eigen::Vector3d(-0.4, 0.3, 0.6) * deg;
  const auto truth = [&](double t) {
    const Eigen::Matrix3d rolled = attitude(w1, std::min(t, 0.5));
    return t <= 0.5 ? rolled : Eigen::Matrix3d(rolled * Eigen::AngleAxisd(w2.norm() * (t - 0.5), w2.normalized()));
  };
  // Exact attitudes and gyro, so tight sigmas: one span outweighs the prior, which would shrink it.
  GyroBiasEstimator estimator({.enabled = true, .attitude_sigma_deg = 0.01, .rotation_sigma = 0});
  const double dt = 0.02;
  for (int k = 0; k <= 100; ++k) {
    const double t = k * dt;
    estimator.update(gyro_rotation(t <= 0.5 + 1e-9 ? w1 : w2, bias, dt), truth(t));
  }
  ASSERT_EQ(estimator.spans(), 1);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(estimator.bias_cam()[i] / deg, bias[i] / deg, 0.002) << "axis " << i;
}

TEST(GyroBiasEstimator, AHeadingJumpIsLeftOutAndANanTeachesNothing) {
  const Eigen::Vector3d w(0.02, 0.05, -0.1), bias = Eigen::Vector3d(0.2, -0.1, 0.3) * deg;
  GyroBiasEstimator estimator({.enabled = true});
  const double dt = 0.02;
  const Eigen::Matrix3d yaw_jump = Eigen::AngleAxisd(5 * deg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int k = 0; k <= 1000; ++k) {
    Eigen::Matrix3d R = attitude(w, k * dt);
    if (k >= 500) R = yaw_jump * R;  // an EKF's heading reset half way: one span sees 5 degrees
    if (k == 700) R(0, 0) = std::numeric_limits<double>::quiet_NaN();
    estimator.update(gyro_rotation(w, bias, dt), R);
  }
  EXPECT_GE(estimator.rejected_spans(), 1);
  ASSERT_TRUE(estimator.bias_cam().allFinite());
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(estimator.bias_cam()[i] / deg, bias[i] / deg, 0.01) << "axis " << i;
}

TEST(GyroBiasEstimator, ItsSigmaCoversTheErrorUnderAttitudeNoise) {
  // Telemetry attitudes each 0.2 degrees off about every axis: over 20 flights of 30 s, the
  // bias' error lies within 2 of its sigmas at least as often as a Gaussian's 95 %. The sigma
  // treats the 15 spans as independent, 0.28 degrees over 2 s each and 1 % of each span's 11.7
  // degrees of turn (0.040 deg/s), and adds 1 % of the 5.8 deg/s turned at: 0.071 deg/s.
  const Eigen::Vector3d w(0.0, 0.02, -0.1), bias = Eigen::Vector3d(-0.2, 0.4, 0.1) * deg;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0, 0.2 * deg);
  int within = 0, total = 0;
  for (int flight = 0; flight < 20; ++flight) {
    GyroBiasEstimator estimator({.enabled = true});
    const double dt = 0.025;
    for (int k = 0; k <= 1200; ++k) {
      const Eigen::Vector3d e(noise(rng), noise(rng), noise(rng));
      estimator.update(gyro_rotation(w, bias, dt), attitude(w, k * dt) * quaternion_exp(e).toRotationMatrix());
    }
    const Eigen::Matrix3d P = estimator.covariance();
    for (int i = 0; i < 3; ++i) {
      const double sigma = std::sqrt(P(i, i));
      const double span_deg = std::hypot(0.2 * std::sqrt(2.0), 0.01 * w.norm() * 2 / deg);
      EXPECT_NEAR(sigma / deg, std::hypot(span_deg / 2 / std::sqrt(15.0), 0.01 * w.norm() / deg), 0.001);
      within += std::abs(estimator.bias_cam()[i] - bias[i]) <= 2 * sigma;
      ++total;
    }
  }
  EXPECT_GE(within, total * 95 / 100);
}

TEST(GyroBiasEstimator, ItsSigmaCoversWhatAMountingErrorTeachesInLongTurns) {
  // No bias, but the attitude is of a frame 0.6 degrees off the gyro's (a camera-IMU
  // calibration's error): in a minute of turning at 20 deg/s each span's 40 degrees seem turned
  // about an axis 0.6 degrees off, which the least squares reads as a bias of about 0.2 deg/s,
  // the same on every span. Its sigma must not shrink below that as the spans add up.
  const Eigen::Vector3d w = Eigen::Vector3d(0.1, -0.3, 0.9).normalized() * 20 * deg;
  const Eigen::Matrix3d mounting =
      Eigen::AngleAxisd(0.6 * deg, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  const auto learnt = [&](double rotation_sigma) {
    GyroBiasEstimator estimator({.enabled = true, .rotation_sigma = rotation_sigma});
    const double dt = 0.02;
    for (int k = 0; k <= 3000; ++k) {
      estimator.update(gyro_rotation(w, Eigen::Vector3d::Zero(), dt), attitude(w, k * dt) * mounting);
    }
    EXPECT_EQ(estimator.spans(), 30);
    EXPECT_EQ(estimator.rejected_spans(), 0);
    return estimator;
  };
  const GyroBiasEstimator counted = learnt(0.01), ignored = learnt(0);
  EXPECT_GT(counted.bias_cam().norm() / deg, 0.15);  // the false bias is real
  const auto worst = [](const GyroBiasEstimator& e, const Eigen::Matrix3d& P) {
    double z = 0;
    for (int i = 0; i < 3; ++i) z = std::max(z, std::abs(e.bias_cam()[i]) / std::sqrt(P(i, i)));
    return z;
  };
  EXPECT_LT(worst(counted, counted.covariance()), 2);
  EXPECT_GT(worst(ignored, ignored.covariance()), 3);  // the spans alone claim a precision it lacks
  // A slice turning at the same rate errs by the scale's share of its own rate too.
  const Eigen::Matrix3d at_rate = counted.rate_error_covariance(w);
  EXPECT_NEAR(at_rate.trace() - counted.covariance().trace(), 3 * std::pow(0.01 * w.norm(), 2), 1e-15);
}

TEST(GyroBiasEstimator, AScaleErrorInASpinCountsTheTurnsFlownNotTheNetOne) {
  // A spin at 180 deg/s (a quadrotor's yaw, a flat spin) whose gyro reads 1 % high: each 2 s
  // span ends where it began, yet the gyro's rotation is off by 3.6 degrees, which reads as a
  // bias of 1.8 deg/s. Counted by the path angle, the sigma covers it.
  const Eigen::Vector3d w = Eigen::Vector3d(0.05, -0.1, 1).normalized() * 180 * deg;
  GyroBiasEstimator estimator({.enabled = true});
  const double dt = 0.005;
  for (int k = 0; k <= 1200; ++k)
    estimator.update(gyro_rotation(1.01 * w, Eigen::Vector3d::Zero(), dt), attitude(w, k * dt));
  ASSERT_EQ(estimator.spans(), 3);
  const Eigen::Matrix3d P = estimator.covariance();
  for (int i = 0; i < 3; ++i) EXPECT_LT(std::abs(estimator.bias_cam()[i]), 2 * std::sqrt(P(i, i))) << "axis " << i;
}

TEST(GyroBiasEstimator, ASpanBrokenByAGapTeachesNothing) {
  const Eigen::Vector3d w(0.1, 0, 0), bias = Eigen::Vector3d(1, 1, 1) * deg;
  GyroBiasEstimator estimator({.enabled = true});
  const double dt = 0.02;
  int k = 0;
  for (; k <= 75; ++k) estimator.update(gyro_rotation(w, bias, dt), attitude(w, k * dt));  // 1.5 s
  estimator.break_span();
  for (; k <= 150; ++k) estimator.update(gyro_rotation(w, bias, dt), attitude(w, k * dt));  // 1.5 s more
  EXPECT_FALSE(estimator.learnt());
  EXPECT_EQ(estimator.bias_cam(), Eigen::Vector3d::Zero());
  const CameraRotation r = gyro_rotation(w, bias, dt);
  EXPECT_EQ(estimator.corrected(r).mean_rate, r.mean_rate);
  for (; k <= 200; ++k) estimator.update(gyro_rotation(w, bias, dt), attitude(w, k * dt));
  EXPECT_TRUE(estimator.learnt());
}

TEST(GyroBiasEstimator, AHeldAttitudeNeitherEndsNorStartsASpan) {
  // The slice that would end the first span has only an older sample, 3 degrees off: the span
  // runs on to the next slice with an attitude of its own.
  const Eigen::Vector3d w(0.1, -0.05, 0.2), bias = Eigen::Vector3d(0.3, 0.2, -0.1) * deg;
  GyroBiasEstimator estimator({.enabled = true, .attitude_sigma_deg = 0.01, .rotation_sigma = 0});
  const double dt = 0.02;
  const Eigen::Matrix3d off = Eigen::AngleAxisd(3 * deg, Eigen::Vector3d::UnitX()).toRotationMatrix();
  estimator.update(gyro_rotation(w, bias, dt), off, false);  // cannot start one either
  for (int k = 0; k <= 102; ++k) {
    const bool held = k == 100;
    estimator.update(gyro_rotation(w, bias, dt),
                     held ? Eigen::Matrix3d(off * attitude(w, k * dt)) : attitude(w, k * dt), !held);
  }
  ASSERT_EQ(estimator.spans(), 1);
  EXPECT_EQ(estimator.rejected_spans(), 0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(estimator.bias_cam()[i] / deg, bias[i] / deg, 0.002) << "axis " << i;
}

TEST(GyroBiasEstimator, RejectsBadConfig) {
  EXPECT_THROW(GyroBiasEstimator({.span_us = 0}), ConfigError);
  EXPECT_THROW(GyroBiasEstimator({.attitude_sigma_deg = -1}), ConfigError);
  EXPECT_THROW(GyroBiasEstimator({.prior_sigma_deg_s = std::nan("")}), ConfigError);
  EXPECT_THROW(GyroBiasEstimator({.rotation_sigma = -0.01}), ConfigError);
  EXPECT_THROW(GyroBiasEstimator({.rotation_sigma = std::nan("")}), ConfigError);
}

}  // namespace
}  // namespace evalt
