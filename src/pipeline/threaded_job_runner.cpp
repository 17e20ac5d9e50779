#include "evalt/pipeline/threaded_job_runner.hpp"

#include "pipeline/worker_thread.hpp"

namespace evalt {

ThreadedJobRunner::ThreadedJobRunner() : worker_(std::make_unique<detail::WorkerThread>([] {})) {}

ThreadedJobRunner::~ThreadedJobRunner() = default;

void ThreadedJobRunner::run_both(FunctionRef<void()> beside, FunctionRef<void()> here) {
  worker_->start(beside);
  try {
    here();
  } catch (...) {
    worker_->settle();  // `beside` may refer to the caller's frame: let it finish first
    throw;
  }
  worker_->wait();
}

}  // namespace evalt
