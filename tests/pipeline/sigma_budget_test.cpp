// The output's sigma on a flight whose estimate is biased on purpose: the estimator is told
// an angle of attack 4 degrees off the airframe's. Along the nose the bias stays, and the
// sigma must cover it from 3 s on; with the direction of travel from the flow (no ground
// velocity in the telemetry) the calibration removes most of it, and the sigma still covers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "evalt/pipeline/pipeline.hpp"
#include "evalt/sim/flight_simulator.hpp"

namespace evalt {
namespace {

struct Coverage {
  int slices = 0, within_2_sigma = 0;
  double mean_error = 0, mean_sigma = 0;  // relative, signed error
};

/// A simulated flight whose telemetry has the airspeed and the attitude only.
struct Recorded {
  std::unique_ptr<sim::FlightSimulator> simulator;
  std::vector<TelemetrySample> telemetry;
  EventBuffer events;
};

Recorded record(const sim::FlightSimulatorConfig& config) {
  Recorded r{std::make_unique<sim::FlightSimulator>(config), {}, {}};
  r.telemetry = r.simulator->logs().telemetry;
  for (TelemetrySample& s : r.telemetry) s.vn = s.ve = s.vd = s.groundspeed = std::nullopt;
  EventBuffer batch;
  while (r.simulator->read(batch)) r.events.insert(r.events.end(), batch.begin(), batch.end());
  return r;
}

Coverage covered_after(const Recorded& flight, double told_aoa_deg, VelocitySourceChoice source, double after_s) {
  PipelineConfig config;
  config.altitude.angle_of_attack_deg = told_aoa_deg;
  config.velocity.source = source;
  Coverage c;
  const sim::Trajectory& truth = flight.simulator->trajectory();
  Pipeline pipeline(config, flight.simulator->camera(), [&](const SliceResult& r) {
    const double t = static_cast<double>(r.t_us - 1'000'000) * 1e-6;  // the simulator's clock starts at 1 s
    if (t < after_s || !r.altitude_m || !r.altitude_sigma_m) return;
    const double h = truth.state(t).altitude;
    ++c.slices;
    c.within_2_sigma += std::abs(*r.altitude_m - h) <= 2 * *r.altitude_sigma_m ? 1 : 0;
    c.mean_error += *r.altitude_m / h - 1;
    c.mean_sigma += *r.altitude_sigma_m / h;
  });
  pipeline.push_imu(flight.simulator->logs().imu);
  pipeline.push_telemetry(flight.telemetry);
  pipeline.push_events(flight.events);
  pipeline.finish();
  c.mean_error /= std::max(c.slices, 1);
  c.mean_sigma /= std::max(c.slices, 1);
  return c;
}

TEST(SigmaBudget, AWrongAngleOfAttackIsCoveredWithinThreeSeconds) {
  sim::FlightSimulatorConfig sim;
  sim.scenario = sim::Scenario::cruise;
  sim.duration_s = 5;
  sim.resolution = {320, 240};
  sim.seed = 47;
  sim.angle_of_attack_deg = 1;
  const Recorded flight = record(sim);
  const Coverage told_truth = covered_after(flight, 1, VelocitySourceChoice::nose, 3);
  for (const VelocitySourceChoice source : {VelocitySourceChoice::nose, VelocitySourceChoice::flow_direction}) {
    const Coverage c = covered_after(flight, 1 + 4, source, 3);
    std::printf(
        "%s: %d slices from 3 s, mean error %+.2f %% (told the truth: %+.2f %%), mean sigma %.2f %%, "
        "within 2 sigma %.0f %%\n",
        source == VelocitySourceChoice::nose ? "nose" : "flow direction", c.slices, 100 * c.mean_error,
        100 * told_truth.mean_error, 100 * c.mean_sigma, 100.0 * c.within_2_sigma / std::max(c.slices, 1));
    ASSERT_GT(c.slices, 50);
    EXPECT_GE(c.within_2_sigma, 0.9 * c.slices);
    // Covered, not drowned: no wider than three times the error (or 1.5 %, what a good slice
    // of this flight claims).
    EXPECT_LT(c.mean_sigma, 3 * std::max(std::abs(c.mean_error), 0.015));
    if (source == VelocitySourceChoice::nose) {
      EXPECT_GT(std::abs(c.mean_error - told_truth.mean_error), 0.04);  // the bias is there
    }
  }
}

}  // namespace
}  // namespace evalt
