#include "evalt/altitude/altitude_filter.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

TEST(AltitudeFilter, StartsFromTheFirstValidEstimateNotFromZero) {
  AltitudeFilter f;
  EXPECT_FALSE(f.update(0, std::nullopt).altitude_m.has_value());
  const auto first = f.update(20'000, 18.0);
  ASSERT_TRUE(first.altitude_m);
  EXPECT_EQ(*first.altitude_m, 18.0);
}

TEST(AltitudeFilter, LowPassStepIsKTimesDt) {
  AltitudeFilter f;  // K = 2.5 1/s
  f.update(0, 10.0);
  const auto next = f.update(20'000, 20.0);  // dt = 0.02 s: 10 + 2.5 * 0.02 * 10 = 10.5
  EXPECT_DOUBLE_EQ(*next.altitude_m, 10.5);
  EXPECT_FALSE(next.held);
}

TEST(AltitudeFilter, HoldsAndSaysSoWithoutAnEstimate) {
  AltitudeFilter f;
  f.update(0, 10.0);
  f.update(20'000, 20.0);
  const auto held = f.update(40'000, std::nullopt);
  EXPECT_TRUE(held.held);
  EXPECT_DOUBLE_EQ(*held.altitude_m, 10.5);
  // dt runs from the last measurement: the held slice does not count, 0.04 s.
  EXPECT_DOUBLE_EQ(*f.update(60'000, 20.0).altitude_m, 10.5 + 2.5 * 0.04 * 9.5);
}

TEST(AltitudeFilter, ALongGapCannotOvershoot) {
  AltitudeFilter f;
  f.update(0, 10.0);
  EXPECT_DOUBLE_EQ(*f.update(5'000'000, 20.0).altitude_m, 20.0);
}

/// Lag at the end of a 20 s descent at `rate` m/s from 20 m, measured without noise.
double ramp_lag(AltitudeFilterMode mode, double rate) {
  AltitudeFilter f({.mode = mode});
  double truth = 20, out = 0;
  for (std::int64_t t = 0; t <= 20'000'000; t += 20'000) {
    truth = 20 - rate * static_cast<double>(t) * 1e-6;
    out = *f.update(t, truth).altitude_m;
  }
  return out - truth;
}

TEST(AltitudeFilter, KalmanFollowsADescentThatTheLowPassLags) {
  const double lp = ramp_lag(AltitudeFilterMode::low_pass, 0.75);
  const double kf = ramp_lag(AltitudeFilterMode::kalman, 0.75);
  std::printf("lag on a 0.75 m/s descent: low-pass %.3f m, kalman %.3f m\n", lp, kf);
  // The discrete first-order lag: v dt (1 - K dt) / (K dt), i.e. v / K less one step.
  EXPECT_NEAR(lp, 0.75 * 0.02 * (1 - 2.5 * 0.02) / (2.5 * 0.02), 1e-3);
  EXPECT_LT(std::abs(kf), 0.03);
}

TEST(AltitudeFilter, KalmanEstimatesTheVerticalRate) {
  AltitudeFilter f({.mode = AltitudeFilterMode::kalman});
  FilteredAltitude out;
  for (std::int64_t t = 0; t <= 10'000'000; t += 20'000) out = f.update(t, 30 - 1.5 * static_cast<double>(t) * 1e-6);
  EXPECT_NEAR(out.vertical_rate_mps, -1.5, 0.05);
}

TEST(AltitudeFilter, NamesParseAndConfigIsChecked) {
  EXPECT_EQ(parse_altitude_filter_mode("kalman"), AltitudeFilterMode::kalman);
  EXPECT_THROW(parse_altitude_filter_mode("ekf"), ConfigError);
  EXPECT_THROW(AltitudeFilter({.gain_per_s = 0}), ConfigError);
}

}  // namespace
}  // namespace evalt
