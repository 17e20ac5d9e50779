#include "evalt/flow/sparse_flow.hpp"

#include "evalt/core/stopwatch.hpp"

namespace evalt {

SparseFlow::SparseFlow(Config config)
    : config_(config), detector_(config.features), tracker_(config.tracker), filter_(config.filter) {}

bool SparseFlow::process(const cv::Mat& edge_image, std::int64_t t_mid, FlowField& flow,
                         std::vector<std::uint32_t>& kept, JobRunner* runner) {
  const Stopwatch total;
  timing_ = {};
  flow.clear();
  kept.clear();

  const bool have_pair = has_previous_ && !previous_corners_.empty();
  // The two jobs share nothing mutable: detection writes only current_corners_ and its time.
  const auto detect = [&] {
    const Stopwatch watch;
    detector_.detect(edge_image, current_corners_);
    timing_.detect_ms = watch.ms();
  };
  const auto track = [&] {
    Stopwatch watch;
    tracker_.build_pyramid(edge_image, current_pyramid_);
    timing_.pyramid_ms = watch.restart();
    if (!have_pair) return;
    tracker_.track(previous_pyramid_, current_pyramid_, previous_corners_, flow);
    flow.t_from = previous_t_;
    flow.t_to = t_mid;
    timing_.track_ms = watch.restart();
    filter_.select(flow, kept);
    timing_.filter_ms = watch.ms();
  };
  if (runner != nullptr) {
    runner->run_both(detect, track);
  } else {
    track();
    detect();
  }

  std::swap(previous_pyramid_, current_pyramid_);
  std::swap(previous_corners_, current_corners_);
  previous_t_ = t_mid;
  has_previous_ = true;
  timing_.total_ms = total.ms();
  return have_pair;
}

}  // namespace evalt
