#pragma once
/// @file
/// The pinhole camera with radial-tangential distortion, and the conversions between pixels
/// and unit directions (the camera YAML that describes one is read in `evalt/io/camera_yaml.hpp`).

#include <array>

#include <Eigen/Core>
#include <opencv2/core/types.hpp>

namespace evalt {

/// Intrinsics, distortion, mounting tilt and IMU alignment of the event camera.
///
/// Pixel p = (x, y) maps to the normalised ray a = ((x_u - cx) / fx, (y_u - cy) / fy, 1) of its
/// undistorted position (x_u, y_u), and to the unit direction d = a / |a| (camera frame).
/// Distortion is OpenCV's five-parameter model (k1, k2, p1, p2, k3).
struct CameraModel {
  cv::Size resolution{640, 480};       ///< (width, height), pixels
  double fx = 0, fy = 0;               ///< focal lengths, pixels
  double cx = 0, cy = 0;               ///< principal point, pixels
  std::array<double, 5> distortion{};  ///< k1, k2, p1, p2, k3
  double tilt_deg = 45;                ///< downward tilt of the optical axis below the body x axis, degrees
  /// Rotates IMU-frame vectors into the camera frame: w_cam = R_cam_imu w_imu.
  Eigen::Matrix3d R_cam_imu = Eigen::Matrix3d::Identity();

  bool has_distortion() const noexcept;

  /// Normalised ray a (z = 1) of a distorted pixel. Undistorts iteratively (to 1e-10 in
  /// normalised units); exact for zero distortion.
  Eigen::Vector3d ray(cv::Point2d pixel) const;
  /// Unit direction of a pixel, camera frame.
  Eigen::Vector3d direction(cv::Point2d pixel) const { return ray(pixel).normalized(); }
  /// Pixel (distorted) of a camera-frame direction with positive z.
  cv::Point2d project(const Eigen::Vector3d& direction_cam) const;

  /// Checks every value; throws `ConfigError` naming the bad one.
  void validate() const;
};

}  // namespace evalt
