#include "io/ordered_work_queue.hpp"

#include <algorithm>
#include <cerrno>
#include <utility>

#if defined(__linux__)
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

namespace evalt::io_detail {

OrderedWorkQueue::OrderedWorkQueue(std::size_t threads, std::size_t depth, Work work)
    : work_(std::move(work)), slots_(std::max(depth, threads + 1)) {
  threads_.reserve(threads);
  try {
    for (std::size_t i = 0; i < threads; ++i) threads_.emplace_back([this, i] { loop(i); });
  } catch (...) {
    stop();  // no thread outlives a queue that failed to start
    throw;
  }
}

OrderedWorkQueue::~OrderedWorkQueue() { stop(); }

void OrderedWorkQueue::lower_priority() noexcept {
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

void OrderedWorkQueue::stop() noexcept {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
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
      run_next(lock, threads_.size());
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

void OrderedWorkQueue::loop(std::size_t worker) {
  lower_priority();
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || started_ < submitted_; });
    if (stop_) return;
    run_next(lock, worker);
  }
}

void OrderedWorkQueue::run_next(std::unique_lock<std::mutex>& lock, std::size_t worker) {
  const std::size_t slot = started_++ % depth();
  ++running_;
  lock.unlock();
  std::exception_ptr error;
  try {
    work_(slot, worker);
  } catch (...) {
    error = std::current_exception();
  }
  lock.lock();
  slots_[slot] = Slot{true, error};
  --running_;
  finished_.notify_all();
}

}  // namespace evalt::io_detail
