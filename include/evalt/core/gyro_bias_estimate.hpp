#pragma once
/// @file
/// The gyro's bias learnt against the telemetry's attitude, as a slice's result and the report
/// give it (`GyroBiasEstimator` makes it).

#include <Eigen/Core>

namespace evalt {

/// The gyro's bias in the IMU frame, rad/s: the config's `gyro_bias` plus what was learnt, so
/// that it can be written into a config's `gyro_bias` as it is.
struct GyroBiasEstimate {
  Eigen::Vector3d bias_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma_rad_s = Eigen::Vector3d::Zero();  ///< per axis, of what was learnt
  int spans = 0;                                          ///< spans learnt from
  int rejected_spans = 0;                                 ///< spans left out as outliers (a heading reset, say)
};

}  // namespace evalt
