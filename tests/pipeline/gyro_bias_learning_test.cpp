// The gyro's bias learnt in a whole pipeline: the IMU's frame is not the camera's (the
// simulated camera is tilted in the body, whose axes the IMU has), part of the bias is in the
// config's `gyro_bias`, and the slices report the total in the IMU's frame.
#include <gtest/gtest.h>

#include <numbers>
#include <optional>
#include <vector>

#include "evalt/pipeline/pipeline.hpp"
#include "evalt/sim/flight_simulator.hpp"

namespace evalt {
namespace {

constexpr double deg = std::numbers::pi / 180;

TEST(GyroBiasLearning, ThePipelineReportsTheWholeBiasInTheImusFrame) {
  sim::FlightSimulatorConfig sim;
  sim.scenario = sim::Scenario::mission;  // its banks turn the camera about every axis
  sim.duration_s = 6.5;
  sim.resolution = {160, 120};
  sim.seed = 5;
  sim.gyro_bias_sigma = 0;
  sim::FlightSimulator simulator(sim);
  ASSERT_FALSE(simulator.camera().R_cam_imu.isIdentity(1e-6));
  // About a degree per second on each axis (a faulty gyro's), a third of it known: read in the
  // camera's frame, each axis would be off by more than half of that.
  const Eigen::Vector3d bias(1.2 * deg, -0.9 * deg, 0.75 * deg);
  std::vector<ImuSample> imu = simulator.logs().imu;
  for (ImuSample& s : imu) s.gx += bias.x(), s.gy += bias.y(), s.gz += bias.z();
  PipelineConfig config;
  config.gyro_bias = bias / 3;

  std::optional<GyroBiasEstimate> last;
  Pipeline pipeline(config, simulator.camera(), [&](const SliceResult& r) {
    if (r.gyro_bias) last = r.gyro_bias;
  });
  pipeline.push_imu(imu);
  pipeline.push_telemetry(simulator.logs().telemetry);
  EventBuffer batch;
  while (simulator.read(batch)) pipeline.push_events(batch);
  pipeline.finish();

  ASSERT_TRUE(last);
  EXPECT_GE(last->spans, 2);
  EXPECT_EQ(last->rejected_spans, 0);
  for (int axis = 0; axis < 3; ++axis) {
    const double sigma = last->sigma_rad_s[axis];
    EXPECT_GT(sigma, 0) << axis;
    EXPECT_LT(sigma, 0.15 * deg) << axis;
    // The attitude's noise (0.2 degrees a sample) and 1 % of the banks' rates: a tenth of a
    // degree per second.
    EXPECT_NEAR(last->bias_rad_s[axis], bias[axis], 3 * sigma) << axis;
  }
}

}  // namespace
}  // namespace evalt
