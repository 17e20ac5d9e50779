#pragma once
// The PX4 log mapping's options, shared by `convert LOG.ulg` and `run --ulog`.

#include <string>

#include <CLI/CLI.hpp>

#include "evalt/io/logs/ulog_flight.hpp"

namespace evalt::app {

/// What the user chose of `UlogMapping`, as parsed.
struct UlogOptions {
  UlogMapping mapping;
  std::string truth = "auto";
  double ground_alt_m = 0;
  double max_gap_s = 5;
};

/// Adds `--instance --imu-topic --attitude-topic --airspeed-topic --airspeed-field
/// --groundspeed-topic --gps-topic --home-topic --lidar-topic --gyro-bias-topic --truth --min-rtk-fix
/// --ground-alt-m --max-gap-s` to `cli`.
void add_ulog_options(CLI::App& cli, UlogOptions& options);

/// The mapping, checked (ranges, names); throws `ConfigError`, also when a mapping option was
/// given but `have_log` is false (it would be ignored). `--imu-topic` is left out of that
/// check: without a log it names a ROS bag's IMU topic.
UlogMapping ulog_mapping(const UlogOptions& options, const CLI::App& cli, bool have_log = true);

}  // namespace evalt::app
