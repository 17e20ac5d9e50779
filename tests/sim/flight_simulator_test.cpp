#include "evalt/sim/flight_simulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <numeric>
#include <unordered_map>

#include <Eigen/Geometry>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "evalt/core/error.hpp"
#include "evalt/geometry/frames.hpp"
#include "evalt/sim/keyframe_warp.hpp"
#include "evalt/sim/scene.hpp"
#include "evalt/sim/trajectory.hpp"
#include "sim/sim_test_fixtures.hpp"
#include "test_util.hpp"

namespace evalt::sim {
namespace {

using fixtures::deg;
using fixtures::pose_at;
using fixtures::Pose;
using fixtures::Scene160;
using fixtures::small;


EventBuffer events_of(FlightSimulatorConfig config) {
  FlightSimulator simulator(std::move(config));
  return read_all(simulator);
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

TEST(FlightSimulator, AConfigNeedingMoreMemoryThanTheMachineHasIsRefusedBeforeAnyIsTaken) {
  // 32767x32767 is in the documented range; it grew past 5 GB and ended as std::bad_alloc.
  FlightSimulatorConfig c;
  c.resolution = {32767, 32767};
  // 100 bytes a pixel without keyframes: the event camera's 44, the rays' 12, two renders and
  // the image between, and a step's events, 32.
  EXPECT_EQ(simulator_memory_bytes(c), 32767ull * 32767 * 100);
  try {
    check_simulator_memory(c, 8ull << 30);
    ADD_FAILURE() << "not refused";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "simulate: 32767x32767 needs about 100.0 GiB, this machine has 8.0 GiB");
  }
  c.keyframe_px = 2;  // and the renders' time derivatives
  EXPECT_EQ(simulator_memory_bytes(c), 32767ull * 32767 * 108);
  FlightSimulatorConfig small;
  small.resolution = {640, 480};
  EXPECT_NO_THROW(check_simulator_memory(small, 8ull << 30));
  EXPECT_NO_THROW(check_simulator_memory(c, 0));  // not known: not refused
  // The constructor checks against this machine, before it allocates.
  const std::uint64_t usable = usable_memory_bytes();
  if (usable == 0 || usable >= simulator_memory_bytes(c)) GTEST_SKIP() << "this machine has the memory";
  try {
    FlightSimulator simulator(c);
    ADD_FAILURE() << "not refused";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("32767x32767 needs about 108.0 GiB, this machine has"), std::string::npos);
  }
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

TEST(FlightSimulator, TheQuadsImuReadsItsDifferencedAttitudeAndItsThrust) {
  // The slalom's fast rates, without noise or bias: the gyro against the rate of the
  // differenced attitudes, the accelerometer against R^T (a - g) with the path's acceleration.
  FlightSimulatorConfig c = small(Scenario::quad, 2.0);
  c.start_s = 7.4;
  c.gyro_bias_sigma = c.gyro_noise = c.accel_noise = 0;
  const FlightSimulator simulator(c);
  const Trajectory& t = simulator.trajectory();
  double peak = 0;
  for (const ImuSample& s : simulator.logs().imu) {
    const double at = static_cast<double>(s.t - 1'000'000) * 1e-6;
    if (at < 1e-3 || at > t.duration() - 1e-3) continue;  // the difference needs both sides
    const double h = 1e-5;
    const Eigen::Matrix3d R = t.state(at).R_world_body;
    const Eigen::Matrix3d W = R.transpose() * (t.state(at + h).R_world_body - t.state(at - h).R_world_body) / (2 * h);
    const Eigen::Vector3d differenced(0.5 * (W(2, 1) - W(1, 2)), 0.5 * (W(0, 2) - W(2, 0)), 0.5 * (W(1, 0) - W(0, 1)));
    const Eigen::Vector3d gyro(s.gx, s.gy, s.gz);
    EXPECT_LT((gyro - differenced).norm(), 1e-5) << at;
    peak = std::max(peak, gyro.norm());
    const FlightState state = t.state(at);
    const Eigen::Vector3d f = state.R_world_body.transpose() * (state.acceleration - Eigen::Vector3d(0, 0, 9.81));
    EXPECT_LT((Eigen::Vector3d(s.ax, s.ay, s.az) - f).norm(), 1e-3) << at;
  }
  EXPECT_GT(peak, 4.0);  // rad/s: the slalom's snap from side to side
}

TEST(FlightSimulator, ASkiddingTurnsTruthAndGyroHaveItsSideslip) {
  // The s-turn's 35 degree bank held with the body's pitch kept: the air from the right by
  // asin(sin 35 sin 2) = 1.15 degrees, the gyro reading the skidding attitude's own rate.
  FlightSimulatorConfig c = small(Scenario::s_turn, 1.0);
  c.start_s = 9;
  c.angle_of_attack_deg = 2;
  c.turn_coordination = 0;
  c.gyro_bias_sigma = c.gyro_noise = 0;
  const FlightSimulator simulator(c);
  const Trajectory& t = simulator.trajectory();
  EXPECT_NEAR(t.state(0.5).sideslip, std::asin(std::sin(35 * deg) * std::sin(2 * deg)), 1e-6);
  EXPECT_NEAR(t.state(0.5).pitch, 2 * deg, 1e-12);
  for (const ImuSample& s : simulator.logs().imu) {
    const Eigen::Vector3d w = t.state(static_cast<double>(s.t - 1'000'000) * 1e-6).rate_body;
    EXPECT_LT((Eigen::Vector3d(s.gx, s.gy, s.gz) - w).norm(), 1e-12);
  }
  c.turn_coordination = 1;
  c.sideslip_deg = -2;
  EXPECT_NEAR(FlightSimulator(c).trajectory().state(0.5).sideslip, -2 * deg, 1e-12);
}

TEST(FlightSimulator, PosesInTheZupWorldOnTheEventsClock) {
  const FlightSimulator simulator(small(Scenario::quad, 0.5));
  const std::vector<PoseSample> poses = simulator.poses_zup(200);
  ASSERT_EQ(poses.size(), 101u);  // both ends
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const PoseSample& p = poses[k];
    EXPECT_EQ(p.t, 1'000'000 + static_cast<std::int64_t>(k) * 5000);
    const FlightState s = simulator.trajectory().state(static_cast<double>(k) * 0.005);
    EXPECT_EQ(p.pz, s.altitude);
    EXPECT_EQ(p.px, s.position.x());
    EXPECT_EQ(p.py, -s.position.y());
    const Eigen::Quaterniond q(p.qw, p.qx, p.qy, p.qz);
    EXPECT_GE(p.qw, 0);
    EXPECT_NEAR(q.norm(), 1, 1e-15);
    EXPECT_LT((q.toRotationMatrix() - R_zup_ned() * s.R_world_body).norm(), 1e-14);
  }
  EXPECT_THROW(simulator.poses_zup(0), ConfigError);
  EXPECT_THROW(simulator.poses_zup(2e4), ConfigError);
}

TEST(FlightSimulator, TheGroundVelocityErrsAsAGpsDoesAndWandersOverSeconds) {
  FlightSimulatorConfig c = small(Scenario::cruise, 400);
  const FlightSimulator simulator(c);
  const Trajectory t({Scenario::cruise, 400});
  std::vector<Eigen::Vector3d> error;
  for (const TelemetrySample& s : simulator.logs().telemetry) {
    const FlightState truth = t.state(static_cast<double>(s.t - 1'000'000) * 1e-6);
    error.emplace_back(*s.vn - truth.velocity.x(), *s.ve - truth.velocity.y(), *s.vd - truth.velocity.z());
    // The ground speed is the velocity's, error and all.
    ASSERT_NEAR(*s.groundspeed, std::hypot(*s.vn, *s.ve), 1e-9);
  }
  ASSERT_EQ(error.size(), 20'001u);  // 50 Hz
  // Per axis: 0.1 m/s, and correlated as exp(-lag / 2 s): 0.61 after 1 s, 0.08 after 5 s.
  for (int k = 0; k < 3; ++k) {
    const auto correlation = [&](std::size_t lag) {
      double xy = 0, xx = 0;
      for (std::size_t i = 0; i + lag < error.size(); ++i) xy += error[i][k] * error[i + lag][k];
      for (const auto& e : error) xx += e[k] * e[k];
      return xy / xx;
    };
    double ss = 0;
    for (const auto& e : error) ss += e[k] * e[k];
    // 400 s hold about 100 independent stretches of 4 s: a 10 % spread.
    EXPECT_NEAR(std::sqrt(ss / static_cast<double>(error.size())), 0.1, 0.03) << k;
    EXPECT_NEAR(correlation(1), std::exp(-0.02 / 2), 0.02) << k;
    EXPECT_NEAR(correlation(50), std::exp(-0.5), 0.15) << k;
    EXPECT_NEAR(correlation(250), std::exp(-2.5), 0.15) << k;
  }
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

TEST(FlightSimulator, ASettledSensorFiresAtItsSteadyRateFromTheFlightsStart) {
  // Switched on at the first image, the sensor is silent until the ground has moved a threshold's
  // worth; settled, or switched on over other ground, it fires from the start as it will later,
  // and without watching this ground first its pixels near a threshold would all fire at once.
  const auto rates = [](SensorStart start, double settle_px) {
    FlightSimulatorConfig c = small(Scenario::cruise, 0.3);
    c.resolution = {160, 120};
    c.sensor_start = start;
    c.settle_px = settle_px;
    const EventBuffer events = events_of(c);
    const auto per_ms = [&](std::int64_t from_ms, std::int64_t to_ms) {
      const auto n = std::count_if(events.begin(), events.end(), [&](const Event& e) {
        return e.t >= 1'000'000 + from_ms * 1000 && e.t < 1'000'000 + to_ms * 1000;
      });
      return static_cast<double>(n) / static_cast<double>(to_ms - from_ms);
    };
    return std::pair{per_ms(0, 20), per_ms(150, 300)};
  };
  const auto [first_start, first_steady] = rates(SensorStart::first_image, 64);
  const auto [settled_start, settled_steady] = rates(SensorStart::settled, 64);
  const auto [unsettled_start, unsettled_steady] = rates(SensorStart::settled, 0);
  const auto [elsewhere_start, elsewhere_steady] = rates(SensorStart::elsewhere, 64);
  // Measured 23 | 74 | 140 events a millisecond in the first 20 ms against 74-78 from 150 ms on.
  EXPECT_LT(first_start, 0.5 * first_steady);
  EXPECT_NEAR(settled_start / settled_steady, 1.0, 0.15);
  EXPECT_GT(unsettled_start, 1.4 * unsettled_steady);
  EXPECT_NEAR(elsewhere_start / elsewhere_steady, 1.0, 0.15);
  // Once the ground has moved on, how the sensor started makes little difference to the rate.
  EXPECT_NEAR(settled_steady / first_steady, 1.0, 0.1);
  EXPECT_NEAR(unsettled_steady / first_steady, 1.0, 0.1);
  EXPECT_NEAR(elsewhere_steady / first_steady, 1.0, 0.1);
  FlightSimulatorConfig bad = small(Scenario::cruise, 0.2);
  bad.settle_px = -1;
  EXPECT_THROW(FlightSimulator{bad}, ConfigError);
}

TEST(FlightSimulator, RendersAnImageEveryKeyframeAndInterpolatesTheOthers) {
  FlightSimulatorConfig every = small(Scenario::cruise, 0.2);
  every.keyframe_px = every.max_step_px;
  FlightSimulator a(every);
  read_all(a);
  EXPECT_EQ(a.summary().renders, a.summary().steps + 1);  // and the first image
  FlightSimulatorConfig fourth = small(Scenario::cruise, 0.2);
  fourth.keyframe_px = 4 * fourth.max_step_px;
  FlightSimulator b(fourth);
  read_all(b);
  EXPECT_NEAR(b.summary().steps, a.summary().steps, 2);  // step lengths are measured per render
  EXPECT_NEAR(static_cast<double>(b.summary().renders), a.summary().steps / 4.0 + 1, 1.0);
  FlightSimulatorConfig bad = small(Scenario::cruise, 0.2);
  bad.keyframe_px = bad.max_step_px / 2;
  EXPECT_THROW(FlightSimulator{bad}, ConfigError);
}

TEST(FlightSimulator, InterpolatedImagesKeepTheEventCountOfAConvergedSimulation) {
  const auto flight = [](double step_px, double keyframe_px) {
    FlightSimulatorConfig c = small(Scenario::mission, 0.6);
    c.resolution = {160, 120};
    c.max_step_px = step_px;
    c.keyframe_px = keyframe_px;
    return events_of(c);
  };
  // The reference renders every 0.125 px of image motion; halving that again changes little.
  const auto converged = static_cast<double>(flight(0.125, 0.125).size());
  const auto cubic = static_cast<double>(flight(0.25, 1.0).size());
  const auto linear = static_cast<double>(flight(1.0, 1.0).size());  // the same renders
  EXPECT_LT(std::abs(cubic - converged), std::abs(linear - converged));
  EXPECT_NEAR(cubic, converged, 0.06 * converged);
}

/// Mean |a - b| and mean a - b over the image.
std::pair<double, double> mean_errors(const cv::Mat& a, const cv::Mat& b) {
  const cv::Mat d = a - b;
  return {cv::mean(cv::abs(d))[0], cv::mean(d)[0]};
}

TEST(KeyframeWarp, TheImageBetweenTwoRendersIsTheRenderOfThePoseBetween) {
  const Scene160 scene;
  const SceneRenderer& renderer = scene.renderer;
  KeyframeWarp warp(scene.camera, renderer);
  // Level flight, the descent and the turn, renders 60 ms (a few pixels of image motion) apart.
  for (const auto& [scenario, t0] :
       {std::pair{Scenario::cruise, 3.0}, {Scenario::mission, 40.0}, {Scenario::turn, 3.0}}) {
    const Trajectory trajectory({scenario});
    // 60 ms, and 250 ms (10-20 px, far beyond what a simulation asks), where the reprojection
    // bends more over a block but is still interpolated nearly everywhere.
    for (const double dt : {0.06, 0.25}) {
      const Pose a = pose_at(trajectory, t0), b = pose_at(trajectory, t0 + dt);
      cv::Mat La, Lb;
      renderer.render(a.R_world_cam, a.position, La);
      renderer.render(b.R_world_cam, b.position, Lb);
      for (const double s : {0.25, 0.5, 0.75}) {
        const Pose m = pose_at(trajectory, t0 + s * dt);
        cv::Mat exact, warped;
        renderer.render(m.R_world_cam, m.position, exact);
        const std::int64_t rendered_before = warp.rendered_pixels();
        warp.warp({La, a.R_world_cam, a.position}, {Lb, b.R_world_cam, b.position}, s, m.R_world_cam, m.position,
                  warped);
        const double rendered =
            static_cast<double>(warp.rendered_pixels() - rendered_before) / static_cast<double>(exact.total());
        // Rendered: the far ground and sky of the turn's bank (1.3 %), hardly anything else.
        EXPECT_LT(rendered, 0.02) << to_string(scenario) << " " << dt << " " << s;
        const auto [error, bias] = mean_errors(warped, exact);
        const auto [moved, unused] = mean_errors(s < 0.5 ? La : Lb, exact);  // the nearer render, as it is
        // What is left is the blur of reading between pixels (Catmull-Rom): a third of how much
        // the nearer render differs, and less halfway, where the two renders' blurs average.
        EXPECT_LT(error, (s == 0.5 ? 0.25 : 0.4) * moved) << to_string(scenario) << " " << s;
        // No blur or shift that brightens or darkens: the bias is a small part of the error.
        EXPECT_LT(std::abs(bias), 0.1 * error) << to_string(scenario) << " " << s;
      }
    }
  }
}

TEST(FlightSimulator, WarpedImagesMakeAsManyEventsAtEveryStepBetweenRenders) {
  // A render is sharper than a reprojection: were it shown, its step would stand out.
  FlightSimulatorConfig c = small(Scenario::mission, 1.5);
  c.start_s = 10;
  c.resolution = {160, 120};
  c.interpolation = Interpolation::warp;
  c.keyframe_px = 8 * c.max_step_px;
  FlightSimulator simulator(c);
  EventBuffer batch;
  std::array<double, 8> events{};
  for (int step = 0; simulator.read(batch); ++step) events[static_cast<std::size_t>(step % 8)] += batch.size();
  const double mean = std::accumulate(events.begin(), events.end(), 0.0) / 8;
  // What remains: the nearer render's read is sharpest next to it (0.85-1.24 of the mean,
  // the most on the last step before a render); a step that showed the render made 1.57.
  for (std::size_t k = 0; k < 8; ++k) EXPECT_NEAR(events[k], mean, 0.3 * mean) << "step " << k << " of 8";
}

/// t_b - t_a over events of `a` and `b` at the same pixel and polarity within `window_us` of
/// each other (each of `a`'s with its nearest in `b`), us.
struct Lag {
  double median_us = 0, mean_us = 0;
  std::size_t matched = 0;
};
Lag lag_between(const EventBuffer& a, const EventBuffer& b, std::int64_t window_us) {
  std::unordered_map<std::uint64_t, std::vector<std::int64_t>> times;
  const auto key = [](const Event& e) { return (std::uint64_t{e.y} << 17) | (std::uint64_t{e.x} << 1) | e.polarity; };
  for (const Event& e : b) times[key(e)].push_back(e.t);  // in time order, as b is
  std::vector<double> lags;
  for (const Event& e : a) {
    const auto found = times.find(key(e));
    if (found == times.end()) continue;
    const std::vector<std::int64_t>& t = found->second;
    const auto after = std::lower_bound(t.begin(), t.end(), e.t);
    std::int64_t best = window_us + 1;
    if (after != t.end()) best = *after - e.t;
    if (after != t.begin() && e.t - *(after - 1) < std::abs(best)) best = *(after - 1) - e.t;
    if (std::abs(best) <= window_us) lags.push_back(static_cast<double>(best));
  }
  if (lags.empty()) return {};
  const double mean = std::accumulate(lags.begin(), lags.end(), 0.0) / static_cast<double>(lags.size());
  std::nth_element(lags.begin(), lags.begin() + static_cast<std::ptrdiff_t>(lags.size() / 2), lags.end());
  return {lags[lags.size() / 2], mean, lags.size()};
}

/// 1 s of the mission from 10 s in, at 160x120 (image steps of about 4.7 ms), continuous timestamps.
FlightSimulatorConfig mission_at_160() {
  FlightSimulatorConfig c = small(Scenario::mission, 1.0);
  c.start_s = 10;
  c.resolution = {160, 120};
  c.efps = 0;
  return c;
}

TEST(FlightSimulator, WarpedEventsAreNeitherEarlyNorLate) {
  // The warp reprojects to the pose of each image's own time: its events come when rendering
  // every image makes them.
  const FlightSimulatorConfig rendered = mission_at_160();
  FlightSimulatorConfig warped = rendered;
  warped.interpolation = Interpolation::warp;
  warped.keyframe_px = 8 * warped.max_step_px;
  FlightSimulator probe(rendered);
  const EventBuffer a = read_all(probe), b = events_of(warped);
  const double step_us = 1e6 / static_cast<double>(probe.summary().steps);
  const auto [lag_us, mean_us, matched] = lag_between(a, b, static_cast<std::int64_t>(4 * step_us));
  EXPECT_GT(matched, a.size() / 2);
  // +0.06 step. The pose of half an image step later (a quarter pixel of motion) gives -0.41.
  EXPECT_LT(std::abs(lag_us), 0.15 * step_us) << "median lag " << lag_us << " us, a step " << step_us << " us";
}

TEST(FlightSimulator, BandsRenderTheSlowRowsLessOftenAndKeepTheEvents) {
  // 45 degrees down, the far ground in the upper rows moves a few times slower than the near
  // ground below; turns move every row alike.
  const FlightSimulatorConfig every = mission_at_160();
  FlightSimulatorConfig bands = every;
  bands.band_stride = 16;
  FlightSimulator a(every), b(bands);
  const EventBuffer ea = read_all(a), eb = read_all(b);
  // The same image times; under three quarters of the rows rendered.
  EXPECT_EQ(a.summary().steps, b.summary().steps);
  EXPECT_GT(b.summary().band_rendered_fraction, 0.2);
  EXPECT_LT(b.summary().band_rendered_fraction, 0.75);
  EXPECT_EQ(a.summary().band_rendered_fraction, 0);
  // The events: as many, at the same pixels, at the same times.
  EXPECT_NEAR(static_cast<double>(eb.size()), static_cast<double>(ea.size()), 0.03 * static_cast<double>(ea.size()));
  cv::Mat count_a = cv::Mat::zeros(every.resolution, CV_32F), count_b = count_a.clone();
  for (const Event& e : ea) count_a.at<float>(e.y, e.x) += 1;
  for (const Event& e : eb) count_b.at<float>(e.y, e.x) += 1;
  cv::Mat mean_a, sd_a, mean_b, sd_b;
  cv::meanStdDev(count_a, mean_a, sd_a);
  cv::meanStdDev(count_b, mean_b, sd_b);
  const double covariance = cv::mean((count_a - mean_a.at<double>(0)).mul(count_b - mean_b.at<double>(0)))[0];
  EXPECT_GT(covariance / (sd_a.at<double>(0) * sd_b.at<double>(0)), 0.95) << "per-pixel event counts";
  const double step_us = 1e6 / static_cast<double>(a.summary().steps);
  const auto [lag_us, mean_us, matched] = lag_between(ea, eb, static_cast<std::int64_t>(4 * step_us));
  EXPECT_GT(matched, ea.size() * 3 / 4);
  EXPECT_LT(std::abs(lag_us), 0.1 * step_us) << "median lag " << lag_us << " us, a step " << step_us << " us";
  // Where the rows are rendered least, the top third, on the mean: +0.04 steps; blended the
  // wrong way (from the later render back to the earlier), -0.28.
  const auto top = [](const EventBuffer& events) {
    EventBuffer kept;
    std::copy_if(events.begin(), events.end(), std::back_inserter(kept), [](const Event& e) { return e.y < 40; });
    return kept;
  };
  const Lag in_top = lag_between(top(ea), top(eb), static_cast<std::int64_t>(4 * step_us));
  EXPECT_GT(in_top.matched, 1000u);
  EXPECT_LT(std::abs(in_top.mean_us), 0.1 * step_us) << "mean lag " << in_top.mean_us << " us in the top rows";
}

TEST(FlightSimulator, BandsShowTheRenderAtTheImageTimesOfAnEpochsEnd) {
  // Every band is rendered at its epoch's last image: there the event camera sees the render of
  // that time, whole; and the images come at the times rendering every row gives them.
  const FlightSimulatorConfig every = mission_at_160();
  FlightSimulatorConfig bands = every;
  bands.band_stride = 8;
  FlightSimulator a(every), b(bands);
  GroundTexture::Config texture_config;
  texture_config.seed = bands.seed;
  const GroundTexture texture(texture_config);
  const SceneRenderer renderer(b.camera(), texture);
  EventBuffer batch;
  int compared = 0;
  for (int image = 1; b.read(batch); ++image) {
    ASSERT_TRUE(a.read(batch));
    ASSERT_EQ(a.summary().simulated_s, b.summary().simulated_s) << "image " << image;
    if (image % 8 != 0) continue;
    const Pose m = pose_at(b.trajectory(), b.summary().simulated_s);
    cv::Mat expected;
    renderer.render(m.R_world_cam, m.position, expected);
    EXPECT_LT(cv::norm(b.last_image(), expected, cv::NORM_INF), 1e-6) << "image " << image;
    ++compared;
  }
  EXPECT_FALSE(a.read(batch));
  EXPECT_GT(compared, 20);
}

TEST(FlightSimulator, BandsAreDeterministicAndOnlyForRenderedImages) {
  FlightSimulatorConfig c = small(Scenario::turn, 0.3);
  c.band_stride = 8;
  const EventBuffer a = events_of(c);
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const EventBuffer b = events_of(c);
  cv::setNumThreads(threads);
  EXPECT_EQ(a, b);
  EXPECT_FALSE(a.empty());
  FlightSimulatorConfig keyframes = c;
  keyframes.keyframe_px = 2 * c.max_step_px;
  EXPECT_THROW(FlightSimulator{keyframes}, ConfigError);
  FlightSimulatorConfig warp = c;
  warp.interpolation = Interpolation::warp;
  EXPECT_THROW(FlightSimulator{warp}, ConfigError);
  c.band_stride = 0;
  EXPECT_THROW(FlightSimulator{c}, ConfigError);
  c.band_stride = 65;
  EXPECT_THROW(FlightSimulator{c}, ConfigError);
}

TEST(KeyframeWarp, AtARendersOwnPoseItGivesThatRender) {
  const Scene160 scene;
  KeyframeWarp warp(scene.camera, scene.renderer);
  const Trajectory trajectory({Scenario::mission});
  const Pose a = pose_at(trajectory, 5), b = pose_at(trajectory, 5.05);
  cv::Mat La, Lb, warped;
  scene.renderer.render(a.R_world_cam, a.position, La);
  scene.renderer.render(b.R_world_cam, b.position, Lb);
  warp.warp({La, a.R_world_cam, a.position}, {Lb, b.R_world_cam, b.position}, 0, a.R_world_cam, a.position, warped);
  EXPECT_LT(cv::norm(warped, La, cv::NORM_INF), 1e-3);
  warp.warp({La, a.R_world_cam, a.position}, {Lb, b.R_world_cam, b.position}, 1, b.R_world_cam, b.position, warped);
  EXPECT_LT(cv::norm(warped, Lb, cv::NORM_INF), 1e-3);
  EXPECT_EQ(warp.rendered_pixels(), 0);
  EXPECT_EQ(warp.pixels(), 2 * 160 * 120);
}

TEST(KeyframeWarp, RendersTheSkyAndWhatNeitherRenderSaw) {
  FlightSimulatorConfig config = small(Scenario::cruise, 0);
  config.tilt_deg = 0;  // looking ahead: the upper half is sky
  const CameraModel camera = simulated_camera(config);
  const GroundTexture texture(GroundTexture::Config{});
  const SceneRenderer renderer(camera, texture);
  KeyframeWarp warp(camera, renderer);
  const Trajectory trajectory({Scenario::cruise});
  const Pose m = pose_at(trajectory, 1, 0);
  cv::Mat L, warped;
  renderer.render(m.R_world_cam, m.position, L);
  // Two renders from far away (300 m to the side), which see none of this view's ground.
  const Eigen::Vector3d away = m.position + Eigen::Vector3d(0, 300, 0);
  warp.warp({L, m.R_world_cam, away}, {L, m.R_world_cam, away}, 0.5, m.R_world_cam, m.position, warped);
  EXPECT_EQ(cv::norm(warped, L, cv::NORM_INF), 0) << "every pixel rendered as render() does";
  EXPECT_EQ(warp.rendered_pixels(), warp.pixels());
}

TEST(FlightSimulator, WarpedImagesRenderAFraction) {
  FlightSimulatorConfig every = small(Scenario::mission, 0.4);
  every.resolution = {160, 120};
  FlightSimulatorConfig warped = every;
  warped.interpolation = Interpolation::warp;
  warped.keyframe_px = 8 * warped.max_step_px;
  FlightSimulator a(every), b(warped);
  const auto exact = static_cast<double>(read_all(a).size()), reprojected = static_cast<double>(read_all(b).size());
  EXPECT_NEAR(static_cast<double>(b.summary().renders), a.summary().steps / 8.0 + 1, 2.0);
  EXPECT_LT(b.summary().warp_rendered_fraction, 0.01);
  // The reads between pixels blur a little: fewer events, by about a sixth at 320x240.
  EXPECT_GT(reprojected, 0.75 * exact);
  EXPECT_LT(reprojected, 1.02 * exact);
  // Deterministic whatever the threads.
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const EventBuffer one = events_of(warped);
  cv::setNumThreads(threads);
  EXPECT_EQ(one, events_of(warped));
  warped.buildings = 2;
  EXPECT_THROW(FlightSimulator{warped}, ConfigError);
  EXPECT_EQ(parse_interpolation("warp"), Interpolation::warp);
  EXPECT_EQ(to_string(Interpolation::hermite), "hermite");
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
