#include "pipeline/worker_thread.hpp"

#include <utility>

namespace evalt::detail {

WorkerThread::WorkerThread(std::function<void()> task) : task_(std::move(task)), thread_([this] { loop(); }) {}

WorkerThread::~WorkerThread() {
  settle();
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void WorkerThread::start() {
  {
    std::lock_guard lock(mutex_);
    once_.reset();
    busy_ = true;
  }
  wake_.notify_all();
}

void WorkerThread::start(FunctionRef<void()> once) {
  {
    std::lock_guard lock(mutex_);
    once_ = once;
    busy_ = true;
  }
  wake_.notify_all();
}

void WorkerThread::settle() noexcept {
  std::unique_lock lock(mutex_);
  done_.wait(lock, [this] { return !busy_; });
  error_ = nullptr;
}

bool WorkerThread::idle() {
  std::lock_guard lock(mutex_);
  return !busy_ && !error_;
}

void WorkerThread::wait() {
  std::unique_lock lock(mutex_);
  done_.wait(lock, [this] { return !busy_; });
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void WorkerThread::loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || busy_; });
    if (stop_) return;
    const std::optional<FunctionRef<void()>> once = once_;
    lock.unlock();
    std::exception_ptr error;
    try {
      if (once) {
        (*once)();
      } else {
        task_();
      }
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    if (error && !error_) error_ = error;  // the first error is the one to report
    once_.reset();                         // its callable lives only until `wait`
    busy_ = false;
    done_.notify_all();
  }
}

}  // namespace evalt::detail
