#include "evalt/accumulation/edge_accumulator.hpp"

#include <gtest/gtest.h>

#include <random>

#include <opencv2/core.hpp>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

using Encoding = EdgeAccumulator::Encoding;

Event ev(std::uint16_t x, std::uint16_t y, std::uint8_t p = 1) { return {.t = 0, .x = x, .y = y, .polarity = p}; }

cv::Mat expected(cv::Size size, std::initializer_list<std::tuple<int, int, int>> pixels, int background = 0) {
  cv::Mat m(size, CV_8UC1, cv::Scalar(background));
  for (const auto& [x, y, v] : pixels) m.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(v);
  return m;
}

bool same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a != b) == 0;
}

TEST(EdgeAccumulator, KnownEventsGiveKnownPixels) {
  EdgeAccumulator acc({.resolution = {4, 3}, .contribution = 100});
  const Event events[] = {ev(0, 0), ev(3, 2, 0), ev(1, 1), ev(1, 1, 0), ev(2, 0), ev(2, 0), ev(2, 0)};
  cv::Mat image;
  acc.accumulate(events, image);
  // 1 event -> 100, 2 -> 200, 3 -> saturated at 255; polarity ignored.
  EXPECT_TRUE(same(image, expected({4, 3}, {{0, 0, 100}, {3, 2, 100}, {1, 1, 200}, {2, 0, 255}}))) << image;
}

TEST(EdgeAccumulator, PolarityEncodingAddsAndSubtractsAroundTheBias) {
  EdgeAccumulator acc({.resolution = {3, 2}, .contribution = 70, .encoding = Encoding::polarity});
  const Event events[] = {ev(0, 0, 1), ev(1, 0, 0), ev(2, 1, 1), ev(2, 1, 1), ev(0, 1, 0), ev(0, 1, 0)};
  cv::Mat image;
  acc.accumulate(events, image);
  // 128+70, 128-70, 128+140 -> 255, 128-140 -> 0
  EXPECT_TRUE(same(image, expected({3, 2}, {{0, 0, 198}, {1, 0, 58}, {2, 1, 255}, {0, 1, 0}}, 128))) << image;
}

TEST(EdgeAccumulator, PlusThenMinusIsTheIdentityBelowSaturation) {
  EdgeAccumulator acc({.resolution = {64, 48}, .contribution = 20, .encoding = Encoding::polarity});
  std::mt19937 rng(1);
  EventBuffer events;
  for (int i = 0; i < 500; ++i) {
    const auto x = static_cast<std::uint16_t>(rng() % 64), y = static_cast<std::uint16_t>(rng() % 48);
    events.push_back(ev(x, y, 1));
    events.push_back(ev(x, y, 0));
  }
  cv::Mat image;
  acc.accumulate(events, image);
  EXPECT_EQ(cv::countNonZero(image != 128), 0);
}

TEST(EdgeAccumulator, SumEqualsEventsTimesContributionUntilSaturation) {
  const cv::Size size{640, 480};
  EdgeAccumulator acc({.resolution = size, .contribution = 1});
  std::mt19937 rng(7);
  EventBuffer events(20000);
  for (auto& e : events) e = ev(static_cast<std::uint16_t>(rng() % 640), static_cast<std::uint16_t>(rng() % 480));
  cv::Mat image;
  acc.accumulate(events, image);  // w = 1: no pixel gets near 255 events
  EXPECT_EQ(cv::sum(image)[0], 20000.0);
}

TEST(EdgeAccumulator, ReusesTheImageBufferAndClearsIt) {
  EdgeAccumulator acc({.resolution = {640, 480}});
  cv::Mat image;
  const Event first[] = {ev(10, 10)};
  acc.accumulate(first, image);
  const std::uint8_t* data = image.data;
  const Event second[] = {ev(20, 20)};
  acc.accumulate(second, image);
  EXPECT_EQ(image.data, data);
  EXPECT_EQ(image.at<std::uint8_t>(10, 10), 0);
  EXPECT_EQ(image.at<std::uint8_t>(20, 20), 100);
  acc.accumulate({}, image);
  EXPECT_EQ(cv::countNonZero(image), 0);
}

TEST(EdgeAccumulator, BoundaryPixelsAcceptedOutsideRejected) {
  EdgeAccumulator acc({.resolution = {640, 480}});
  cv::Mat image;
  const Event corner[] = {ev(639, 479)};
  acc.accumulate(corner, image);
  EXPECT_EQ(image.at<std::uint8_t>(479, 639), 100);
  const Event past_x[] = {ev(640, 0)};
  EXPECT_THROW(acc.accumulate(past_x, image), InputError);
  const Event past_y[] = {ev(0, 480)};
  EXPECT_THROW(acc.accumulate(past_y, image), InputError);
}

TEST(EdgeAccumulator, PiecesGiveTheSameImageAsTheWholeSlice) {
  // Property: reset + add over any split equals accumulate (saturation and clamping included).
  std::mt19937 rng(3);
  EventBuffer events(20'000);
  for (auto& e : events) {
    // One draw per statement: argument evaluation order differs between compilers.
    const auto x = static_cast<std::uint16_t>(rng() % 40);
    const auto y = static_cast<std::uint16_t>(rng() % 30);
    const auto on = static_cast<std::uint8_t>(rng() % 4 != 0);  // mostly ON: polarity drifts up
    e = ev(x, y, on);
  }
  for (const Encoding encoding : {Encoding::count, Encoding::polarity}) {
    const EdgeAccumulator acc({.resolution = {40, 30}, .contribution = 30, .encoding = encoding});
    cv::Mat whole, pieces;
    acc.accumulate(events, whole);
    acc.reset(pieces);
    for (std::size_t i = 0; i < events.size();) {
      const std::size_t n = std::min<std::size_t>(1 + rng() % 3000, events.size() - i);
      acc.add(EventView(events).subspan(i, n), pieces);
      i += n;
    }
    EXPECT_TRUE(same(pieces, whole));
    EXPECT_GT(cv::countNonZero(whole == 255), 0);  // saturation was exercised
  }
}

/// Fills `beside` and a 40x30 time image of `stride` in one pass over `events` (from the
/// slice's event `first_event` on), expects each to equal what it is alone, and returns the
/// time image.
EventTimeImage expect_both_in_one_pass(const EdgeAccumulator& acc, const EventBuffer& events, std::int64_t origin,
                                       std::uint64_t stride, std::uint64_t first_event, cv::Mat& beside) {
  cv::Mat alone;
  acc.accumulate(events, alone);
  EventTimeImage times, expected_times;
  acc.reset(beside);
  times.reset({40, 30}, origin, stride);
  acc.add(events, beside, &times, first_event);
  expected_times.reset({40, 30}, origin, stride);
  expected_times.add(events, first_event);
  EXPECT_TRUE(same(beside, alone));
  for (int y = 0; y < 30; y += 3) {
    for (int x = 0; x < 40; x += 3) {
      const cv::Point2f p(static_cast<float>(x), static_cast<float>(y));
      EXPECT_TRUE(times.mean_time_us(p, 2, 1).has_value());
      EXPECT_EQ(times.mean_time_us(p, 2, 1), expected_times.mean_time_us(p, 2, 1));
    }
  }
  return times;
}

TEST(EdgeAccumulator, WithAnEventTimeImageItFillsBothInOnePass) {
  std::mt19937 rng(8);
  EventBuffer events(5'000);
  for (std::size_t i = 0; i < events.size(); ++i) {
    const auto x = static_cast<std::uint16_t>(rng() % 40);
    const auto y = static_cast<std::uint16_t>(rng() % 30);
    events[i] = {.t = 1'000 + static_cast<std::int64_t>(rng() % 20'000), .x = x, .y = y, .polarity = 1};
  }
  for (const Encoding encoding : {Encoding::count, Encoding::polarity}) {
    const EdgeAccumulator acc({.resolution = {40, 30}, .contribution = 30, .encoding = encoding});
    cv::Mat beside;
    expect_both_in_one_pass(acc, events, 1'000, 1, 0, beside);
    EventTimeImage other_size;
    other_size.reset({41, 30}, 0);
    EXPECT_THROW(acc.add(events, beside, &other_size), ConfigError);
  }
  // Shedding: the time image holds exactly the events the sampler took.
  const EdgeAccumulator acc({.resolution = {40, 30}, .contribution = 30});
  EventSampler sampler({.max_events = 1'000});
  sampler.begin_slice(static_cast<double>(events.size()), 20'000);
  cv::Mat image;
  EventTimeImage times;
  acc.reset(image);
  times.reset({40, 30}, 1'000);
  acc.add(events, sampler, image, &times);
  const auto used = static_cast<int>(sampler.used());
  ASSERT_GT(used, 0);
  ASSERT_LE(used, 1'000);
  EXPECT_TRUE(times.mean_time_us({20, 15}, 40, used).has_value());
  EXPECT_FALSE(times.mean_time_us({20, 15}, 40, used + 1).has_value());
}

TEST(EdgeAccumulator, WithAStridedTimeImageItKeepsTheSameEventsAsTheTimeImageAlone) {
  // Over several of its blocks, from a first event that is not on the stride.
  std::mt19937 rng(9);
  EventBuffer events(10'000);
  for (std::size_t i = 0; i < events.size(); ++i) {
    events[i] = {.t = static_cast<std::int64_t>(i),
                 .x = static_cast<std::uint16_t>(rng() % 40),
                 .y = static_cast<std::uint16_t>(rng() % 30),
                 .polarity = static_cast<std::uint8_t>(rng() % 2)};
  }
  for (const Encoding encoding : {Encoding::count, Encoding::polarity}) {
    const EdgeAccumulator acc({.resolution = {40, 30}, .contribution = 30, .encoding = encoding});
    cv::Mat beside;
    EventTimeImage times = expect_both_in_one_pass(acc, events, 0, 5, 1'003, beside);
    // All of them: one in 5.
    EXPECT_TRUE(times.mean_time_us({20, 15}, 40, 2'000).has_value());
    EXPECT_FALSE(times.mean_time_us({20, 15}, 40, 2'001).has_value());
    // An event outside the image is refused as without times.
    EventBuffer bad = events;
    bad[4'321].x = 40;
    EXPECT_THROW(acc.add(bad, beside, &times, 0), InputError);
  }
}

TEST(EdgeAccumulator, AddNeedsAnImageOfItsSize) {
  const EdgeAccumulator acc({.resolution = {40, 30}});
  cv::Mat other(31, 40, CV_8UC1, cv::Scalar(0));
  const Event e = ev(1, 1);
  EXPECT_THROW(acc.add(EventView(&e, 1), other), ConfigError);
}

TEST(EdgeAccumulator, RejectsBadConfig) {
  EXPECT_THROW(EdgeAccumulator({.contribution = 0}), ConfigError);
  EXPECT_THROW(EdgeAccumulator({.contribution = 256}), ConfigError);
  EXPECT_THROW(EdgeAccumulator({.resolution = {0, 480}}), ConfigError);
  EXPECT_THROW(EdgeAccumulator({.neutral = 300}), ConfigError);
}

}  // namespace
}  // namespace evalt
