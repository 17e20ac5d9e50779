#pragma once
// Internal to the pipeline's scheduler, the owner of the stages' threads: one
// persistent thread that runs its task (or a one-off job) on request, so that no thread is
// started, and nothing allocated, per slice.

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

#include "evalt/core/function_ref.hpp"

namespace evalt::detail {

class WorkerThread final {
public:
  /// `task` runs on the thread once per `start`; whatever it reads and writes is the owner's
  /// to leave alone until `wait` returns.
  explicit WorkerThread(std::function<void()> task);
  /// Waits for a run in progress (dropping its error), then stops the thread.
  ~WorkerThread();
  WorkerThread(const WorkerThread&) = delete;
  WorkerThread& operator=(const WorkerThread&) = delete;

  /// Runs the task once; the previous run must have been waited for.
  void start();
  /// Runs `once` instead of the task, for a one-off job; `once` must outlive the `wait`.
  void start(FunctionRef<void()> once);
  /// Blocks until the run started last is done; rethrows its exception (once). Returns at once
  /// when nothing runs.
  void wait();
  /// Blocks like `wait` but drops the run's error: for unwinding while another error is
  /// already on its way.
  void settle() noexcept;
  /// True when no run is in progress and no error waits to be rethrown.
  bool idle();

private:
  void loop();

  std::function<void()> task_;
  std::optional<FunctionRef<void()>> once_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::exception_ptr error_;
  bool busy_ = false;
  bool stop_ = false;
  std::thread thread_;  // last: starts after every other member is ready
};

}  // namespace evalt::detail
