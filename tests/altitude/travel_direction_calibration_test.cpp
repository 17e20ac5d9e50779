#include "evalt/altitude/travel_direction_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

constexpr double deg = std::numbers::pi / 180;

/// The body-frame direction of travel at angle of attack `a` and sideslip `b`, degrees.
Eigen::Vector3d direction(double a, double b) {
  return {std::cos(a * deg) * std::cos(b * deg), std::sin(b * deg), std::sin(a * deg) * std::cos(b * deg)};
}

TEST(TravelDirectionCalibration, AnglesOfADirectionAreItsAngleOfAttackAndSideslip) {
  const Eigen::Vector2d a = TravelDirectionCalibration::angles_deg(direction(3.5, -1.25));
  EXPECT_NEAR(a(0), 3.5, 1e-12);
  EXPECT_NEAR(a(1), -1.25, 1e-12);
  // Before it learns anything it is the nose turned by the configured angle of attack.
  const TravelDirectionCalibration c({.angle_of_attack_deg = 4});
  EXPECT_FALSE(c.learnt());
  EXPECT_LT((c.direction_body() - direction(4, 0)).norm(), 1e-12);
  EXPECT_NEAR(c.sigma_deg(), 10, 1e-12);  // the sideslip's, a crab in wind included
}

TEST(TravelDirectionCalibration, ConvergesWithinSecondsAndItsSigmaCoversTheError) {
  // Slices of 20 ms whose directions scatter 2.2 degrees per axis (a slice's real scatter over
  // a photograph), the airframe at 3 degrees and 1 degree of sideslip, the config told 0.
  int covered = 0, close = 0;
  for (unsigned seed = 1; seed <= 100; ++seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0, 2.2);
    TravelDirectionCalibration c;
    for (int i = 0; i < 250; ++i) {  // 5 s
      c.update(i * 20'000, direction(3 + noise(rng), 1 + noise(rng)), 2.2);
    }
    const TravelDirectionEstimate e = c.estimate();
    close += std::abs(e.angle_of_attack_deg - 3) <= 0.5 && std::abs(e.sideslip_deg - 1) <= 0.5 ? 1 : 0;
    EXPECT_LT(e.angle_of_attack_sigma_deg, 0.35);  // the drift keeps it from shrinking further
    covered += std::abs(e.angle_of_attack_deg - 3) <= 2 * e.angle_of_attack_sigma_deg ? 1 : 0;
  }
  EXPECT_GE(covered, 90);  // 2 sigma: 95 % expected
  EXPECT_GE(close, 90);    // both angles within 0.5 degrees
}

TEST(TravelDirectionCalibration, FollowsASideslipThatChangesInABank) {
  TravelDirectionCalibration c;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 2.2);
  std::int64_t t = 0;
  for (int i = 0; i < 250; ++i, t += 20'000) c.update(t, direction(2 + noise(rng), noise(rng)), 2.2);
  // A skidding bank: 1.3 degrees of sideslip from now on; after 3 s the calibration has it.
  for (int i = 0; i < 150; ++i, t += 20'000) c.update(t, direction(1.5 + noise(rng), 1.3 + noise(rng)), 2.2);
  EXPECT_NEAR(c.estimate().sideslip_deg, 1.3, 0.4);
  EXPECT_NEAR(c.estimate().angle_of_attack_deg, 1.5, 0.4);
}

TEST(TravelDirectionCalibration, ADirectionFarOffIsNotLearntAndManyInARowWidenIt) {
  TravelDirectionCalibration c({.max_rejections = 5});
  std::int64_t t = 0;
  for (int i = 0; i < 100; ++i, t += 20'000) EXPECT_TRUE(c.update(t, direction(2, 0), 1));
  const TravelDirectionEstimate before = c.estimate();
  EXPECT_FALSE(c.update(t, direction(20, 0), 1));  // a moving scene, a bad flow
  EXPECT_EQ(c.estimate().angle_of_attack_deg, before.angle_of_attack_deg);
  EXPECT_FALSE(c.update(t, -direction(2, 0), 1));  // backwards
  EXPECT_FALSE(c.update(t, direction(2, 0), std::nan("")));
  // Neither of those two counts as a rejection: they say nothing.
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(c.update(t += 20'000, direction(20, 0), 1));
  // The fifth rejection in a row: back to the start's sigmas around what it had learnt.
  EXPECT_NEAR(c.estimate().angle_of_attack_sigma_deg, 3, 0.01);
  EXPECT_EQ(c.estimate().angle_of_attack_deg, before.angle_of_attack_deg);
  EXPECT_TRUE(c.learnt());
  EXPECT_TRUE(c.update(t += 20'000, direction(8, 0), 1));  // now within its gate
}

TEST(TravelDirectionCalibration, NoSingleBadSliceSetsItsStart) {
  // The first slice says -9 degrees (within the start's 3 sigma of 3 degrees, with its own 2):
  // the start is the median of ten, and the estimate only then leaves the nose.
  TravelDirectionCalibration c;
  EXPECT_TRUE(c.update(0, direction(-9, 4), 2));
  std::int64_t t = 0;
  for (int i = 0; i < 8; ++i) {
    EXPECT_TRUE(c.update(t += 20'000, direction(3 + 0.1 * i, 0.5), 2));
    EXPECT_FALSE(c.learnt());
  }
  EXPECT_TRUE(c.update(t += 20'000, direction(3, 0.5), 2));
  ASSERT_TRUE(c.learnt());
  EXPECT_NEAR(c.estimate().angle_of_attack_deg, 3.3, 1e-9);
  EXPECT_NEAR(c.estimate().sideslip_deg, 0.5, 1e-9);
  EXPECT_EQ(c.estimate().slices, 10);
  // A median of ten measurements of 2 degrees: sqrt(pi / 2 * 4 / 10).
  EXPECT_NEAR(c.estimate().angle_of_attack_sigma_deg, std::sqrt(1.5708 * 0.4), 1e-6);
  // A direction beyond the start's sigmas is not even a candidate.
  TravelDirectionCalibration fresh;
  EXPECT_FALSE(fresh.update(0, direction(-20, 0), 1));
}

TEST(TravelDirectionCalibration, BadConfigsAreRejected) {
  EXPECT_THROW(TravelDirectionCalibration({.start_slices = 0}), ConfigError);
  EXPECT_THROW(TravelDirectionCalibration({.angle_of_attack_deg = 45}), ConfigError);
  EXPECT_THROW(TravelDirectionCalibration({.angle_of_attack_sigma_deg = 0}), ConfigError);
  EXPECT_THROW(TravelDirectionCalibration({.sideslip_sigma_deg = -1}), ConfigError);
  EXPECT_THROW(TravelDirectionCalibration({.drift_deg_per_sqrt_s = -0.1}), ConfigError);
  EXPECT_THROW(TravelDirectionCalibration({.gate_sigma = 0}), ConfigError);
  EXPECT_THROW(TravelDirectionCalibration({.max_rejections = 0}), ConfigError);
}

}  // namespace
}  // namespace evalt
