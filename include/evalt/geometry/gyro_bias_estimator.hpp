#pragma once
/// @file
/// The gyro's bias, learnt online by comparing the gyro's rotation with the autopilot's
/// attitude over a few seconds at a time.

#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "evalt/geometry/gyro_integrator.hpp"

namespace evalt {

/// GyroBiasEstimator's parameters.
struct GyroBiasEstimatorConfig {
  /// Learn the bias and take it out of the derotation (ours; off: the config's `gyro_bias` only).
  bool enabled = true;
  /// The span over which the gyro's rotation is compared with the attitude's change, us, > 0.
  /// The attitude's error stays put over it while the bias' rotation grows with it.
  std::int64_t span_us = 2'000'000;
  /// The attitude's error per axis at each end of a span, degrees, > 0 (the telemetry's
  /// roll, pitch and yaw: an autopilot's EKF holds them to a few tenths of a degree).
  double attitude_sigma_deg = 0.2;
  /// The prior on each axis' bias about zero, deg/s, > 0: wide, so that a faulty gyro's
  /// 0.5 deg/s is learnt in full rather than shrunk towards zero.
  double prior_sigma_deg_s = 1.0;
  /// What grows with the rotation, relative to it, >= 0: a gyro's scale error, or the camera's
  /// mounting between the IMU and the attitude off by this many radians, turns a rotation phi
  /// into an error of this times phi that no bias explains. 0.01: 1 % of scale, or 0.6 degrees
  /// of mounting. A span turning 40 degrees then counts 0.4 degrees beside its ends' 0.28. The
  /// error is the same on every span, so it also bounds the learnt bias' error from below.
  double rotation_sigma = 0.01;
};

/// Least squares on the bias over consecutive spans of slices. Over a span, the rotation the
/// gyro integrates, Q, against the attitude's change, Q_att, leaves
///   Log(Q^T Q_att) = -J b + noise,  J = sum over the span's slices of R_(end<-slice) dt,
/// where b is the bias in the camera frame (constant there: the IMU is rigidly mounted) and
/// R_(end<-slice) carries a vector from a slice's frame into the span's last one. Each span adds
/// J^T J / sigma^2 to the normal equations, sigma the attitude's error at both ends and the
/// part that grows with the span's rotation.
class GyroBiasEstimator final {
public:
  using Config = GyroBiasEstimatorConfig;

  /// Validates the config; throws `ConfigError`.
  explicit GyroBiasEstimator(Config config = {});

  /// Feeds one slice: the gyro's rotation over its interval (with the bias still in) and the
  /// camera's attitude at the interval's end, camera to world. `attitude_at_end` false: the
  /// attitude is an older sample held (a live run's), so the span goes on but neither starts
  /// nor ends there.
  void update(const CameraRotation& rotation, const Eigen::Matrix3d& R_world_cam_at_end, bool attitude_at_end = true);
  /// A slice without a rotation or an attitude: the current span ends unused.
  void break_span() noexcept { in_span_ = false; }

  /// Whether a span has been learnt from.
  bool learnt() const noexcept { return spans_ > 0; }
  int spans() const noexcept { return spans_; }
  /// Spans left out: their residual lay beyond a 99.9 % chi-square of what was learnt.
  int rejected_spans() const noexcept { return rejected_spans_; }
  /// The bias, camera frame, rad/s (zero until learnt).
  Eigen::Vector3d bias_cam() const;
  /// Its covariance, (rad/s)^2: the spans' evidence, and `rotation_sigma` times the mean rate
  /// they turned at, which more spans do not shrink (a mounting error teaches the same false
  /// bias on each).
  Eigen::Matrix3d covariance() const;
  /// What the derotation of a slice turning at `rate` (rad/s, camera frame) errs by, (rad/s)^2:
  /// the learnt bias' covariance, and `rotation_sigma` of the rate itself.
  Eigen::Matrix3d rate_error_covariance(const Eigen::Vector3d& rate) const;
  /// The rotation with the bias taken out: the mean rate less the bias, the increment turned
  /// back by the bias over the interval.
  CameraRotation corrected(const CameraRotation& rotation) const;

  const Config& config() const noexcept { return config_; }

private:
  Config config_;
  Eigen::Matrix3d information_;  // the normal equations' J^T J / sigma^2, with the prior
  Eigen::Vector3d evidence_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
  int spans_ = 0;
  int rejected_spans_ = 0;
  double learnt_turn_rad_ = 0, learnt_s_ = 0;  // the learnt spans' path angle and length
  // The current span.
  bool in_span_ = false;
  Eigen::Matrix3d R_world_cam_start_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d Q_ = Eigen::Matrix3d::Identity();  // the gyro's rotation, span start <- now
  Eigen::Matrix3d J_ = Eigen::Matrix3d::Zero();
  std::int64_t span_us_ = 0;
  double turn_rad_ = 0;  // the path angle: a spin's whole turns, which Q_ cannot show
};

}  // namespace evalt
