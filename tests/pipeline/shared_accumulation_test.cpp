#include "pipeline/shared_accumulation.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <random>
#include <string>
#include <thread>

#include <opencv2/core.hpp>

#include "evalt/core/error.hpp"

namespace evalt::detail {
namespace {

EventBuffer random_events(std::size_t n, cv::Size size, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> x(0, size.width - 1), y(0, size.height - 1);
  EventBuffer events(n);
  for (std::size_t i = 0; i < n; ++i) {
    events[i] = {static_cast<std::int64_t>(i), static_cast<std::uint16_t>(x(rng)), static_cast<std::uint16_t>(y(rng)),
                 static_cast<std::uint8_t>(i & 1)};
  }
  return events;
}

/// A worker that keeps offering help until told to stop, as the pipeline's does between slices.
class EagerHelper {
public:
  explicit EagerHelper(SharedAccumulation& shared)
      : thread_([this, &shared] {
          while (!stop_) shared.help();
        }) {}
  ~EagerHelper() {
    stop_ = true;
    thread_.join();
  }

private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

TEST(SharedAccumulation, TheTwoImagesAddUpToTheSequentialOneWhoeverTookWhichChunk) {
  const cv::Size size(64, 48);  // small, so that pixels saturate: the sum must saturate the same way
  const EdgeAccumulator accumulator({.resolution = size, .contribution = 60});
  const EventBuffer events = random_events(40 * SharedAccumulation::chunk_events + 123, size, 7);
  cv::Mat expected;
  accumulator.accumulate(events, expected);

  SharedAccumulation shared;
  const EagerHelper helper(shared);
  int shared_rounds = 0;
  for (int round = 0; round < 20; ++round) {
    cv::Mat own, help;
    accumulator.reset(own);
    accumulator.reset(help);
    shared.accumulate(accumulator, events, own, help);
    shared_rounds += cv::countNonZero(help) > 0 ? 1 : 0;
    cv::Mat sum;
    cv::add(own, help, sum);
    ASSERT_EQ(cv::norm(sum, expected, cv::NORM_INF), 0) << "round " << round;
  }
  // Not asserted (a loaded machine may starve the helper), but reported: the test means more
  // when the helper took part.
  RecordProperty("rounds_shared", shared_rounds);
}

TEST(SharedAccumulation, WithoutAHelperTheCallerTakesEveryChunk) {
  const cv::Size size(32, 32);
  const EdgeAccumulator accumulator({.resolution = size});
  const EventBuffer events = random_events(3 * SharedAccumulation::chunk_events, size, 3);
  SharedAccumulation shared;
  shared.help();  // no batch open: returns at once
  cv::Mat own, help, expected;
  accumulator.reset(own);
  accumulator.reset(help);
  shared.accumulate(accumulator, events, own, help);
  accumulator.accumulate(events, expected);
  EXPECT_EQ(cv::countNonZero(help), 0);
  EXPECT_EQ(cv::norm(own, expected, cv::NORM_INF), 0);
}

TEST(SharedAccumulation, TheErrorIsTheEarliestBadEventsWhoeverFoundIt) {
  const cv::Size size(64, 48);
  const EdgeAccumulator accumulator({.resolution = size});
  EventBuffer events = random_events(30 * SharedAccumulation::chunk_events, size, 11);
  const std::size_t first_bad = 17 * SharedAccumulation::chunk_events + 5;
  events[first_bad].x = 64;
  events[25 * SharedAccumulation::chunk_events].y = 48;
  SharedAccumulation shared;
  const EagerHelper helper(shared);
  for (int round = 0; round < 20; ++round) {
    cv::Mat own, help;
    accumulator.reset(own);
    accumulator.reset(help);
    try {
      shared.accumulate(accumulator, events, own, help);
      FAIL() << "no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("at t " + std::to_string(first_bad) + " us"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace evalt::detail
