#pragma once
/// @file
/// Writes a flight's sensor logs as a PX4 log (ULog) on the autopilot's own clock: what a real
/// flight records beside the camera, for testing the whole real path on simulated flights.

#include <cstdint>
#include <filesystem>

#include "evalt/core/samples.hpp"

namespace evalt {

/// The autopilot's clock and what it logs.
struct Px4LogOptions {
  /// The autopilot's clock reads `boot_us + (t - first_t)(1 + drift_ppm 1e-6)` at camera time t,
  /// where first_t is the logs' first time (`px4_clock`).
  std::int64_t boot_us = 600'000'000;
  double drift_ppm = 0;
  /// GPS time (`time_utc_usec`) says the camera's clock is UTC, off by this, us.
  std::int64_t gps_time_error_us = 0;
  double ground_alt_m = 40;   ///< the ground's altitude above mean sea level (home position)
  int gyro_period_us = 4000;  ///< the autopilot's IMU (`sensor_combined`) resampled to this, us
};

/// Writes `vehicle_attitude` (from roll, pitch and yaw), `airspeed_validated`,
/// `vehicle_local_position` (the ground speed as vx), `sensor_combined` (the IMU, its gyro
/// linearly interpolated onto the autopilot's period), `vehicle_gps_position` (the truth plus
/// the ground's altitude, RTK fixed, with GPS time) and `home_position`, in time order,
/// complete or not at all (built in memory: simulated flights). Throws `InputError` when the
/// file cannot be written, `ConfigError` for logs without telemetry or IMU.
void write_px4_log(const std::filesystem::path& path, const FlightLogs& logs, const Px4LogOptions& options = {});

/// The camera-clock time `t` on the autopilot's clock of `options`, given the logs' first time.
std::int64_t px4_clock(std::int64_t t, std::int64_t first_t, const Px4LogOptions& options);

}  // namespace evalt
