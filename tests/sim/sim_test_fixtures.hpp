#pragma once
// What the simulator's tests share: a small flight, a camera pose on a trajectory, and the
// default camera at 160x120 over the procedural ground.

#include <numbers>

#include <Eigen/Core>

#include "evalt/geometry/frames.hpp"
#include "evalt/sim/flight_simulator.hpp"
#include "evalt/sim/scene.hpp"
#include "evalt/sim/trajectory.hpp"

namespace evalt::sim::fixtures {

inline constexpr double deg = std::numbers::pi / 180.0;

inline FlightSimulatorConfig small(Scenario s, double duration) {
  FlightSimulatorConfig c;
  c.scenario = s;
  c.duration_s = duration;
  c.resolution = {96, 72};
  return c;
}

struct Pose {
  Eigen::Matrix3d R_world_cam;
  Eigen::Vector3d position;
  CameraMotion motion;
};
inline Pose pose_at(const Trajectory& trajectory, double t, double tilt_deg = 45) {
  const FlightState s = trajectory.state(t);
  return {s.R_world_body * R_body_cam(tilt_deg * deg), s.position, {s.velocity, s.R_world_body * s.rate_body}};
}

/// The simulator's default camera at 160x120 over the procedural ground.
struct Scene160 {
  static CameraModel camera_160() {
    FlightSimulatorConfig config;
    config.resolution = {160, 120};
    return simulated_camera(config);
  }
  CameraModel camera = camera_160();
  GroundTexture texture{GroundTexture::Config{}};
  SceneRenderer renderer{camera, texture};
};

}  // namespace evalt::sim::fixtures
