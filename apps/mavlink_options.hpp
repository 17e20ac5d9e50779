#pragma once
// The MAVLink output's options, shared by `run --tlog` and `live`.

#include <string>

#include <CLI/CLI.hpp>

#include "evalt/evaluation/flight_run.hpp"
#include "evalt/mavlink/altitude_output.hpp"

namespace evalt::app {

struct MavlinkOutputOptions {
  std::string messages = "distance-sensor";
  int system_id = 1;
  int component_id = mavlink::values::comp_id_visual_inertial_odometry;
};

/// Adds `--mavlink-messages --mavlink-sysid --mavlink-compid` to `cli`.
void add_mavlink_output_options(CLI::App& cli, MavlinkOutputOptions& options);

/// The output's config, checked; throws `ConfigError`.
mavlink::AltitudeOutputConfig mavlink_output_config(const MavlinkOutputOptions& options);

/// The same for `run`, which sends only into a `.tlog`: also throws `ConfigError` "<option>
/// needs --tlog" when an output option was given on `cli` but `have_tlog` is false (it would
/// be ignored).
mavlink::AltitudeOutputConfig mavlink_output_config(const MavlinkOutputOptions& options, const CLI::App& cli,
                                                    bool have_tlog);

/// Prints what `run` wrote into the `.tlog` at `tlog`, by message, and warns when estimates
/// sent no DISTANCE_SENSOR (tilt beyond 60 degrees).
void print_mavlink_run(const FlightRun& run, const std::filesystem::path& tlog);

}  // namespace evalt::app
