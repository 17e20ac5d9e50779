#pragma once
/// @file
/// The camera YAML of the file contract (OpenCV FileStorage): `width, height` (integers),
/// `fx, fy, cx, cy, tilt_deg` (reals), `dist` (a sequence of five reals k1 k2 p1 p2 k3) and
/// optionally `R_cam_imu` (a 3x3 `!!opencv-matrix` rotating IMU-frame vectors into the camera
/// frame, w_cam = R_cam_imu w_imu; identity when absent).

#include <filesystem>

#include "evalt/geometry/camera_model.hpp"

namespace evalt {

/// Reads a camera YAML. Throws `InputError` naming the file and the key for a missing,
/// mistyped or absurd value (the model's own `validate()` decides what is absurd).
CameraModel read_camera_yaml(const std::filesystem::path& path);

/// Writes the camera YAML (complete or not at all); doubles keep every digit.
void write_camera_yaml(const std::filesystem::path& path, const CameraModel& camera);

}  // namespace evalt
