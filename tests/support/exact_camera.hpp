#pragma once
// The evalt camera model of an ExactFlight's camera (kept apart from exact_flight.hpp, which
// must not depend on evalt's geometry).

#include <numbers>

#include "evalt/geometry/camera_model.hpp"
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

}  // namespace evalt::test
