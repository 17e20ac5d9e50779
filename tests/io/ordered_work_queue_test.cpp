#include "io/ordered_work_queue.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

#include "evalt/core/error.hpp"

namespace evalt::io_detail {
namespace {

// Jobs square their slot's input after a random pause, so that they finish out of order.
struct Squares {
  explicit Squares(std::size_t threads) : in(2 * threads + 2), out(2 * threads + 2) {}
  std::vector<int> in, out;
  std::vector<unsigned> pause_us = std::vector<unsigned>(in.size());
  void run(std::size_t slot) {
    std::this_thread::sleep_for(std::chrono::microseconds(pause_us[slot]));
    if (in[slot] < 0) throw std::runtime_error("job " + std::to_string(in[slot]));
    out[slot] = in[slot] * in[slot];
  }
};

TEST(OrderedWorkQueue, HandsBackEveryJobInSubmissionOrder) {
  for (std::size_t threads : {0u, 1u, 2u, 3u}) {  // 0: the caller runs every job
    Squares jobs(threads);
    OrderedWorkQueue queue(threads, jobs.in.size(), [&](std::size_t slot) { jobs.run(slot); });
    std::mt19937 rng(7);
    std::vector<int> results;
    for (int next = 0; next < 200 || queue.in_flight() > 0;) {
      while (!queue.full() && next < 200) {
        const std::size_t slot = queue.next_slot();
        jobs.in[slot] = next++;
        jobs.pause_us[slot] = rng() % 300;
        queue.submit();
      }
      EXPECT_LE(queue.in_flight(), queue.depth());
      results.push_back(jobs.out[queue.take()]);
    }
    ASSERT_EQ(results.size(), 200u);
    for (int i = 0; i < 200; ++i) EXPECT_EQ(results[static_cast<std::size_t>(i)], i * i) << threads << " threads";
  }
}

TEST(OrderedWorkQueue, AJobsErrorComesBackWhenItsTurnComes) {
  Squares jobs(3);
  OrderedWorkQueue queue(3, jobs.in.size(), [&](std::size_t slot) { jobs.run(slot); });
  const int inputs[] = {1, 2, -3, 4};
  for (int v : inputs) {
    jobs.in[queue.next_slot()] = v;
    jobs.pause_us[queue.next_slot()] = v == -3 ? 0 : 2000;  // the failing job finishes first
    queue.submit();
  }
  EXPECT_EQ(jobs.out[queue.take()], 1);
  EXPECT_EQ(jobs.out[queue.take()], 4);
  try {
    queue.take();
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "job -3");
  }
  EXPECT_EQ(jobs.out[queue.take()], 16);
  EXPECT_EQ(queue.in_flight(), 0u);
}

TEST(OrderedWorkQueue, ClearForgetsWhatIsInFlightAndStartsAgain) {
  std::atomic<int> ran{0};
  std::vector<int> in(4), out(4);
  OrderedWorkQueue queue(2, 4, [&](std::size_t slot) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    out[slot] = in[slot] + 100;
    ++ran;
  });
  for (int i = 0; i < 4; ++i) {
    in[queue.next_slot()] = i;
    queue.submit();
  }
  queue.clear();
  EXPECT_EQ(queue.in_flight(), 0u);
  EXPECT_LE(ran.load(), 4);
  EXPECT_EQ(queue.next_slot(), 0u);
  in[0] = 7;
  queue.submit();
  EXPECT_EQ(out[queue.take()], 107);
}

TEST(OrderedWorkQueue, DestroyedWithJobsInFlightItStopsWithoutRunningTheRest) {
  std::atomic<int> ran{0};
  {
    OrderedWorkQueue queue(2, 8, [&](std::size_t) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      ++ran;
    });
    for (int i = 0; i < 8; ++i) queue.submit();
  }
  const int at_destruction = ran.load();
  EXPECT_LT(at_destruction, 8);  // two at a time, 5 ms each: the queue went before the last ones started
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(ran.load(), at_destruction);  // no thread is left to run anything
}

TEST(OrderedWorkQueue, AQueueAfterAnotherRunsOnItsThreadsStartingNone) {
  const auto run_one = [] {
    std::atomic<int> ran{0};
    OrderedWorkQueue queue(3, 6, [&](std::size_t) { ++ran; });
    for (int i = 0; i < 6; ++i) queue.submit();
    while (queue.in_flight() > 0) queue.take();
    return ran.load();
  };
  EXPECT_EQ(run_one(), 6);
  const std::size_t started = decoding_threads_started();
  EXPECT_GE(started, 3u);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(run_one(), 6);
  EXPECT_EQ(decoding_threads_started(), started);  // the first queue's threads were idle again
}

TEST(OrderedWorkQueue, RefusesABadThreadCount) {
  EXPECT_THROW(check_io_threads("reader", 0), ConfigError);
  EXPECT_THROW(check_io_threads("reader", max_io_threads + 1), ConfigError);
  EXPECT_NO_THROW(check_io_threads("reader", 1));
}

}  // namespace
}  // namespace evalt::io_detail
