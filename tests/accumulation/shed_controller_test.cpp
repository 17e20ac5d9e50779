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

TEST(ShedController, BadConfigsAreRejected) {
  EXPECT_THROW(ShedController({.min_cap = 0}), ConfigError);
  EXPECT_THROW(ShedController({.initial_cap = 10, .min_cap = 20}), ConfigError);
  EXPECT_THROW(ShedController({.target_load = 0}), ConfigError);
  EXPECT_THROW(ShedController({.max_step = 1}), ConfigError);
  EXPECT_THROW(ShedController({.max_fall = 1}), ConfigError);
}

}  // namespace
}  // namespace evalt
