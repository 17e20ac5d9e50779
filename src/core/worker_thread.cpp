#include "core/worker_thread.hpp"

#include <utility>

namespace evalt::detail {

WorkerThread::WorkerThread(std::function<void()> task) : task_(std::move(task)), thread_([this] { loop(); }) {}

WorkerThread::~WorkerThread() {
  {
    std::unique_lock lock(mutex_);
    done_.wait(lock, [this] { return !busy_; });
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void WorkerThread::start() {
  {
    std::lock_guard lock(mutex_);
    error_ = nullptr;
    busy_ = true;
  }
  wake_.notify_all();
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
    lock.unlock();
    std::exception_ptr error;
    try {
      task_();
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    error_ = error;
    busy_ = false;
    done_.notify_all();
  }
}

}  // namespace evalt::detail
