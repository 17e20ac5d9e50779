#include "evalt/io/clock_alignment.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

/// A manoeuvring airframe's angular rate: smooth, irregular, rad/s.
Eigen::Vector3d rate(double t) {
  return {0.6 * std::sin(1.3 * t) + 0.3 * std::sin(4.1 * t + 1) + 0.2 * std::sin(0.37 * t * t),
          0.4 * std::sin(2.2 * t + 0.5) + 0.25 * std::cos(5.3 * t),
          0.5 * std::sin(0.7 * t + 2) + 0.15 * std::sin(9.7 * t)};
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
