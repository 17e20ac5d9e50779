#include "evalt/io/logs/clock_alignment.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "evalt/core/error.hpp"
#include "support/gyro_logs.hpp"

namespace evalt {
namespace {

using test::gyro_log;

TEST(ClockAlignment, FindsTheOffsetOfTwoGyrosToASmallFractionOfAMillisecond) {
  const Eigen::Matrix3d tilted = Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 0.3, 0).normalized()).toRotationMatrix();
  const auto camera = gyro_log(60, 1'000, 1'621'712'000'000'000, 0, tilted, 1);                    // 1 kHz, UTC
  const auto autopilot = gyro_log(70, 4'000, 598'000'000, 20e-6, Eigen::Matrix3d::Identity(), 2);  // 250 Hz, boot
  // The autopilot's clock plus this is the camera's, at the start; 20 ppm drift adds 0.6 ms by
  // the middle of the minute correlated.
  const std::int64_t true_offset = 1'621'712'000'000'000 - 598'000'000;
  const ClockAlignment a = align_gyro_clocks(camera, autopilot, true_offset + 150'000);  // GPS: 150 ms off
  EXPECT_FALSE(a.ambiguous);
  EXPECT_GT(a.peak, 0.6);  // the sensors' own noise does not correlate
  EXPECT_GT(a.quality, 1.2);
  EXPECT_NEAR(static_cast<double>(a.offset_us - true_offset), -20e-6 * 30e6, 500);
}

TEST(ClockAlignment, FindsTheDriftOfALongFlightAndMapsEveryTimeToWithinAFractionOfAMillisecond) {
  // Five minutes with the autopilot's clock 50 ppm fast: one offset would be 7.5 ms off at the
  // ends. A stretch of the camera's gyro repeats what came 5 ms later (a window that correlates
  // at the wrong offset): the fit must leave it out.
  auto camera = gyro_log(300, 1'000, 1'621'712'000'000'000, 0, Eigen::Matrix3d::Identity(), 4);
  const auto autopilot = gyro_log(310, 4'000, 598'000'000, 50e-6, Eigen::Matrix3d::Identity(), 5);
  for (std::size_t i = 150'000; i < 170'000; ++i)
    camera[i] = {camera[i].t, camera[i + 5].gx, camera[i + 5].gy, camera[i + 5].gz, 0, 0, 0};
  const std::int64_t start_offset = 1'621'712'000'000'000 - 598'000'000;
  const ClockAlignment a = align_gyro_clocks(camera, autopilot, start_offset - 300'000);
  ASSERT_FALSE(a.ambiguous);
  ASSERT_GE(a.drift_windows, 12);
  EXPECT_LE(a.drift_windows, 14);  // 15 windows less the repeated one
  EXPECT_NEAR(a.drift_ppm, -50, 1);
  EXPECT_LT(a.residual_us, 400);
  const ClockMap map = a.map();
  double worst = 0;
  for (double s = 0; s <= 300; s += 10) {
    const auto t_camera = static_cast<std::int64_t>(s * 1e6);
    const auto t_autopilot = 598'000'000 + std::llround(static_cast<double>(t_camera) * (1 + 50e-6));
    worst = std::max(worst, std::abs(static_cast<double>(map(t_autopilot) - (1'621'712'000'000'000 + t_camera))));
  }
  EXPECT_LT(worst, 300);
}

/// The largest error of `map` against the true map of a clock `drift` fast that read
/// `autopilot_start` when the camera's read `camera_start`, over `seconds`.
double worst_map_error_us(const ClockMap& map, double seconds, std::int64_t camera_start, std::int64_t autopilot_start,
                          double drift) {
  double worst = 0;
  for (double s = 0; s <= seconds; s += 5) {
    const auto t_camera = static_cast<std::int64_t>(s * 1e6);
    const auto t_autopilot = autopilot_start + std::llround(static_cast<double>(t_camera) * (1 + drift));
    worst = std::max(worst, std::abs(static_cast<double>(map(t_autopilot) - (camera_start + t_camera))));
  }
  return worst;
}

TEST(ClockAlignment, AFooledWindowAmongFewNeverGivesAWrongDrift) {
  // One 20 s stretch of the camera's gyro repeats what came 8 ms later; the autopilot runs
  // 20 ppm fast. The drift is either right or not estimated, never pulled by that window.
  for (const double seconds : {100.0, 140.0, 180.0}) {
    auto camera = gyro_log(seconds, 1'000, 0, 0, Eigen::Matrix3d::Identity(), 8);
    const auto autopilot = gyro_log(seconds + 10, 4'000, 5'000'000, 20e-6, Eigen::Matrix3d::Identity(), 9);
    for (std::size_t i = 40'000; i < 60'000; ++i) {
      camera[i] = {camera[i].t, camera[i + 8].gx, camera[i + 8].gy, camera[i + 8].gz, 0, 0, 0};
    }
    const ClockAlignment a = align_gyro_clocks(camera, autopilot, -5'000'000);
    ASSERT_FALSE(a.ambiguous) << seconds;
    if (a.drift_windows > 0) {
      EXPECT_NEAR(a.drift_ppm, -20, 2) << seconds;
      EXPECT_LT(worst_map_error_us(a.map(), seconds, 0, 5'000'000, 20e-6), 300) << seconds;
    } else {
      EXPECT_FALSE(a.drift_note.empty());
    }
  }
}

TEST(ClockAlignment, TheDriftIsFollowedAcrossAStretchWithoutMotion) {
  // 400 s, the autopilot 150 ppm fast (60 ms by the end), and 100 s in the middle in which
  // the camera's gyro sees only noise: the windows after it are searched where the drift
  // has taken the offset.
  auto camera = gyro_log(400, 1'000, 0, 0, Eigen::Matrix3d::Identity(), 10);
  const auto autopilot = gyro_log(410, 4'000, 5'000'000, 150e-6, Eigen::Matrix3d::Identity(), 11);
  std::mt19937 rng(12);
  std::normal_distribution<double> noise(0, 0.01);
  for (std::size_t i = 150'000; i < 250'000; ++i)
    camera[i] = {camera[i].t, noise(rng), noise(rng), noise(rng), 0, 0, 0};
  const ClockAlignment a = align_gyro_clocks(camera, autopilot, -5'000'000);
  ASSERT_FALSE(a.ambiguous);
  ASSERT_GT(a.drift_windows, 0) << a.drift_note;
  EXPECT_NEAR(a.drift_ppm, -150, 1);
  EXPECT_LT(worst_map_error_us(a.map(), 400, 0, 5'000'000, 150e-6), 300);
}

TEST(ClockAlignment, WhetherTheDriftIsEstimatedDoesNotDependOnItsSign) {
  for (const double seconds : {65.0, 70.0, 80.0}) {
    const auto camera = gyro_log(seconds, 1'000, 0, 0, Eigen::Matrix3d::Identity(), 13);
    const auto fast = gyro_log(seconds + 5, 4'000, 5'000'000, 50e-6, Eigen::Matrix3d::Identity(), 14);
    const auto slow = gyro_log(seconds + 5, 4'000, 5'000'000, -50e-6, Eigen::Matrix3d::Identity(), 14);
    const ClockAlignment a = align_gyro_clocks(camera, fast, -5'000'000);
    const ClockAlignment b = align_gyro_clocks(camera, slow, -5'000'000);
    EXPECT_GT(a.drift_windows, 0) << seconds << ": " << a.drift_note;
    EXPECT_EQ(a.drift_windows, b.drift_windows) << seconds;
    if (a.drift_windows > 0) {
      EXPECT_NEAR(a.drift_ppm, -50, 3) << seconds;
      EXPECT_NEAR(b.drift_ppm, 50, 3) << seconds;
    }
  }
}

TEST(ClockAlignment, AShortFlightGetsOneOffset) {
  const auto camera = gyro_log(50, 1'000, 0, 0, Eigen::Matrix3d::Identity(), 6);
  const auto autopilot = gyro_log(50, 4'000, 7'000, 0, Eigen::Matrix3d::Identity(), 7);
  const ClockAlignment a = align_gyro_clocks(camera, autopilot, 0);
  ASSERT_FALSE(a.ambiguous);
  EXPECT_EQ(a.drift_windows, 0);
  EXPECT_EQ(a.drift_ppm, 0);
  EXPECT_EQ(a.drift_note, "the flight is too short");
  EXPECT_NEAR(static_cast<double>(a.offset_us), -7'000, 300);
}

TEST(ClockAlignment, AStillAirframeIsAmbiguous) {
  std::vector<ImuSample> still_a, still_b;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.01);
  for (std::int64_t t = 0; t < 30'000'000; t += 1'000)
    still_a.push_back({t, noise(rng), noise(rng), noise(rng), 0, 0, 0});
  for (std::int64_t t = 0; t < 30'000'000; t += 4'000)
    still_b.push_back({t, noise(rng), noise(rng), noise(rng), 0, 0, 0});
  EXPECT_TRUE(align_gyro_clocks(still_a, still_b, 0).ambiguous);
  // A periodic motion has a peak every period: ambiguous too.
  std::vector<ImuSample> swing_a, swing_b;
  for (std::int64_t t = 0; t < 30'000'000; t += 1'000) {
    const double w = std::sin(2 * M_PI * static_cast<double>(t) * 1e-6 / 0.4);
    swing_a.push_back({t, w, 0, 0, 0, 0, 0});
    swing_b.push_back({t + 10'000, 0, w, 0, 0, 0, 0});
  }
  EXPECT_TRUE(align_gyro_clocks(swing_a, swing_b, 0).ambiguous);
  EXPECT_THROW(align_gyro_clocks(swing_a, {}, 0), ConfigError);
  EXPECT_THROW(align_gyro_clocks(swing_a, swing_b, 40'000'000), ConfigError);  // no overlap
}

}  // namespace
}  // namespace evalt
