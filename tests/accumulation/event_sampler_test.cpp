#include "evalt/accumulation/event_sampler.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "evalt/accumulation/edge_accumulator.hpp"
#include "evalt/core/error.hpp"

namespace evalt {
namespace {

constexpr int width = 64, height = 48;

/// One event per microsecond, sweeping the sensor row by row: uniform in time and space.
EventBuffer uniform(std::size_t n) {
  EventBuffer events(n);
  for (std::size_t i = 0; i < n; ++i) {
    events[i] = {.t = static_cast<std::int64_t>(i),
                 .x = static_cast<std::uint16_t>(i % width),
                 .y = static_cast<std::uint16_t>(i / width % height),
                 .polarity = 1};
  }
  return events;
}

/// The slice numbers of the events taken, feeding `events` in parts of `part` events.
/// The slice's window is the events' span.
std::vector<std::size_t> taken(EventSampler& sampler, const EventBuffer& events, std::size_t part, double expected) {
  std::vector<std::size_t> out;
  sampler.begin_slice(expected, events.back().t + 1 - events.front().t);
  for (std::size_t i = 0; i < events.size(); i += part) {
    const EventView view = EventView(events).subspan(i, std::min(part, events.size() - i));
    sampler.select(view, [&](EventView run, std::uint64_t) {
      for (const Event& e : run) out.push_back(static_cast<std::size_t>(&e - events.data()));
    });
  }
  return out;
}

TEST(EventSampler, AUniformSliceIsSampledEvenlyInTimeAndSpace) {
  const EventBuffer events = uniform(std::size_t{width} * height * 20);  // 61440 events
  EventSampler sampler({.max_events = 6000});
  const auto used = taken(sampler, events, events.size(), static_cast<double>(events.size()));
  // The stride aims at 80 % of the cap: 61440 / 4800 = 12.8, runs of 4 every 51.2 events.
  EXPECT_EQ(sampler.stride(), 3277u);  // 12.8 * 256, rounded
  EXPECT_EQ(used.size(), sampler.used());
  EXPECT_NEAR(static_cast<double>(used.size()), 4800, 8);
  EXPECT_LE(used.size(), 6000u);
  // Ten equal spans of time each hold a tenth of the used events, within one run.
  std::vector<int> histogram(10, 0);
  for (const std::size_t i : used) ++histogram[i * 10 / events.size()];
  for (const int count : histogram) EXPECT_NEAR(count, 480, 4);
  // Every 4x4 block of the sensor is hit, and no pixel more than the sweep's 20 passes allow
  // at this stride (2 per pass at most).
  cv::Mat hits(height, width, CV_32S, cv::Scalar(0));
  for (const std::size_t i : used) ++hits.at<int>(events[i].y, events[i].x);
  for (int by = 0; by < height; by += 4) {
    for (int bx = 0; bx < width; bx += 4)
      EXPECT_GT(cv::countNonZero(hits(cv::Rect(bx, by, 4, 4))), 0) << bx << "," << by;
  }
  double max_hits = 0;
  cv::minMaxLoc(hits, nullptr, &max_hits);
  EXPECT_LE(max_hits, 4);
  // Runs, never the first N: the last event taken lies in the slice's last stride.
  EXPECT_GT(used.back(), events.size() - 52);
}

TEST(EventSampler, TheSubsetDoesNotDependOnWhereThePartsAreCut) {
  const EventBuffer events = uniform(50'000);
  EventSampler sampler({.max_events = 3000});
  const auto whole = taken(sampler, events, events.size(), 20'000);  // the rate jumps 2.5x: the stride doubles
  for (const std::size_t part : {1, 3, 7, 64, 1000, 4099}) {
    EXPECT_EQ(taken(sampler, events, part, 20'000), whole) << part;
  }
  std::mt19937 rng(3);
  std::vector<std::size_t> random;
  sampler.begin_slice(20'000, 50'000);
  for (std::size_t i = 0; i < events.size();) {
    const std::size_t n = std::min<std::size_t>(rng() % 300, events.size() - i);
    sampler.select(EventView(events).subspan(i, n), [&](EventView run, std::uint64_t) {
      for (const Event& e : run) random.push_back(static_cast<std::size_t>(&e - events.data()));
    });
    i += n;
  }
  EXPECT_EQ(random, whole);
}

TEST(EventSampler, TheBoundHoldsWhenTheRateJumpsAHundredTimesWithinASlice) {
  // 10 ms: the first 5 at the expected 100 events/ms, the last 5 at 10000 events/ms.
  EventBuffer events;
  for (int i = 0; i < 500; ++i) events.push_back({.t = i * 10, .x = 1, .y = 1, .polarity = 1});
  for (int i = 0; i < 50'000; ++i) events.push_back({.t = 5000 + i / 10, .x = 2, .y = 2, .polarity = 1});
  EventSampler sampler({.max_events = 1000});
  const auto used = taken(sampler, events, 777, 1000);
  EXPECT_LE(used.size(), 1000u);
  // The first half on course (400, 80 % of its half of the cap); the dense half then gets the
  // target's rest and half the spare share: 400 + 200 + 200 (within a few runs).
  EXPECT_NEAR(static_cast<double>(used.size()), 800, 40);
  // Each of the dense half's milliseconds gets its share, not only the first.
  std::vector<int> per_ms(10, 0);
  for (const std::size_t i : used) ++per_ms[static_cast<std::size_t>(events[i].t / 1000)];
  for (std::size_t ms = 5; ms < 10; ++ms) EXPECT_GT(per_ms[ms], 30) << ms;
  EXPECT_GE(sampler.stride(), 100 * EventSampler::stride_unit);  // the 100x, met
}

TEST(EventSampler, WithoutAnEstimateTheCapStillHolds) {
  const EventBuffer events = uniform(100'000);
  EventSampler sampler({.max_events = 5000, .run = 1});
  const auto used = taken(sampler, events, 1000, 0);
  EXPECT_LE(used.size(), 5000u);
  EXPECT_NEAR(static_cast<double>(used.size()), 4000, 100);  // on the target by the window's end
  EXPECT_GT(used.back(), 99'000u);  // the stride grew instead of stopping at the first 5000
  std::vector<int> histogram(10, 0);
  for (const std::size_t i : used) ++histogram[i / 10'000];
  for (std::size_t k = 1; k < 10; ++k) EXPECT_NEAR(histogram[k], 270, 30) << k;  // after the first 1536
}

TEST(EventSampler, CapZeroOrAnUnderfullSliceTakesEveryEvent) {
  const EventBuffer events = uniform(10'000);
  std::vector<std::size_t> all(events.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  EventSampler none;
  EXPECT_EQ(taken(none, events, 333, 1e9), all);
  EventSampler roomy({.max_events = 20'000});
  EXPECT_EQ(taken(roomy, events, 333, 10'000), all);
  EXPECT_EQ(roomy.stride(), EventSampler::stride_unit);
}

TEST(EventSampler, ScaledContributionsApproximateTheFullCountImage) {
  // 2 events on each pixel, one after the other; at stride 2 one of them, counting 2 w.
  EventBuffer events;
  for (std::uint16_t x = 0; x < 8; ++x) {
    for (int k = 0; k < 2; ++k) events.push_back({.t = 0, .x = x, .y = 0, .polarity = 1});
  }
  EdgeAccumulator acc({.resolution = {8, 1}, .contribution = 60});
  cv::Mat full, plain, scaled;
  acc.accumulate(events, full);
  for (std::size_t i = 0; i < events.size(); ++i) events[i].t = static_cast<std::int64_t>(i) * 1000;
  EventSampler sampler({.max_events = 8, .run = 1, .target_fraction = 0.5});
  sampler.begin_slice(8, 16'000);
  acc.reset(plain);
  acc.add(events, sampler, plain);
  EventSampler scaling({.max_events = 8, .run = 1, .target_fraction = 0.5, .scale_contribution = true});
  scaling.begin_slice(8, 16'000);
  acc.reset(scaled);
  acc.add(events, scaling, scaled);
  EXPECT_EQ(cv::countNonZero(full != 120), 0);
  EXPECT_EQ(cv::countNonZero(scaled != 120), 0);
  EXPECT_EQ(cv::countNonZero(plain != 60), 0);
}

TEST(EventSampler, BadConfigsAreRejected) {
  EXPECT_THROW(EventSampler({.run = 0}), ConfigError);
  EXPECT_THROW(EventSampler({.target_fraction = 0}), ConfigError);
  EXPECT_THROW(EventSampler({.target_fraction = 1.5}), ConfigError);
  EXPECT_THROW(EventSampler({.max_events = (std::size_t{1} << 40) + 1}), ConfigError);
}

}  // namespace
}  // namespace evalt
