#include "evalt/accumulation/event_time_image.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

Event at(std::int64_t t, int x, int y) { return {t, static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y), 1}; }

TEST(EventTimeImage, APatchsMeanTimeIsItsEventsMean) {
  EventTimeImage times;
  times.reset({64, 48}, 1'000'000);
  const EventBuffer events{at(1'000'100, 10, 10), at(1'000'400, 12, 11), at(1'000'400, 12, 11), at(1'009'000, 20, 10)};
  times.add(events);
  // Radius 2 about (11, 10): the first three events, (100 + 400 + 400) / 3 us after the origin.
  EXPECT_DOUBLE_EQ(*times.mean_time_us({11.2f, 10.4f}, 2, 1), 1'000'300.0);
  // By cells of 4x4 pixels: radius 0 about (13, 9) is the cell of columns 12..15, rows 8..11.
  EXPECT_DOUBLE_EQ(*times.mean_time_us({13, 9}, 0, 1), 1'000'400.0);
  // Radius 10 takes the fourth too.
  EXPECT_DOUBLE_EQ(*times.mean_time_us({11, 10}, 10, 1), 1'000'000.0 + (100 + 400 + 400 + 9'000) / 4.0);
  // Clipped at the border: about (0, 0) with radius 12 the first three lie inside.
  EXPECT_DOUBLE_EQ(*times.mean_time_us({0, 0}, 12, 3), 1'000'300.0);
  // Too few events, no events, a point outside or not a number: no time.
  EXPECT_FALSE(times.mean_time_us({11, 10}, 2, 4).has_value());
  EXPECT_FALSE(times.mean_time_us({40, 40}, 3, 1).has_value());
  EXPECT_FALSE(times.mean_time_us({-1, 10}, 30, 1).has_value());
  EXPECT_FALSE(times.mean_time_us({64, 10}, 30, 1).has_value());
  EXPECT_FALSE(times.mean_time_us({std::numeric_limits<float>::quiet_NaN(), 10}, 30, 1).has_value());
}

TEST(EventTimeImage, PartsOfASliceAddUpToTheWhole) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> x(0, 99), y(0, 79), t(0, 49'999);
  EventBuffer events;
  for (int i = 0; i < 5000; ++i) events.push_back(at(7'000'000 + t(rng), x(rng), y(rng)));
  EventTimeImage whole, first, second;
  whole.reset({100, 80}, 7'000'000);
  whole.add(events);
  first.reset({100, 80}, 7'000'000);
  second.reset({100, 80}, 7'000'000);
  first.add(EventView(events).subspan(0, 1234));
  second.add(EventView(events).subspan(1234));
  first.add(second);
  // Whole microseconds sum exactly, in any order.
  for (int cy = 0; cy < 80; cy += 7) {
    for (int cx = 0; cx < 100; cx += 9) {
      const cv::Point2f p(static_cast<float>(cx), static_cast<float>(cy));
      EXPECT_EQ(whole.mean_time_us(p, 4, 1), first.mean_time_us(p, 4, 1));
    }
  }
  EventTimeImage other_origin, other_size;
  other_origin.reset({100, 80}, 0);
  other_size.reset({100, 81}, 7'000'000);
  EXPECT_THROW(whole.add(other_origin), ConfigError);
  EXPECT_THROW(whole.add(other_size), ConfigError);
}

TEST(EventTimeImage, ACellHoldsAMillionEventsExactlyAndAnEventBeforeTheOriginCountsAtIt) {
  EventTimeImage times;
  times.reset({8, 8}, 0);
  EventBuffer events;
  for (int i = 0; i < 1'000'000; ++i) events.push_back(at(i % 2 == 0 ? 1'048'575 : 1, i % 4, (i / 4) % 4));
  times.add(events);
  EXPECT_DOUBLE_EQ(*times.mean_time_us({1, 1}, 0, 1'000'000), 524'288.0);
  times.reset({8, 8}, 1'000);
  times.add(EventBuffer{at(400, 5, 5), at(1'600, 5, 5)});
  EXPECT_DOUBLE_EQ(*times.mean_time_us({5, 5}, 0, 2), 1'300.0);
}

TEST(EventTimeImage, ASliceLongerThanItsTimesCanHoldHasNone) {
  EventTimeImage times;
  times.reset({8, 8}, 0);
  times.add(EventBuffer{at(1, 2, 2), at(1'048'575, 2, 2)});  // 2^20 - 1 us: still held
  EXPECT_DOUBLE_EQ(*times.mean_time_us({2, 2}, 0, 2), 524'288.0);
  times.add(EventBuffer{at(1'048'576, 6, 6)});  // one more microsecond: no times in the slice
  EXPECT_FALSE(times.mean_time_us({2, 2}, 0, 1).has_value());
  // Times far apart on the clock neither overflow nor count.
  times.reset({8, 8}, std::numeric_limits<std::int64_t>::min() + 1);
  times.add(EventBuffer{at(std::numeric_limits<std::int64_t>::max(), 1, 1)});
  EXPECT_FALSE(times.mean_time_us({1, 1}, 0, 1).has_value());
  // A part that came too late spoils the whole it is added to.
  EventTimeImage whole, part;
  whole.reset({8, 8}, 0);
  part.reset({8, 8}, 0);
  whole.add(EventBuffer{at(10, 1, 1)});
  part.add(EventBuffer{at(2'000'000, 5, 5)});
  whole.add(part);
  EXPECT_FALSE(whole.mean_time_us({1, 1}, 0, 1).has_value());
}

TEST(EventTimeImage, WithAStrideItKeepsTheEventsWhoseIndexInTheSliceIsAMultipleOfIt) {
  EventTimeImage times;
  times.reset({16, 16}, 0, 3);
  EXPECT_EQ(times.stride(), 3u);
  // The slice's events 0..9, one cell, at times 10 i: a first part of 4, then the rest.
  EventBuffer events;
  for (int i = 0; i < 10; ++i) events.push_back(at(10 * i, 1, 1));
  times.add(EventView(events).subspan(0, 4), 0);
  times.add(EventView(events).subspan(4), 4);
  // Kept: 0, 3, 6, 9, at 0, 30, 60 and 90 us.
  EXPECT_DOUBLE_EQ(*times.mean_time_us({1, 1}, 0, 4), 45.0);
  EXPECT_FALSE(times.mean_time_us({1, 1}, 0, 5).has_value());
  EXPECT_EQ(times.first_kept(0), 0u);
  EXPECT_EQ(times.first_kept(4), 2u);
  EXPECT_EQ(times.first_kept(6), 0u);
  EXPECT_THROW(times.reset({16, 16}, 0, 0), ConfigError);
  EXPECT_THROW(times.reset({16, 16}, 0, EventTimeImage::max_stride + 1), ConfigError);
}

TEST(EventTimeImage, WithAStrideAnySplitOfASliceAddsUpToTheWhole) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> x(0, 49), y(0, 39), t(0, 19'999);
  EventBuffer events;
  for (int i = 0; i < 3000; ++i) events.push_back(at(t(rng), x(rng), y(rng)));
  for (const std::uint64_t stride : {2u, 7u, 64u}) {
    EventTimeImage whole;
    whole.reset({50, 40}, 0, stride);
    whole.add(events);
    for (int trial = 0; trial < 5; ++trial) {
      // Parts of random lengths, alternately into two images that are added at the end.
      EventTimeImage a, b;
      a.reset({50, 40}, 0, stride);
      b.reset({50, 40}, 0, stride);
      std::size_t begin = 0;
      for (int k = 0; begin < events.size(); ++k) {
        const std::size_t n = std::min<std::size_t>(1 + rng() % 500, events.size() - begin);
        (k % 2 == 0 ? a : b).add(EventView(events).subspan(begin, n), begin);
        begin += n;
      }
      a.add(b);
      for (int cy = 0; cy < 40; cy += 5) {
        for (int cx = 0; cx < 50; cx += 5) {
          const cv::Point2f p(static_cast<float>(cx), static_cast<float>(cy));
          ASSERT_EQ(whole.mean_time_us(p, 6, 1), a.mean_time_us(p, 6, 1));
        }
      }
    }
    EventTimeImage other_stride;
    other_stride.reset({50, 40}, 0, stride + 1);
    EXPECT_THROW(whole.add(other_stride), ConfigError);
  }
}

TEST(EventTimeImage, AResetEmptiesItInTheSameBufferAndBadInputIsRefused) {
  EventTimeImage times;
  EXPECT_TRUE(times.empty());
  EXPECT_FALSE(times.mean_time_us({0, 0}, 5, 1).has_value());
  times.reset({32, 32}, 0);
  times.add(EventBuffer{at(10, 3, 3)});
  EXPECT_TRUE(times.mean_time_us({3, 3}, 0, 1).has_value());
  times.reset({32, 32}, 500);
  EXPECT_FALSE(times.mean_time_us({3, 3}, 0, 1).has_value());
  EXPECT_EQ(times.origin_us(), 500);
  EXPECT_THROW(times.add(EventBuffer{at(600, 32, 0)}), InputError);
  EXPECT_THROW(times.reset({0, 10}, 0), ConfigError);
}

}  // namespace
}  // namespace evalt
