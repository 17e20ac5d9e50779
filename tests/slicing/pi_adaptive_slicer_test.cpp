#include "evalt/slicing/pi_adaptive_slicer.hpp"

#include <gtest/gtest.h>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

TEST(PIAdaptiveSlicer, StartsAtTheInitialWindow) {
  PIAdaptiveSlicer pi;
  EXPECT_EQ(pi.window_us(), 20'000);
}

TEST(PIAdaptiveSlicer, TooMuchFlowShrinksTheWindowStepByStepToTheClamp) {
  // mu = 40 px: e = -33, u = 0.5 * -33 + 0.05 * I. First update: I = -33, u = -18.15 < -10.
  PIAdaptiveSlicer pi;
  std::vector<std::int64_t> windows;
  for (int i = 0; i < 15; ++i) windows.push_back(pi.update(40.0));
  EXPECT_EQ(windows[0], 19'000);
  EXPECT_EQ(windows[1], 18'000);
  EXPECT_EQ(windows[9], 10'000);
  EXPECT_EQ(windows[14], 10'000);  // clamped at tau_min
}

TEST(PIAdaptiveSlicer, TooLittleFlowGrowsTheWindowToTheClamp) {
  PIAdaptiveSlicer pi;
  // mu = 0 px: e = 7, u = 3.5 + 0.35 n after n updates without a change: exceeds 10 at n = 19.
  int changes_at = -1;
  for (int n = 1; n <= 40; ++n) {
    if (pi.update(0.0) != 20'000) {
      changes_at = n;
      break;
    }
  }
  EXPECT_EQ(changes_at, 19);
  EXPECT_EQ(pi.window_us(), 21'000);
  for (int n = 0; n < 500; ++n) pi.update(0.0);
  EXPECT_EQ(pi.window_us(), 25'000);
}

TEST(PIAdaptiveSlicer, BelowTheThresholdNothingChangesAndTheIntegralGrows) {
  PIAdaptiveSlicer pi;
  pi.update(9.0);  // e = -2: u = -1 - 0.1
  EXPECT_EQ(pi.window_us(), 20'000);
  EXPECT_DOUBLE_EQ(pi.integral(), -2.0);
  pi.update(9.0);
  EXPECT_DOUBLE_EQ(pi.integral(), -4.0);
  pi.update(7.0);  // at the set point: the integral holds
  EXPECT_DOUBLE_EQ(pi.integral(), -4.0);
  EXPECT_DOUBLE_EQ(pi.last_output(), 0.05 * -4.0);
}

TEST(PIAdaptiveSlicer, TheIntegralResetsWhenTheWindowChanges) {
  PIAdaptiveSlicer pi;
  pi.update(40.0);
  EXPECT_EQ(pi.window_us(), 19'000);
  EXPECT_DOUBLE_EQ(pi.integral(), 0.0);
  // At the clamp the output still triggers and still resets, but the window stays.
  PIAdaptiveSlicer low({.initial_window_us = 10'000});
  low.update(40.0);
  EXPECT_EQ(low.window_us(), 10'000);
  EXPECT_DOUBLE_EQ(low.integral(), 0.0);
}

TEST(PIAdaptiveSlicer, SettlesAtTheSetPointOfASimplePlant) {
  // Flow proportional to the window: 0.6 px per ms. The set point 7 px sits at 11.7 ms;
  // the controller must end within one step of it and stay in range.
  PIAdaptiveSlicer pi;
  for (int i = 0; i < 2000; ++i) pi.update(0.6 * static_cast<double>(pi.window_us()) / 1000.0);
  EXPECT_GE(pi.window_us(), 11'000);
  EXPECT_LE(pi.window_us(), 13'000);
}

TEST(PIAdaptiveSlicer, RejectsBadConfigAndIgnoresNonFiniteInput) {
  EXPECT_THROW(PIAdaptiveSlicer({.setpoint_px = 0}), ConfigError);
  EXPECT_THROW(PIAdaptiveSlicer({.min_window_us = 30'000}), ConfigError);
  EXPECT_THROW(PIAdaptiveSlicer({.initial_window_us = 5'000}), ConfigError);
  PIAdaptiveSlicer pi;
  pi.update(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(pi.window_us(), 20'000);
  EXPECT_DOUBLE_EQ(pi.integral(), 0.0);
}

}  // namespace
}  // namespace evalt
