#pragma once
/// @file
/// The flow stage: corners, pyramids, LK tracking and filtering, slice after slice
/// (thesis section 4.3, figure 4.11).

#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "evalt/features/gradient_scored_fast.hpp"
#include "evalt/flow/flow_filter.hpp"
#include "evalt/flow/pyr_lk.hpp"

namespace evalt {
namespace detail {
class WorkerThread;
}

/// SparseFlow's parameters: one block per stage, plus the schedule.
struct SparseFlowConfig {
  GradientScoredFastConfig features = {};
  PyrLKConfig tracker = {};
  FlowFilterConfig filter = {};
  /// Run corner detection on slice i in a second thread while slice i's pyramid is built and
  /// the corners of slice i-1 are tracked into it (the thesis' two-thread schedule, about
  /// 25 % faster on a Pi 5). The results are identical to the sequential run: both use the
  /// corners of slice i-1 for the pair (i-1, i); only the timing differs.
  bool pipelined = false;
};

/// Wall-clock time of each step of the last `process` call, milliseconds.
struct SparseFlowTiming {
  double detect_ms = 0;   ///< corner detection (in the worker thread when pipelined)
  double pyramid_ms = 0;  ///< pyramid of the current image
  double track_ms = 0;    ///< LK
  double filter_ms = 0;   ///< outlier rejection
  double total_ms = 0;    ///< the whole call
};

/// Turns consecutive edge images into filtered sparse flow.
///
/// For each slice i: the corners found on slice i-1 are tracked from slice i-1's pyramid into
/// slice i's, the result is filtered, and new corners are found on slice i for the next pair.
/// A slice without corners, or the first slice, yields an empty field (never the previous
/// slice's flow). Stages are the library's own types, so each can be used and tested alone.
class SparseFlow final {
public:
  using Config = SparseFlowConfig;

  /// Validates every block; throws `ConfigError` with the bad value. Starts the worker thread
  /// when pipelined.
  explicit SparseFlow(Config config = {});
  ~SparseFlow();
  SparseFlow(const SparseFlow&) = delete;
  SparseFlow& operator=(const SparseFlow&) = delete;

  /// Processes the edge image (CV_8UC1) of the slice with mid-time `t_mid` (microseconds).
  /// Replaces `flow` (every tracked feature, with the two mid-times) and `kept` (indices of the
  /// vectors that passed the filter). Returns false when there was nothing to track (first
  /// slice, or no corners on the previous one).
  bool process(const cv::Mat& edge_image, std::int64_t t_mid, FlowField& flow, std::vector<std::uint32_t>& kept);

  /// Forgets the previous slice (after a gap in the stream): the next call starts afresh.
  void reset() noexcept { has_previous_ = false; }

  /// Corners found on the last processed slice: the ones the next call will track.
  const std::vector<cv::Point2f>& corners() const noexcept { return previous_corners_; }
  const SparseFlowTiming& last_timing() const noexcept { return timing_; }
  const Config& config() const noexcept { return config_; }

private:
  Config config_;
  GradientScoredFast detector_;
  PyrLK tracker_;
  FlowFilter filter_;
  Pyramid previous_pyramid_, current_pyramid_;
  std::vector<cv::Point2f> previous_corners_, current_corners_;
  std::int64_t previous_t_ = 0;
  bool has_previous_ = false;
  SparseFlowTiming timing_;
  // pipelined: the detection thread and what it works on
  const cv::Mat* worker_image_ = nullptr;
  double worker_detect_ms_ = 0;
  std::unique_ptr<detail::WorkerThread> worker_;  // last: stopped before the rest goes
};

}  // namespace evalt
