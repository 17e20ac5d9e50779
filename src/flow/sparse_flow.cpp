#include "evalt/flow/sparse_flow.hpp"

#include <chrono>

#include "core/worker_thread.hpp"

namespace evalt {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

SparseFlow::SparseFlow(Config config)
    : config_(config), detector_(config.features), tracker_(config.tracker), filter_(config.filter) {
  if (config_.pipelined) {
    worker_ = std::make_unique<detail::WorkerThread>([this] {
      const auto start = Clock::now();
      detector_.detect(*worker_image_, current_corners_);
      worker_detect_ms_ = ms_since(start);
    });
  }
}

SparseFlow::~SparseFlow() = default;

bool SparseFlow::process(const cv::Mat& edge_image, std::int64_t t_mid, FlowField& flow,
                         std::vector<std::uint32_t>& kept) {
  const auto start = Clock::now();
  timing_ = {};
  flow.clear();
  kept.clear();

  if (worker_) {
    worker_image_ = &edge_image;
    worker_->start();
  }

  auto t = Clock::now();
  const bool have_pair = has_previous_ && !previous_corners_.empty();
  try {
    tracker_.build_pyramid(edge_image, current_pyramid_);
    timing_.pyramid_ms = ms_since(t);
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
  } catch (...) {
    // The detection thread still writes current_corners_: let it finish before unwinding (the
    // tracking error is the one to report).
    if (worker_) worker_->settle();
    throw;
  }

  if (worker_) {
    worker_->wait();
    timing_.detect_ms = worker_detect_ms_;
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
