#include "evalt/slicing/pi_adaptive_slicer.hpp"

#include <gtest/gtest.h>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

/// The thesis' controller and range (Algorithm 1, Table 4.1).
PIAdaptiveSlicerConfig thesis() { return {.control = WindowControl::pi, .max_window_us = 25'000}; }

TEST(PIAdaptiveSlicer, StartsAtTheInitialWindow) {
  PIAdaptiveSlicer pi(thesis());
  EXPECT_EQ(pi.window_us(), 20'000);
}

TEST(PIAdaptiveSlicer, TooMuchFlowShrinksTheWindowStepByStepToTheClamp) {
  // mu = 40 px: e = -33, u = 0.5 * -33 + 0.05 * I. First update: I = -33, u = -18.15 < -10.
  PIAdaptiveSlicer pi(thesis());
  std::vector<std::int64_t> windows;
  for (int i = 0; i < 15; ++i) windows.push_back(pi.update(40.0));
  EXPECT_EQ(windows[0], 19'000);
  EXPECT_EQ(windows[1], 18'000);
  EXPECT_EQ(windows[9], 10'000);
  EXPECT_EQ(windows[14], 10'000);  // clamped at tau_min
}

TEST(PIAdaptiveSlicer, TooLittleFlowGrowsTheWindowToTheClamp) {
  PIAdaptiveSlicer pi(thesis());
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
  PIAdaptiveSlicer pi(thesis());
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
  PIAdaptiveSlicer pi(thesis());
  pi.update(40.0);
  EXPECT_EQ(pi.window_us(), 19'000);
  EXPECT_DOUBLE_EQ(pi.integral(), 0.0);
  // At the clamp the output still triggers and still resets, but the window stays.
  PIAdaptiveSlicer low({.control = WindowControl::pi, .initial_window_us = 10'000});
  low.update(40.0);
  EXPECT_EQ(low.window_us(), 10'000);
  EXPECT_DOUBLE_EQ(low.integral(), 0.0);
}

TEST(PIAdaptiveSlicer, SettlesAtTheSetPointOfASimplePlant) {
  // Flow proportional to the window: 0.6 px per ms. The set point 7 px sits at 11.7 ms;
  // the controller must end within one step of it and stay in range.
  PIAdaptiveSlicer pi(thesis());
  for (int i = 0; i < 2000; ++i) pi.update(0.6 * static_cast<double>(pi.window_us()) / 1000.0);
  EXPECT_GE(pi.window_us(), 11'000);
  EXPECT_LE(pi.window_us(), 13'000);
}

TEST(PIAdaptiveSlicer, TheRatioControlTakesHalfTheLogStepWithinItsLimit) {
  PIAdaptiveSlicer ratio({.control = WindowControl::ratio});
  EXPECT_EQ(PIAdaptiveSlicer().config().control, WindowControl::pi);  // the default is the thesis'

  // 7 * 1.21 px: the window times (1 / 1.21)^0.5 = 1 / 1.1.
  EXPECT_EQ(ratio.update(7 * 1.21), 18'182);
  // 28 px: (1/4)^0.5 = 0.5, beyond the limit of 1 / 1.25.
  EXPECT_EQ(ratio.update(28), 14'546);
  // No flow measured (0) or nothing finite: the window stays.
  EXPECT_EQ(ratio.update(0), 14'546);
  EXPECT_EQ(ratio.update(std::numeric_limits<double>::quiet_NaN()), 14'546);
}

TEST(PIAdaptiveSlicer, TooFewEventsLengthenTheWindowPastItsRangeAndItComesBackGently) {
  for (const WindowControl control : {WindowControl::pi, WindowControl::ratio}) {
    PIAdaptiveSlicer slicer({.control = control});
    // 0.001 events per pixel: longer by 1.25 a slice whatever the flow (40 px, or none).
    EXPECT_EQ(slicer.update(40, 0.001), 25'000);
    EXPECT_EQ(slicer.update(std::numeric_limits<double>::quiet_NaN(), 0.001), 31'250);
    for (int i = 0; i < 10; ++i) slicer.update(40, 0.001);
    EXPECT_EQ(slicer.window_us(), 50'000);  // max_sparse_window_us
    // Events again: back into the range by 1.25 a slice, whatever the flow.
    EXPECT_EQ(slicer.update(7, 0.5), 40'000);
    EXPECT_EQ(slicer.update(7, 0.5), 32'000);
    EXPECT_EQ(slicer.update(7, 0.5), 25'600);
    EXPECT_EQ(slicer.update(7, 0.5), 25'000);
    EXPECT_DOUBLE_EQ(slicer.integral(), 0.0);
  }
  EXPECT_THROW(PIAdaptiveSlicer({.max_sparse_window_us = 20'000}), ConfigError);
}

TEST(PIAdaptiveSlicer, TheRatioControlSettlesOnASimplePlantAndFollowsItsChange) {
  // Flow proportional to the window, 0.35 px per ms: the set point sits at 20 ms. Then a
  // descent to half the height doubles the flow: the window halves within 10 slices.
  PIAdaptiveSlicer ratio({.control = WindowControl::ratio});
  double px_per_ms = 0.35;
  for (int i = 0; i < 30; ++i) ratio.update(px_per_ms * static_cast<double>(ratio.window_us()) / 1000.0);
  EXPECT_NEAR(static_cast<double>(ratio.window_us()), 20'000, 100);
  px_per_ms = 0.7;
  for (int i = 0; i < 10; ++i) ratio.update(px_per_ms * static_cast<double>(ratio.window_us()) / 1000.0);
  EXPECT_NEAR(static_cast<double>(ratio.window_us()), 10'000, 200);
  // Clamped to the range.
  for (int i = 0; i < 30; ++i) ratio.update(100);
  EXPECT_EQ(ratio.window_us(), ratio.config().min_window_us);
  for (int i = 0; i < 30; ++i) ratio.update(0.1);
  EXPECT_EQ(ratio.window_us(), ratio.config().max_window_us);
}

TEST(PIAdaptiveSlicer, RejectsBadConfigAndIgnoresNonFiniteInput) {
  EXPECT_THROW(PIAdaptiveSlicer({.ratio_gain = 0}), ConfigError);
  EXPECT_THROW(PIAdaptiveSlicer({.max_ratio = 1}), ConfigError);
  EXPECT_THROW(PIAdaptiveSlicer({.min_event_density = -1}), ConfigError);
  EXPECT_THROW(parse_window_control("fast"), ConfigError);
  EXPECT_EQ(parse_window_control("pi"), WindowControl::pi);
  EXPECT_THROW(PIAdaptiveSlicer({.setpoint_px = 0}), ConfigError);
  EXPECT_THROW(PIAdaptiveSlicer({.min_window_us = 30'000}), ConfigError);
  EXPECT_THROW(PIAdaptiveSlicer({.initial_window_us = 5'000}), ConfigError);
  PIAdaptiveSlicer pi(thesis());
  pi.update(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(pi.window_us(), 20'000);
  EXPECT_DOUBLE_EQ(pi.integral(), 0.0);
}

}  // namespace
}  // namespace evalt
