#pragma once
/// @file
/// The camera's rotation over the interval between two slices, from the gyro.

#include <cstdint>
#include <optional>
#include <span>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "evalt/core/samples.hpp"

namespace evalt {

/// What the derotators need to know about the rotation over [t_from, t_to].
struct CameraRotation {
  /// Mean angular rate of the camera over the interval, camera frame, rad/s.
  Eigen::Vector3d mean_rate = Eigen::Vector3d::Zero();
  /// Orientation of the camera at t_to relative to t_from: a vector v expressed in the t_to
  /// camera frame is `delta * v` in the t_from camera frame.
  Eigen::Quaterniond delta = Eigen::Quaterniond::Identity();
  double interval_s = 0;  ///< t_to - t_from, seconds
};

/// GyroIntegrator's parameters.
struct GyroIntegratorConfig {
  /// IMU to camera rotation (the camera YAML's `R_cam_imu`): w_cam = R_cam_imu (w_imu - bias).
  Eigen::Matrix3d R_cam_imu = Eigen::Matrix3d::Identity();
  /// Gyro bias, IMU frame, rad/s; subtracted from every sample.
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
};

/// Selects the gyro samples of exactly [t_from, t_to], interpolating the rate linearly at both
/// ends, and returns their mean (the rate's integral over the interval, divided by its length)
/// and the composed rotation: one quaternion increment per sub-interval between samples, each
/// the exponential of the trapezoidal mean rate times its duration, multiplied in time order.
/// The exponential takes a small-angle branch, so a zero rate gives exactly the identity.
class GyroIntegrator final {
public:
  using Config = GyroIntegratorConfig;

  explicit GyroIntegrator(Config config = {}) : config_(config) {}

  /// `samples` ordered by time. Returns nothing when they do not cover [t_from, t_to]
  /// (no sample at or before t_from, or none at or after t_to) or when t_to <= t_from.
  std::optional<CameraRotation> rotation(std::span<const ImuSample> samples, std::int64_t t_from,
                                         std::int64_t t_to) const;

  const Config& config() const noexcept { return config_; }

private:
  Eigen::Vector3d rate_cam(const ImuSample& s) const;
  Config config_;
};

/// exp of a rotation vector (axis * angle) as a unit quaternion, exact also near zero.
Eigen::Quaterniond quaternion_exp(const Eigen::Vector3d& rotation_vector);

}  // namespace evalt
