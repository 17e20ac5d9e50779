#pragma once
// `evalt simulate`'s flight options: the flags that shape the simulated flight, mapped onto the
// simulator's config (the PX4 log's and the folder's stay with the command).

#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "evalt/sim/flight_simulator.hpp"

namespace evalt::app {

/// What the user chose of the simulated flight, as parsed.
struct SimulateOptions {
  sim::FlightSimulatorConfig sim;  ///< the flags that are the config's own fields
  std::string scenario = "mission", sensitivity = "medium", interpolation = "hermite", texture;
  std::string sensor_start = "first-image";
  /// aedat4 or csv: a flight folder with that events file; uzh-fpv: a UZH-FPV sequence
  std::string format = "aedat4";
  int width = 640, height = 480;
  unsigned long long seed = 1;
  int threads = 0;  ///< the simulation's threads; 0: all cores (OpenCV's default)
};

/// Adds `--scenario --duration --start --seed --width --height --efps --sensitivity --lux
/// --texture --texture-scale --buildings --step-px --keyframe-px --interpolation --band-stride
/// --distortion-k1 --wind-n --wind-e --gust --aoa-deg --sideslip-deg --turn-coordination --format
/// --threads` to `cli`.
void add_simulate_options(CLI::App& cli, SimulateOptions& options);

/// The simulator's config, checked (ranges, names, the events' format, the threads); throws `ConfigError`.
/// `--keyframe-px` not given on `cli` is `--step-px`'s: every image rendered.
sim::FlightSimulatorConfig simulator_config(const SimulateOptions& options, const CLI::App& cli);

/// The files `evalt simulate` writes into `dir` in `format` (a flight folder's, with
/// `flight.ulg` for `px4_log`, or a UZH-FPV sequence's).
std::vector<std::filesystem::path> simulate_outputs(const std::filesystem::path& dir, const std::string& format,
                                                    bool px4_log);

}  // namespace evalt::app
