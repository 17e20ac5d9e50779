#include "evalt/flow/sparse_flow.hpp"

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace evalt {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

/// One persistent thread that runs corner detection on request: no thread is started, and
/// nothing is allocated, per slice.
class SparseFlow::Worker {
public:
  explicit Worker(GradientScoredFast& detector) : detector_(detector), thread_([this] { run(); }) {}

  ~Worker() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }

  /// Starts detection of `image` into `corners`; both must stay untouched until `wait()`.
  void start(const cv::Mat& image, std::vector<cv::Point2f>& corners) {
    {
      std::lock_guard lock(mutex_);
      image_ = &image;
      corners_ = &corners;
      error_ = nullptr;
      busy_ = true;
    }
    wake_.notify_all();
  }

  /// Waits for the detection started last; returns its duration, ms. Rethrows its error.
  double wait() {
    std::unique_lock lock(mutex_);
    done_.wait(lock, [this] { return !busy_; });
    if (error_) std::rethrow_exception(error_);
    return detect_ms_;
  }

private:
  void run() {
    std::unique_lock lock(mutex_);
    for (;;) {
      wake_.wait(lock, [this] { return stop_ || busy_; });
      if (stop_) return;
      const cv::Mat* image = image_;
      std::vector<cv::Point2f>* corners = corners_;
      lock.unlock();
      const auto start = Clock::now();
      std::exception_ptr error;
      try {
        detector_.detect(*image, *corners);
      } catch (...) {
        error = std::current_exception();
      }
      const double ms = ms_since(start);
      lock.lock();
      detect_ms_ = ms;
      error_ = error;
      busy_ = false;
      done_.notify_all();
    }
  }

  GradientScoredFast& detector_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const cv::Mat* image_ = nullptr;
  std::vector<cv::Point2f>* corners_ = nullptr;
  std::exception_ptr error_;
  double detect_ms_ = 0;
  bool busy_ = false;
  bool stop_ = false;
  std::thread thread_;  // last: starts after every other member is ready
};

SparseFlow::SparseFlow(Config config)
    : config_(config), detector_(config.features), tracker_(config.tracker), filter_(config.filter) {
  if (config_.pipelined) worker_ = std::make_unique<Worker>(detector_);
}

SparseFlow::~SparseFlow() = default;

bool SparseFlow::process(const cv::Mat& edge_image, std::int64_t t_mid, FlowField& flow,
                         std::vector<std::uint32_t>& kept) {
  const auto start = Clock::now();
  timing_ = {};
  flow.clear();
  kept.clear();

  if (worker_) worker_->start(edge_image, current_corners_);

  auto t = Clock::now();
  tracker_.build_pyramid(edge_image, current_pyramid_);
  timing_.pyramid_ms = ms_since(t);

  const bool have_pair = has_previous_ && !previous_corners_.empty();
  if (have_pair) {
    t = Clock::now();
    tracker_.track(previous_pyramid_, current_pyramid_, previous_corners_, flow);
    flow.t_from = previous_t_;
    flow.t_to = t_mid;
    timing_.track_ms = ms_since(t);
    t = Clock::now();
    filter_.select(flow, kept);
    timing_.filter_ms = ms_since(t);
  }

  if (worker_) {
    timing_.detect_ms = worker_->wait();
  } else {
    t = Clock::now();
    detector_.detect(edge_image, current_corners_);
    timing_.detect_ms = ms_since(t);
  }

  std::swap(previous_pyramid_, current_pyramid_);
  std::swap(previous_corners_, current_corners_);
  previous_t_ = t_mid;
  has_previous_ = true;
  timing_.total_ms = ms_since(start);
  return have_pair;
}

}  // namespace evalt
