#pragma once
/// @file
/// The frames and their transforms, fixed once for the whole project (docs/method.md, "Frames, signs
/// and time"; the thesis writes the same relations with other sign conventions, so the tests
/// pin these: pure rotation gives zero translational flow, pure translation over a plane gives
/// back the plane's distance):
/// - camera C: x right, y down, z along the optical axis (OpenCV);
/// - body B: x nose, y right wing, z down (FRD, as PX4);
/// - world N: north-east-down; altitude is measured along +z of N, downward.
///
/// Names read right to left: `R_body_cam` maps camera-frame vectors into the body frame.

#include <cmath>

#include <Eigen/Core>

namespace evalt {

/// Camera to body for a camera on the nose tilted `tilt_rad` below the body x axis
/// (0 = looking forward, pi/2 = straight down): the thesis' T_cam->body(phi).
inline Eigen::Matrix3d R_body_cam(double tilt_rad) {
  const double s = std::sin(tilt_rad), c = std::cos(tilt_rad);
  Eigen::Matrix3d R;
  R << 0, -s, c,  //
      1, 0, 0,    //
      0, c, s;
  return R;
}

/// Body to world for roll (right wing down positive) and pitch (nose up positive):
/// R_y(pitch) R_x(roll). Yaw does not change the altitude and is left out.
inline Eigen::Matrix3d R_world_body(double roll_rad, double pitch_rad) {
  const double sr = std::sin(roll_rad), cr = std::cos(roll_rad);
  const double sp = std::sin(pitch_rad), cp = std::cos(pitch_rad);
  Eigen::Matrix3d Ry, Rx;
  Ry << cp, 0, sp,  //
      0, 1, 0,      //
      -sp, 0, cp;
  Rx << 1, 0, 0,   //
      0, cr, -sr,  //
      0, sr, cr;
  return Ry * Rx;
}

/// Body to world with the heading too: R_z(yaw) R_y(pitch) R_x(roll), yaw clockwise from north
/// seen from above (the aerospace ZYX sequence).
inline Eigen::Matrix3d R_world_body(double roll_rad, double pitch_rad, double yaw_rad) {
  const double sy = std::sin(yaw_rad), cy = std::cos(yaw_rad);
  Eigen::Matrix3d Rz;
  Rz << cy, -sy, 0,  //
      sy, cy, 0,     //
      0, 0, 1;
  return Rz * R_world_body(roll_rad, pitch_rad);
}

/// The unit vector towards flat ground (world +z) in the camera frame, for a camera mounted
/// `R_body_cam` on a body at this roll and pitch.
inline Eigen::Vector3d ground_normal_cam(double roll_rad, double pitch_rad, const Eigen::Matrix3d& R_body_cam) {
  return (R_world_body(roll_rad, pitch_rad) * R_body_cam).transpose().col(2);
}

}  // namespace evalt
