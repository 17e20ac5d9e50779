#pragma once
// A short simulated flight's settings, for tests that need a real stream in a second or two.

#include <cstdint>

#include <opencv2/core/types.hpp>

#include "evalt/sim/flight_simulator.hpp"

namespace evalt::test {

inline sim::FlightSimulatorConfig short_flight(sim::Scenario scenario, double duration_s, cv::Size resolution,
                                               std::uint64_t seed = 1) {
  sim::FlightSimulatorConfig c;
  c.scenario = scenario;
  c.duration_s = duration_s;
  c.resolution = resolution;
  c.seed = seed;
  return c;
}

}  // namespace evalt::test
