#include "evalt/pipeline/threaded_job_runner.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>

namespace evalt {
namespace {

TEST(ThreadedJobRunner, RunsBesideOnItsOwnThreadAndWaitsForBoth) {
  ThreadedJobRunner runner;
  const std::thread::id caller = std::this_thread::get_id();
  for (int round = 0; round < 100; ++round) {  // one thread, reused
    std::thread::id beside_thread, here_thread;
    std::atomic<int> done{0};
    runner.run_both(
        [&] {
          beside_thread = std::this_thread::get_id();
          ++done;
        },
        [&] {
          here_thread = std::this_thread::get_id();
          ++done;
        });
    ASSERT_EQ(done, 2);
    EXPECT_EQ(here_thread, caller);
    EXPECT_NE(beside_thread, caller);
  }
}

TEST(ThreadedJobRunner, AnErrorOnEitherSideReachesTheCallerAfterBothFinished) {
  ThreadedJobRunner runner;
  std::atomic<bool> beside_finished{false};
  const auto slow_beside = [&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    beside_finished = true;
  };
  EXPECT_THROW(runner.run_both(slow_beside, [] { throw std::runtime_error("here"); }), std::runtime_error);
  EXPECT_TRUE(beside_finished);  // `beside` was not abandoned while the caller unwound
  try {
    runner.run_both([] { throw std::logic_error("beside"); }, [] {});
    ADD_FAILURE() << "the beside error was lost";
  } catch (const std::logic_error& e) {
    EXPECT_STREQ(e.what(), "beside");
  }
  try {
    runner.run_both([] { throw std::logic_error("beside"); }, [] { throw std::runtime_error("here"); });
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "here");  // the caller's error wins
  }
  // The runner is still usable, and no error is left over from the dropped one.
  int runs = 0;
  runner.run_both([&] { ++runs; }, [&] { ++runs; });
  EXPECT_EQ(runs, 2);
}

}  // namespace
}  // namespace evalt
