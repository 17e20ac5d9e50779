#pragma once
// `evalt simulate`'s flight options: the flags that shape the simulated flight, mapped onto the
// simulator's config (the PX4 log's and the folder's stay with the command).

#include <string>

#include <CLI/CLI.hpp>

#include "evalt/sim/flight_simulator.hpp"

namespace evalt::app {

/// What the user chose of the simulated flight, as parsed.
struct SimulateOptions {
  sim::FlightSimulatorConfig sim;  ///< the flags that are the config's own fields
  std::string scenario = "mission", sensitivity = "medium", interpolation = "hermite", texture;
  std::string format = "aedat4";  ///< the events file's: aedat4 or csv
  int width = 640, height = 480;
  unsigned long long seed = 1;
};

/// Adds `--scenario --duration --start --seed --width --height --efps --sensitivity --lux
/// --texture --texture-scale --buildings --step-px --keyframe-px --interpolation --band-stride
/// --distortion-k1 --wind-n --wind-e --gust --aoa-deg --format` to `cli`.
void add_simulate_options(CLI::App& cli, SimulateOptions& options);

/// The simulator's config, checked (ranges, names, the events' format); throws `ConfigError`.
/// `--keyframe-px` not given on `cli` is `--step-px`'s: every image rendered.
sim::FlightSimulatorConfig simulator_config(const SimulateOptions& options, const CLI::App& cli);

}  // namespace evalt::app
