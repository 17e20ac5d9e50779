#pragma once
/// @file
/// `evalt simulate`: a synthetic event-camera flight with its sensor logs and ground truth,
/// written as a flight folder of the contract.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <opencv2/core/types.hpp>

#include "evalt/geometry/camera_model.hpp"
#include "evalt/sim/event_camera.hpp"
#include "evalt/sim/trajectory.hpp"

namespace evalt::sim {

/// FlightSimulator's parameters.
struct FlightSimulatorConfig {
  Scenario scenario = Scenario::mission;
  double duration_s = 0;                  ///< 0: the scenario's own length
  std::uint64_t seed = 1;
  cv::Size resolution{640, 480};
  /// Lens: horizontal field of view, degrees. The default 71.6 degrees is a 4 mm lens on the
  /// DVXplorer Micro's 9 um pixels (fx = fy = 444 px at 640x480).
  double horizontal_fov_deg = 71.6;
  double tilt_deg = 45;
  std::array<double, 5> distortion{};     ///< k1 k2 p1 p2 k3 of the simulated lens
  Sensitivity sensitivity = Sensitivity::medium;
  int efps = 1000;                        ///< 0: continuous timestamps
  double lux = 1000;
  std::optional<std::filesystem::path> texture;
  double texture_metres_per_pixel = 0.05;
  int buildings = 0;                      ///< box buildings beside the flight path
  Eigen::Vector3d wind_ned = Eigen::Vector3d::Zero();
  bool aedat4 = true;                     ///< events.aedat4 (else events.csv)
  double max_step_px = 0.5;               ///< image motion allowed between two rendered images
  std::int64_t min_step_us = 20;
  std::int64_t max_step_us = 5'000;
  // Other sensors
  double imu_rate_hz = 800, gyro_noise = 0.003, accel_noise = 0.05;  ///< rad/s, m/s^2 per sample
  double gyro_bias_sigma = 0.002;         ///< a constant bias per axis drawn with this spread, rad/s
  double telemetry_rate_hz = 50, airspeed_noise = 0.3, attitude_noise_deg = 0.2;
  double truth_rate_hz = 10, truth_noise = 0.02;
};

/// What a run produced.
struct SimulationSummary {
  std::int64_t events = 0;
  std::int64_t steps = 0;    ///< rendered images
  double simulated_s = 0;
  double wall_s = 0;
  CameraModel camera;
};

/// Simulates the flight and writes `events.aedat4|csv, imu.csv, telemetry.csv, rtk.csv,
/// camera.yaml` into `folder` (created if needed). Events are written as they are made
/// (constant memory). `progress`, when given, is called with the fraction done.
/// Deterministic for a given seed and config, whatever the thread count.
SimulationSummary simulate_flight(const FlightSimulatorConfig& config, const std::filesystem::path& folder,
                                  const std::function<void(double)>& progress = {});

/// The camera model the simulator uses for `config`.
CameraModel simulated_camera(const FlightSimulatorConfig& config);

}  // namespace evalt::sim
