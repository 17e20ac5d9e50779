// The direction of travel from the flow, measured against the simulator's truth: the error a
// user can expect of `velocity_source: flow-direction` on a flight with sensor noise, lens
// blur of the edge image and tracking error (the analytic cases are in focus_of_expansion_test).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "evalt/altitude/focus_of_expansion.hpp"
#include "evalt/altitude/ground_plane_motion.hpp"
#include "evalt/geometry/frames.hpp"
#include "evalt/pipeline/pipeline.hpp"
#include "evalt/sim/flight_simulator.hpp"

namespace evalt {
namespace {

constexpr double deg = std::numbers::pi / 180;

struct DirectionErrors {
  std::vector<double> error_deg, sigma_deg;  // of the slices with a direction of their own
  std::vector<double> calibrated_error_deg;  // of the calibrated direction each slice used
  int slices_with_flow = 0;
  int off_the_flow = 0;  // slices with a calibration whose velocity did not come from it
};

/// Runs the pipeline over `sim` and compares each slice's own direction, and the calibrated
/// direction it used, with the true ground velocity in the camera frame.
DirectionErrors measure(const sim::FlightSimulatorConfig& sim, DirectionFit fit = DirectionFit::focus_of_expansion) {
  sim::FlightSimulator simulator(sim);
  const sim::Trajectory& truth = simulator.trajectory();
  PipelineConfig pipeline_config;
  // The flow's direction even where the telemetry has the ground velocity.
  pipeline_config.velocity.source = VelocitySourceChoice::flow_direction;
  pipeline_config.velocity.direction_fit = fit;
  const VelocityConfig& config = pipeline_config.velocity;
  const Eigen::Matrix3d R_body_camera = R_body_cam(sim.tilt_deg * deg);
  DirectionErrors out;
  FocusOfExpansion direction(config.direction);
  GroundPlaneMotion ground_plane(config.ground_plane);
  std::unique_ptr<Pipeline> pipeline;
  pipeline = std::make_unique<Pipeline>(pipeline_config, simulator.camera(), [&](const SliceResult& r) {
    const DerotatedFlow& flow = pipeline->derotated();
    if (flow.vectors.size() < 8) return;
    ++out.slices_with_flow;
    // Over the interval the flow spans; the simulator's clock starts at 1 s.
    const sim::FlightState s = truth.state(static_cast<double>((flow.t_from + flow.t_to) / 2 - 1'000'000) * 1e-6);
    const Eigen::Vector3d v_body = s.R_world_body.transpose() * s.velocity.normalized();
    const Eigen::Vector3d v_cam = R_body_camera.transpose() * v_body;
    // The ground's normal from the true attitude (the pipeline's comes from the telemetry).
    const Eigen::Vector3d down_cam = (s.R_world_body * R_body_camera).transpose().col(2);
    const TravelDirection t =
        fit == DirectionFit::ground_plane ? ground_plane.estimate(flow, down_cam) : direction.estimate(flow);
    if (t.valid) {
      out.error_deg.push_back(std::acos(std::clamp(v_cam.dot(t.direction_cam), -1.0, 1.0)) / deg);
      out.sigma_deg.push_back(
          std::hypot(config.direction_sigma_scale * t.sigma_deg, config.direction_shared_sigma_deg));
    }
    if (!r.travel_direction) return;
    const bool from_flow = r.velocity_source == VelocitySource::flow_groundspeed ||
                           r.velocity_source == VelocitySource::flow_airspeed ||
                           r.velocity_source == VelocitySource::calibrated_groundspeed ||
                           r.velocity_source == VelocitySource::calibrated_airspeed;
    if (r.skip_reason != SkipReason::no_telemetry && !from_flow) ++out.off_the_flow;
    const double a = r.travel_direction->angle_of_attack_deg * deg, b = r.travel_direction->sideslip_deg * deg;
    const Eigen::Vector3d calibrated(std::cos(a) * std::cos(b), std::sin(b), std::sin(a) * std::cos(b));
    out.calibrated_error_deg.push_back(std::acos(std::clamp(v_body.dot(calibrated), -1.0, 1.0)) / deg);
  });
  pipeline->push_imu(simulator.logs().imu);
  pipeline->push_telemetry(simulator.logs().telemetry);
  EventBuffer batch;
  while (simulator.read(batch)) pipeline->push_events(batch);
  pipeline->finish();
  return out;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

int within(const DirectionErrors& e, double k) {
  int n = 0;
  for (std::size_t i = 0; i < e.error_deg.size(); ++i) n += e.error_deg[i] <= k * e.sigma_deg[i] ? 1 : 0;
  return n;
}

// The stated bound, at 320x240 with the simulator's noise, in a 4 m/s crosswind (a 15 degree
// crab) at 3 degrees of angle of attack, a flight none of the settings was chosen on: a
// slice's own direction errs under 2 degrees on 90 % of the slices, its scaled sigma covers
// it at 2 sigma at least 80 % of the time (a two-dimensional normal: 86 %), and the calibrated
// direction that the estimates use errs under 1 degree once it has learnt for half a second.
void expect_within_the_stated_bound(const sim::FlightSimulatorConfig& sim, DirectionFit fit) {
  const DirectionErrors e = measure(sim, fit);
  ASSERT_GT(e.slices_with_flow, 20);
  const double n = static_cast<double>(e.error_deg.size());
  const std::size_t settled = e.calibrated_error_deg.size() / 2;
  ASSERT_GT(settled, 5u);
  const std::vector<double> late(e.calibrated_error_deg.begin() + static_cast<std::ptrdiff_t>(settled),
                                 e.calibrated_error_deg.end());
  std::printf(
      "%s: own direction on %.0f %% of %d slices with flow; error p50 %.2f p90 %.2f max %.2f degrees; sigma p50 %.2f; "
      "within 2 sigma %.0f %%, 3 sigma %.0f %%; calibrated, second half: max %.2f degrees\n",
      std::string(to_string(fit)).c_str(), 100 * n / e.slices_with_flow, e.slices_with_flow, quantile(e.error_deg, 0.5),
      quantile(e.error_deg, 0.9), quantile(e.error_deg, 1.0), quantile(e.sigma_deg, 0.5), 100 * within(e, 2) / n,
      100 * within(e, 3) / n, quantile(late, 1.0));
  EXPECT_EQ(e.off_the_flow, 0);
  EXPECT_GT(n / e.slices_with_flow, 0.9);
  EXPECT_LT(quantile(e.error_deg, 0.9), 2.0);
  EXPECT_GE(within(e, 2), 0.80 * n);
  EXPECT_LT(quantile(late, 1.0), 1.0);
}

TEST(TravelDirection, WithinTheStatedBoundOnASimulatedCrosswindFlight) {
  sim::FlightSimulatorConfig sim;
  sim.scenario = sim::Scenario::cruise;
  sim.duration_s = 1.5;
  sim.resolution = {320, 240};
  sim.seed = 41;
  sim.wind_ned = Eigen::Vector3d(0, 4, 0);  // a 15 degree crab
  sim.angle_of_attack_deg = 3;
  for (const DirectionFit fit : {DirectionFit::focus_of_expansion, DirectionFit::ground_plane}) {
    SCOPED_TRACE(std::string(to_string(fit)));
    expect_within_the_stated_bound(sim, fit);
  }
}

}  // namespace
}  // namespace evalt
