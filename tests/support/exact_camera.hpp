#pragma once
// The evalt camera model of an ExactFlight's camera (kept apart from exact_flight.hpp, which
// must not depend on evalt's geometry).

#include <numbers>
#include <numeric>

#include "evalt/geometry/camera_model.hpp"
#include "evalt/geometry/derotation.hpp"
#include "evalt/geometry/gyro_integrator.hpp"
#include "support/exact_flight.hpp"

namespace evalt::test {

inline CameraModel camera_of(const ExactFlight& f) {
  CameraModel c;
  c.resolution = f.size;
  c.fx = f.fx;
  c.fy = f.fy;
  c.cx = f.cx;
  c.cy = f.cy;
  c.distortion = f.dist;
  c.tilt_deg = f.tilt_rad * 180 / std::numbers::pi;
  c.R_cam_imu = f.R_cam_imu;
  return c;
}

/// The flight's exact flow over its interval, every vector, derotated by its own gyro; seen
/// through `calibrated` where given (a camera whose calibration differs from the true one),
/// and with `gyro_bias` (rad/s, IMU frame) subtracted from the gyro's exact rates.
inline DerotatedFlow derotated_exact_flow(const ExactFlight& f, double noise_px = 0, unsigned seed = 1,
                                          const CameraModel* calibrated = nullptr,
                                          const Eigen::Vector3d& gyro_bias = Eigen::Vector3d::Zero()) {
  const auto exact = make_exact_flow(f, noise_px, seed);
  const CameraModel cam = calibrated ? *calibrated : camera_of(f);
  const auto rotation =
      GyroIntegrator({.R_cam_imu = cam.R_cam_imu, .bias = gyro_bias}).rotation(exact.imu, f.t_from, f.t_to);
  std::vector<std::uint32_t> all(exact.flow.vectors.size());
  std::iota(all.begin(), all.end(), 0u);
  DerotatedFlow derotated;
  SphericalDerotator(cam).derotate(exact.flow, all, *rotation, derotated);
  return derotated;
}

}  // namespace evalt::test
