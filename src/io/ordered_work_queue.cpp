#include "io/ordered_work_queue.hpp"

#include <algorithm>
#include <cerrno>
#include <deque>
#include <thread>
#include <utility>

#if defined(__unix__) || defined(__APPLE__)
#include <pthread.h>
#endif
#if defined(__linux__)
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

namespace evalt::io_detail {
namespace {

void lower_priority() noexcept {
#if defined(__linux__)
  // Decoding ahead is background work beside a pipeline whose threads are the critical path: on
  // a 2-core VM, `evalt run --threads 2 --io-threads 2` took 0.99-1.03 s over a 4 s flight at
  // 640x480 at the same priority, 0.92 s 10 steps lower (nice 5: 0.96-0.99, 19: 0.95-1.00). The
  // calling thread decodes whatever the workers have not started, so nothing starves.
  constexpr int nicer_by = 10;
  const auto tid = static_cast<id_t>(syscall(SYS_gettid));
  errno = 0;
  const int current = getpriority(PRIO_PROCESS, tid);
  if (errno == 0) setpriority(PRIO_PROCESS, tid, std::min(19, current + nicer_by));
#endif
}

/// The process's decoding threads, started on first need and kept. A reader's queue opened and
/// closed per file otherwise started threads whose fresh stacks, heaps and decoders faulted in
/// their pages every time: reading the bundled DAVIS346 file with 2 threads took 2.2 ms against
/// 1.0 on one (2-core VM), 115 000 page faults against 1 500 over the benchmark.
class DecodingThreads {
public:
  static DecodingThreads& instance() { return *current(); }

  /// Runs `work` on `n` threads, each on its own, at once: threads are started for those no idle
  /// one takes. Each calls `done` once its `work` has returned and the thread is idle again, so
  /// that whoever waits for `done` finds the threads free. When a start fails nothing runs, and
  /// the threads started stay idle.
  void run(std::size_t n, const std::function<void()>& work, const std::function<void()>& done) {
    {
      std::lock_guard lock(mutex_);
      while (idle_ < n) {
        std::thread(&DecodingThreads::serve, this).detach();
        ++idle_;
        ++started_;
      }
      const std::size_t before = queue_.size();
      try {
        for (std::size_t i = 0; i < n; ++i) queue_.push_back({work, done});
      } catch (...) {
        queue_.resize(before);  // a failed copy queues none
        throw;
      }
      idle_ -= n;
    }
    wake_.notify_all();
  }

  /// Counts the forks this process came from: a queue made before one waits for no loops in
  /// the child, where its threads do not exist.
  static std::size_t generation() noexcept { return generation_; }

  std::size_t started() {
    std::lock_guard lock(mutex_);
    return started_;
  }

private:
  // Never destroyed: a reader still open at exit (a static, a Python object) would otherwise
  // hold the exit up; the threads end with the process. A child of fork has none of them, so it
  // starts afresh (the parent's pool, its mutex perhaps held, is left as it is).
  static DecodingThreads*& current() {
    static DecodingThreads* threads = [] {
#if defined(__unix__) || defined(__APPLE__)
      pthread_atfork(nullptr, nullptr, [] {
        current() = new DecodingThreads;
        ++generation_;
      });
#endif
      return new DecodingThreads;
    }();
    return threads;
  }

  void serve() {
    lower_priority();
    std::unique_lock lock(mutex_);
    for (;;) {
      wake_.wait(lock, [&] { return !queue_.empty(); });
      const Task task = std::move(queue_.front());
      queue_.pop_front();
      lock.unlock();
      task.work();  // a queue's loop, which catches what its jobs throw
      lock.lock();
      ++idle_;
      lock.unlock();
      task.done();
      lock.lock();
    }
  }

  struct Task {
    std::function<void()> work, done;
  };
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Task> queue_;
  std::size_t idle_ = 0;  // threads neither running a task nor promised to a queued one
  std::size_t started_ = 0;
  static inline std::size_t generation_ = 0;  // written only in a fork's child, alone there
};

}  // namespace

std::size_t decoding_threads_started() { return DecodingThreads::instance().started(); }

OrderedWorkQueue::OrderedWorkQueue(std::size_t threads, std::size_t depth, Work work)
    : work_(std::move(work)),
      slots_(std::max(depth, threads + 1)),
      loops_(threads),
      generation_(DecodingThreads::generation()) {
  const auto loop_returned = [this] {
    std::lock_guard lock(mutex_);
    --loops_;
    finished_.notify_all();  // under the lock: the queue may be gone once it is released
  };
  try {
    DecodingThreads::instance().run(
        threads, [this] { loop(); }, loop_returned);
  } catch (...) {
    loops_ = 0;  // none was queued
    throw;
  }
}

OrderedWorkQueue::~OrderedWorkQueue() { stop(); }

void OrderedWorkQueue::stop() noexcept {
  std::unique_lock lock(mutex_);
  stop_ = true;
  wake_.notify_all();
  if (generation_ != DecodingThreads::generation()) return;  // a fork's child: no loop of ours runs
  finished_.wait(lock, [&] { return loops_ == 0; });
}

void OrderedWorkQueue::submit() {
  {
    std::lock_guard lock(mutex_);
    ++submitted_;
  }
  wake_.notify_one();
}

std::size_t OrderedWorkQueue::take() {
  const std::size_t slot = taken_ % depth();
  std::unique_lock lock(mutex_);
  while (!slots_[slot].done) {
    // Rather than wait for a thread to wake, the caller runs the next job none has started.
    if (started_ < submitted_) {
      run_next(lock);
    } else {
      finished_.wait(lock);
    }
  }
  slots_[slot].done = false;
  ++taken_;
  if (slots_[slot].error) std::rethrow_exception(std::exchange(slots_[slot].error, nullptr));
  return slot;
}

void OrderedWorkQueue::clear() {
  std::unique_lock lock(mutex_);
  started_ = submitted_;  // the jobs not started are never started
  finished_.wait(lock, [&] { return running_ == 0; });
  for (Slot& s : slots_) s = Slot{};
  submitted_ = taken_ = started_ = 0;
}

void OrderedWorkQueue::loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || started_ < submitted_; });
    if (stop_) return;
    run_next(lock);
  }
}

void OrderedWorkQueue::run_next(std::unique_lock<std::mutex>& lock) {
  const std::size_t slot = started_++ % depth();
  ++running_;
  lock.unlock();
  std::exception_ptr error;
  try {
    work_(slot);
  } catch (...) {
    error = std::current_exception();
  }
  lock.lock();
  slots_[slot] = Slot{true, error};
  --running_;
  finished_.notify_all();
}

}  // namespace evalt::io_detail
