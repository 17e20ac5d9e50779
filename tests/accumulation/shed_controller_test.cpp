#include "evalt/accumulation/shed_controller.hpp"

#include <gtest/gtest.h>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

// 10 ns per used event, 2 ms for the rest of a 10 ms slice: 80 % of the window leaves 6 ms
// for accumulation, 600 000 events; beside flow all 8 ms, 800 000.
constexpr SliceCost slow{
    .window_ms = 10, .accumulate_ms = 20, .rest_ms = 2, .events = 5'000'000, .events_used = 2'000'000};

TEST(ShedController, AnOverloadIsMetWithinASliceAndSlackOnlyByDoubling) {
  ShedController c({.initial_cap = 2'000'000});
  EXPECT_EQ(c.cap(), 2'000'000u);
  EXPECT_EQ(c.update(slow, false), 600'000u);  // what fits, at once
  SliceCost next = slow;
  next.events_used = 600'000;
  next.accumulate_ms = 6;
  EXPECT_EQ(c.update(next, false), 600'000u);  // a fixed point
  EXPECT_EQ(c.update(next, true), 800'000u);   // the rest on another thread: the whole budget
  // A slice 20 times as slow as the cost says (a preempted one) cuts the cap tenfold at most.
  next.events_used = 800'000;
  next.accumulate_ms = 160;
  EXPECT_EQ(c.update(next, false), 80'000u);
  next.events_used = 80'000;
  next.accumulate_ms = 0.8;
  EXPECT_EQ(c.update(next, false), 160'000u);  // and it comes back by doubling
  EXPECT_EQ(c.update(next, false), 320'000u);
}

TEST(ShedController, StartsFromTheCapThatHeldAccuracyAndRealTime) { EXPECT_EQ(ShedController().cap(), 200'000u); }

TEST(ShedController, SlackRaisesTheCapButNotFarPastTheEvents) {
  ShedController c({.initial_cap = 100'000});
  const SliceCost quick{.window_ms = 10, .accumulate_ms = 0.1, .rest_ms = 1, .events = 80'000, .events_used = 80'000};
  EXPECT_EQ(c.update(quick, false), 160'000u);  // twice the slice's events, not the 7 million that would fit
  EXPECT_EQ(c.update(quick, false), 160'000u);
}

TEST(ShedController, StaysWithinItsFloorAndCeiling) {
  ShedController c({.initial_cap = 30'000, .min_cap = 20'000, .max_cap = 50'000});
  const SliceCost late{.window_ms = 10, .accumulate_ms = 50, .rest_ms = 20, .events = 1'000'000, .events_used = 30'000};
  EXPECT_EQ(c.update(late, false), 20'000u);
  const SliceCost idle{.window_ms = 10, .accumulate_ms = 0, .rest_ms = 0, .events = 1'000'000, .events_used = 0};
  EXPECT_EQ(c.update(idle, false), 40'000u);
  EXPECT_EQ(c.update(idle, false), 50'000u);
}

// The flow alone: 1 ms fixed plus 0.04 ms per corner, 150 corners = 7 ms of a 10 ms window.
constexpr SliceCost heavy_flow{.window_ms = 10,
                               .accumulate_ms = 0.5,
                               .rest_ms = 7,
                               .events = 1'000'000,
                               .events_used = 50'000,
                               .track_ms = 6,
                               .corners_tracked = 150};

TEST(ShedController, AFlowOverrunningItsShareCutsTheCornersToWhatFits) {
  ShedController c({}, 150);
  EXPECT_EQ(c.corner_budget(), 150);
  // Sequential: 60 % of the 8 ms target is 4.8 ms for the flow, 3.8 ms of tracking, 95 corners.
  c.update(heavy_flow, false);
  EXPECT_EQ(c.corner_budget(), 95);
  // Beside accumulation the flow has the whole 8 ms: 175 would fit, the ceiling is 150.
  ShedController beside({}, 150);
  beside.update(heavy_flow, true);
  EXPECT_EQ(beside.corner_budget(), 150);
  // A flow whose fixed part alone overruns: the floor, reached by at most tenfold a slice.
  SliceCost hopeless = heavy_flow;
  hopeless.rest_ms = 40;
  c.update(hopeless, false);
  EXPECT_EQ(c.corner_budget(), 30);
  // Room again: back by doubling at most, up to the detector's max_corners.
  SliceCost quick = heavy_flow;
  quick.rest_ms = 1.1;
  quick.track_ms = 0.1;
  quick.corners_tracked = 30;
  c.update(quick, false);
  EXPECT_EQ(c.corner_budget(), 60);
  c.update(quick, false);
  EXPECT_EQ(c.corner_budget(), 120);
  c.update(quick, false);
  EXPECT_EQ(c.corner_budget(), 150);
  // No tracking to learn from: the budget stays.
  c.update(hopeless, false);
  SliceCost blank = hopeless;
  blank.corners_tracked = 0;
  const int before = c.corner_budget();
  c.update(blank, false);
  EXPECT_EQ(c.corner_budget(), before);
}

TEST(ShedController, AFixedPartOverrunningHalfTheFlowsBudgetBinsTheImages) {
  // heavy_flow's fixed part is 1 ms; half the flow's 4.8 ms (sequential) is 2.4 ms.
  SliceCost large = heavy_flow;
  large.rest_ms = 9;  // 3 ms fixed: corners cannot pay for it
  // An overload from the start: binned on the second tracked slice (the first is cold).
  ShedController slow({}, 150);
  slow.update(large, false);
  EXPECT_EQ(slow.binning(), 1);
  slow.update(large, false);
  EXPECT_EQ(slow.binning(), 2);
  // Mid-flight, a slice or two that the machine preempted is no reason: the median of five.
  ShedController c({}, 150);
  for (int i = 0; i < 5; ++i) c.update(heavy_flow, false);
  SliceCost preempted = heavy_flow;
  preempted.rest_ms = 40;
  c.update(preempted, false);
  c.update(preempted, false);
  EXPECT_EQ(c.binning(), 1);
  c.update(large, false);  // the third of five over the limit
  EXPECT_EQ(c.binning(), 2);
  // Binned, 0.75 ms fixed would be 3 ms unbinned, past the 2.4 ms: it stays binned.
  SliceCost binned = heavy_flow;
  binned.rest_ms = 6.75;
  for (int i = 0; i < 20; ++i) c.update(binned, false);
  EXPECT_EQ(c.binning(), 2);
  // 0.5 ms: 2 ms unbinned fits. It unbins ten slices after the switch (the cold one left
  // out), not before.
  ShedController d({}, 150);
  d.update(large, false);
  d.update(large, false);
  ASSERT_EQ(d.binning(), 2);
  binned.rest_ms = 6.5;
  for (int i = 0; i < 10; ++i) d.update(binned, false);
  EXPECT_EQ(d.binning(), 2);
  d.update(binned, false);
  EXPECT_EQ(d.binning(), 1);
  // Having switched, no single slice rebins: the cold one is left out, then five must say so.
  d.update(large, false);
  for (int i = 0; i < 4; ++i) {
    d.update(large, false);
    EXPECT_EQ(d.binning(), 1) << i;
  }
  d.update(large, false);
  EXPECT_EQ(d.binning(), 2);
  // Beside accumulation the flow has all of the 8 ms target: 3 ms fixed stays under 4 ms.
  ShedController beside({}, 150);
  for (int i = 0; i < 5; ++i) beside.update(large, true);
  EXPECT_EQ(beside.binning(), 1);
  // Not allowed to: never.
  ShedController never({.binning = false}, 150);
  for (int i = 0; i < 5; ++i) never.update(preempted, false);
  EXPECT_EQ(never.binning(), 1);
  // A slice without tracking says nothing about the flow's cost.
  ShedController blank({}, 150);
  preempted.corners_tracked = 0;
  for (int i = 0; i < 5; ++i) blank.update(preempted, false);
  EXPECT_EQ(blank.binning(), 1);
}

TEST(ShedController, BadConfigsAreRejected) {
  EXPECT_THROW(ShedController({.min_cap = 0}), ConfigError);
  EXPECT_THROW(ShedController({.initial_cap = 10, .min_cap = 20}), ConfigError);
  EXPECT_THROW(ShedController({.target_load = 0}), ConfigError);
  EXPECT_THROW(ShedController({.max_step = 1}), ConfigError);
  EXPECT_THROW(ShedController({.max_fall = 1}), ConfigError);
  EXPECT_THROW(ShedController({.min_corners = 0}), ConfigError);
  EXPECT_THROW(ShedController({.flow_share = 0}), ConfigError);
  EXPECT_THROW(ShedController({.bin_above_share = 0}), ConfigError);
  EXPECT_THROW(ShedController({.binning_slices = 0}), ConfigError);
  EXPECT_THROW(ShedController({.binning_slices = 17}), ConfigError);
  EXPECT_THROW(ShedController({}, 0), ConfigError);
}

}  // namespace
}  // namespace evalt
