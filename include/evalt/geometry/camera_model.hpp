#pragma once
/// @file
/// The pinhole camera with radial-tangential distortion, and the conversions between pixels
/// and unit directions (the camera YAML that describes one is read in `evalt/io/calibration/camera_yaml.hpp`).

#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <opencv2/core/types.hpp>

namespace evalt {

/// How a lens distorts: the two models Kalibr calibrates for pinhole cameras.
enum class DistortionModel {
  radtan,       ///< OpenCV's radial-tangential model: k1, k2, p1, p2, k3 (Kalibr's `radtan`: k3 = 0)
  equidistant,  ///< the fisheye model (OpenCV's fisheye, Kalibr's `equidistant`): k1..k4, the fifth 0
};

/// Intrinsics, distortion, mounting tilt and IMU alignment of the event camera.
///
/// Pixel p = (x, y) maps to the normalised ray a = ((x_u - cx) / fx, (y_u - cy) / fy, 1) of its
/// undistorted position (x_u, y_u), and to the unit direction d = a / |a| (camera frame).
/// Radial-tangential: x_d = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + tangential(p1, p2). Equidistant:
/// with theta = atan(r), x_d = x theta_d / r, theta_d = theta (1 + k1 theta^2 + ... + k4 theta^8).
struct CameraModel {
  cv::Size resolution{640, 480};  ///< (width, height), pixels
  double fx = 0, fy = 0;          ///< focal lengths, pixels
  double cx = 0, cy = 0;          ///< principal point, pixels
  DistortionModel distortion_model = DistortionModel::radtan;
  std::array<double, 5> distortion{};  ///< radtan: k1, k2, p1, p2, k3; equidistant: k1, k2, k3, k4, 0
  double tilt_deg = 45;                ///< downward tilt of the optical axis below the body x axis, degrees
  /// How well the focal length is known, relative (1 sigma): the depth scales with it. 0.5 %:
  /// a checkerboard calibration's fx, which its reprojection fit gives to 0.1-0.5 %.
  double focal_length_sigma = 0.005;
  /// How well the tilt is known, degrees (1 sigma): at 45 degrees in level flight the depth
  /// changes by 3.5 % per degree of it. 0.5: a mount measured with a protractor or an
  /// inclinometer; a camera-IMU calibration (Kalibr) gives it to about 0.1.
  double tilt_sigma_deg = 0.5;
  /// Rotates IMU-frame vectors into the camera frame: w_cam = R_cam_imu w_imu.
  Eigen::Matrix3d R_cam_imu = Eigen::Matrix3d::Identity();
  /// The IMU's origin in the camera frame, m (Kalibr's T_cam_imu translation): the derotation
  /// does not need it, but a dataset whose poses are the IMU's places the camera by it.
  Eigen::Vector3d t_cam_imu = Eigen::Vector3d::Zero();
  /// The camera IMU's clock minus the camera's, us (Kalibr's `timeshift_cam_imu`:
  /// t_imu = t_cam + shift); `read_flight` takes it off the IMU's timestamps.
  std::int64_t imu_time_shift_us = 0;

  /// False only for a pinhole: the radial-tangential model with every coefficient zero. The
  /// equidistant model is a fisheye projection even with zero coefficients.
  bool has_distortion() const noexcept;

  /// Normalised ray a (z = 1) of a distorted pixel. Undistorts iteratively (to 1e-10 in
  /// normalised units); exact for a pinhole. Equidistant: rays within 90 degrees of the
  /// axis only. NaN where no ray reaches the pixel: past the fold of a strong barrel
  /// distortion, or beyond 90 degrees (`validate` refuses a camera with such a pixel).
  Eigen::Vector3d ray(cv::Point2d pixel) const;
  /// Unit direction of a pixel, camera frame.
  Eigen::Vector3d direction(cv::Point2d pixel) const { return ray(pixel).normalized(); }
  /// Pixel (distorted) of a camera-frame direction with positive z.
  cv::Point2d project(const Eigen::Vector3d& direction_cam) const;

  /// Checks every value, and that every pixel has one ray: the image border round-trips through
  /// `project(ray(p))` to 1e-3 px (the corners and at most 4096 pixels), and the radial map rises
  /// all the way out to the border's rays; throws `ConfigError` naming the bad one.
  void validate() const;
};

}  // namespace evalt
