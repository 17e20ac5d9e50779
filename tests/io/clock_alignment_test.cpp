#include "evalt/io/clock_alignment.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

/// Turbulence and control: 24 incommensurate tones per axis between 2 and 25 Hz. Without such
/// content the correlation peak is a few hundred ms wide and noise moves it by a millisecond.
struct Turbulence {
  std::array<double, 72> hz{}, phase{};
  Turbulence() {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> f(2, 25), p(0, 2 * M_PI);
    for (std::size_t i = 0; i < hz.size(); ++i) hz[i] = f(rng), phase[i] = p(rng);
  }
  double axis(int a, double t) const {
    double sum = 0;
    for (std::size_t i = 24 * static_cast<std::size_t>(a); i < 24 * static_cast<std::size_t>(a + 1); ++i) {
      sum += 0.04 * std::sin(2 * M_PI * hz[i] * t + phase[i]);
    }
    return sum;
  }
};

/// A manoeuvring airframe's angular rate: slow irregular swings plus turbulence, rad/s.
Eigen::Vector3d rate(double t) {
  static const Turbulence turbulence;
  return {0.6 * std::sin(1.3 * t) + 0.3 * std::sin(4.1 * t + 1) + 0.2 * std::sin(0.37 * t * t) + turbulence.axis(0, t),
          0.4 * std::sin(2.2 * t + 0.5) + 0.25 * std::cos(5.3 * t) + turbulence.axis(1, t),
          0.5 * std::sin(0.7 * t + 2) + 0.15 * std::sin(9.7 * t) + turbulence.axis(2, t)};
}

/// The rate sampled every `period_us` on a clock that reads `offset_us` + (1 + drift) t, in its
/// own mounting (a rotation: the magnitude is what is compared), with noise.
std::vector<ImuSample> gyro_log(double seconds, std::int64_t period_us, std::int64_t offset_us, double drift,
                                const Eigen::Matrix3d& mounting, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 0.01);
  std::vector<ImuSample> out;
  for (std::int64_t t = 0; t < static_cast<std::int64_t>(seconds * 1e6); t += period_us) {
    const Eigen::Vector3d w = mounting * rate(static_cast<double>(t) * 1e-6);
    const auto clock = offset_us + static_cast<std::int64_t>(std::llround(static_cast<double>(t) * (1 + drift)));
    out.push_back({clock, w.x() + noise(rng), w.y() + noise(rng), w.z() + noise(rng), 0, 0, 0});
  }
  return out;
}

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

TEST(ClockAlignment, AShortFlightGetsOneOffset) {
  const auto camera = gyro_log(50, 1'000, 0, 0, Eigen::Matrix3d::Identity(), 6);
  const auto autopilot = gyro_log(50, 4'000, 7'000, 0, Eigen::Matrix3d::Identity(), 7);
  const ClockAlignment a = align_gyro_clocks(camera, autopilot, 0);
  ASSERT_FALSE(a.ambiguous);
  EXPECT_EQ(a.drift_windows, 0);
  EXPECT_EQ(a.drift_ppm, 0);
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
