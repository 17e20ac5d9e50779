#pragma once
/// @file
/// The threaded `JobRunner` of the pipeline's scheduler: a stage's `beside` job runs on one
/// persistent thread while its `here` job runs on the caller's. Public so that a benchmark or
/// a caller with its own schedule can run a stage the way the pipeline does.

#include <memory>

#include "evalt/core/job_runner.hpp"

namespace evalt {
namespace detail {
class WorkerThread;
}

/// Owns one thread, started once (no thread is started, and nothing allocated, per call).
class ThreadedJobRunner final : public JobRunner {
public:
  ThreadedJobRunner();
  ~ThreadedJobRunner() override;
  ThreadedJobRunner(const ThreadedJobRunner&) = delete;
  ThreadedJobRunner& operator=(const ThreadedJobRunner&) = delete;

  /// `beside` on the thread, `here` on the caller's; both done before it returns, also when
  /// one throws. When both throw, `here`'s error is the one rethrown.
  void run_both(FunctionRef<void()> beside, FunctionRef<void()> here) override;

private:
  std::unique_ptr<detail::WorkerThread> worker_;
};

}  // namespace evalt
