#include "evalt/sim/flight_simulator.hpp"

#include <gtest/gtest.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "evalt/geometry/frames.hpp"
#include "evalt/sim/scene.hpp"
#include "test_util.hpp"

namespace evalt::sim {
namespace {

constexpr double deg = std::numbers::pi / 180.0;

FlightSimulatorConfig small(Scenario s, double duration) {
  FlightSimulatorConfig c;
  c.scenario = s;
  c.duration_s = duration;
  c.resolution = {96, 72};
  return c;
}

EventBuffer events_of(FlightSimulatorConfig config) {
  FlightSimulator simulator(std::move(config));
  return read_all(simulator);
}

TEST(SceneRenderer, ACheckerboardSeenFromAboveHasThePredictedSquareSize) {
  test::TempDir dir;
  // 8 px squares of 0.25 m. Half squares at the borders, so that the mirrored tiling continues
  // the checkerboard without a seam.
  cv::Mat board(64, 64, CV_8U);
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) board.at<std::uint8_t>(y, x) = (((x + 4) / 8 + (y + 4) / 8) % 2) ? 230 : 25;
  }
  cv::imwrite((dir / "board.png").string(), board);
  CameraModel cam;
  cam.resolution = {320, 240};
  cam.fx = cam.fy = 200;
  cam.cx = 159.5;
  cam.cy = 119.5;
  cam.tilt_deg = 90;
  const GroundTexture texture({1, dir / "board.png", 0.25 / 8});
  const SceneRenderer renderer(cam, texture);
  const double h = 10;  // camera 10 m above the ground, looking straight down
  cv::Mat L;
  renderer.render(R_body_cam(90 * deg), {0.3, 0.2, -h}, L);
  // One square is 0.25 m: at 10 m and f = 200 px, 5 px. Count light/dark changes along the
  // centre row: 320 px / 5 px = 64 transitions.
  int transitions = 0;
  const float* row = L.ptr<float>(120);
  for (int x = 1; x < 320; ++x) transitions += (row[x] > -0.8f) != (row[x - 1] > -0.8f);
  EXPECT_NEAR(transitions, 64, 1);
  EXPECT_NEAR(renderer.depth_at(R_body_cam(90 * deg), {0, 0, -h}, 0.5, 0.5), h, 0.1);
}

TEST(FlightSimulator, MakesAFlightWhoseTruthIsTheCameraHeight) {
  FlightSimulator simulator(small(Scenario::mission, 0.6));
  const FlightLogs& logs = simulator.logs();
  const auto& truth = logs.truth;
  ASSERT_EQ(truth.size(), 7u);  // 10 Hz over 0.6 s, both ends
  const Trajectory t({Scenario::mission, 0.6});
  for (const auto& g : truth) {
    EXPECT_NEAR(g.altitude, t.state(static_cast<double>(g.t - 1'000'000) * 1e-6).altitude, 0.1);
    EXPECT_EQ(g.phase, "cruise");
  }
  EXPECT_NEAR(static_cast<double>(logs.imu.size()), 0.6 * 800, 2);
  // Level flight: the accelerometer reads -g along body z, near enough.
  EXPECT_NEAR(logs.imu[200].az, -9.81 * std::cos(3 * deg), 0.3);
  EXPECT_NEAR(logs.telemetry[10].airspeed, 15, 1.5);
  // The IMU is the body's; the camera model says how to rotate it into the camera frame.
  EXPECT_TRUE(simulator.camera().R_cam_imu.isApprox(R_body_cam(45 * deg).transpose()));
  EXPECT_DOUBLE_EQ(simulator.progress(), 0.0);
  const auto events = read_all(simulator);
  EXPECT_DOUBLE_EQ(simulator.progress(), 1.0);
  EXPECT_GT(events.size(), 1000u);
  const SimulationSummary summary = simulator.summary();
  EXPECT_EQ(summary.events, static_cast<std::int64_t>(events.size()));
  EXPECT_DOUBLE_EQ(summary.simulated_s, 0.6);
  EventBuffer after;
  EXPECT_FALSE(simulator.read(after));  // the stream has ended
  for (std::size_t i = 1; i < events.size(); ++i) ASSERT_LE(events[i - 1].t, events[i].t);
  for (const auto& e : events) ASSERT_EQ(e.t % 1000, 0);  // 1000 EFPS grid
}

TEST(FlightSimulator, GyroSamplesAreTheBodyRatesPlusNoise) {
  FlightSimulatorConfig c = small(Scenario::rotation, 1.0);
  c.gyro_bias_sigma = 0;
  const FlightSimulator simulator(c);
  const Trajectory t({Scenario::rotation, 1.0});
  double worst = 0;
  for (const auto& s : simulator.logs().imu) {
    const Eigen::Vector3d w = t.state(static_cast<double>(s.t - 1'000'000) * 1e-6).rate_body;
    worst = std::max(worst, (Eigen::Vector3d(s.gx, s.gy, s.gz) - w).norm());
  }
  EXPECT_LT(worst, 6 * 0.003 * std::sqrt(3.0));  // six sigma of the white noise
}

TEST(FlightSimulator, DeterministicForASeedWhateverTheThreads) {
  const EventBuffer a = events_of(small(Scenario::cruise, 0.2));
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const EventBuffer b = events_of(small(Scenario::cruise, 0.2));
  cv::setNumThreads(threads);
  FlightSimulatorConfig other = small(Scenario::cruise, 0.2);
  other.seed = 2;
  EXPECT_EQ(a, b);
  EXPECT_NE(a, events_of(other));
  const FlightSimulator x(small(Scenario::cruise, 0.2)), y(small(Scenario::cruise, 0.2));
  ASSERT_EQ(x.logs().imu.size(), y.logs().imu.size());
  for (std::size_t i = 0; i < x.logs().imu.size(); ++i) EXPECT_EQ(x.logs().imu[i].gx, y.logs().imu[i].gx);
}

TEST(FlightSimulator, EventsFollowTheReadoutGrid) {
  FlightSimulatorConfig c = small(Scenario::cruise, 0.2);
  c.efps = 250;
  const EventBuffer events = events_of(c);
  ASSERT_FALSE(events.empty());
  for (const auto& e : events) ASSERT_EQ(e.t % 4000, 0);
}

}  // namespace
}  // namespace evalt::sim
