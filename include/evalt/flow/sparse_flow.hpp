#pragma once
/// @file
/// The flow stage: corners, pyramids, LK tracking and filtering, slice after slice
/// (thesis section 4.3, figure 4.11).

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "evalt/accumulation/event_time_image.hpp"
#include "evalt/core/job_runner.hpp"
#include "evalt/features/gradient_scored_fast.hpp"
#include "evalt/flow/flow_filter.hpp"
#include "evalt/flow/pyr_lk.hpp"

namespace evalt {

/// SparseFlow's parameters: one block per stage.
struct SparseFlowConfig {
  GradientScoredFastConfig features = {};
  PyrLKConfig tracker = {};
  FlowFilterConfig filter = {};
  /// 1, or 2: corners and LK on the edge image binned 2x2, each binned pixel the four's
  /// contributions summed (as if their events had fallen on one pixel), saturating. The vectors
  /// come back in the sensor's pixels. A quarter of the pixels for FAST and the pyramids, at a
  /// sensor of a quarter the pixels' precision: what a slow core or a large sensor can afford.
  int binning = 1;
  /// The edge image's empty value, which binning keeps: 0, or the polarity encoding's
  /// `neutral` (the pipeline sets it from the accumulator's encoding).
  int background = 0;
  /// With the slices' event times (`process`'s `event_times`): each tracked vector rescaled
  /// from the interval between the mean event times about its two ends to the one between the
  /// slices' mid-times (see `rescale_to_mid_times`). Ours, not the thesis'.
  bool local_event_times = true;
  /// The fewest events about an end (in LK's window about it, widened to whole cells) whose
  /// mean time counts, >= 1 (those that kept their times); with fewer the vector stays as tracked.
  int min_local_events = 5;
  /// The pipeline keeps about this many event times a pixel in a slice, >= 0: one event in k,
  /// k the last slice's events over this many a pixel, rounded down (0: every event). On a
  /// busy sensor the times' add costs as much as the edge image's, and a patch's mean time
  /// needs few: 4 a pixel is over 2,000 about each end of a vector. Every event's is kept below
  /// 8 a pixel (246 MEPS at 640x480 in 10 ms slices). On seven dense simulated flights
  /// (`data/studies/dense.yaml`), 4 moved no MRE by over 0.02 points, 1 by 0.03; 0.25 raised
  /// the raw median from 1.46 to 1.80 %.
  double event_times_per_pixel = 4;
};

/// `image` (CV_8UC1) binned 2x2 into `binned` (its size halved, rounded down): each output
/// pixel is `background` plus the four inputs' differences from it, clamped to 0..255. A
/// trailing odd row or column is left out.
void bin_edge_image(const cv::Mat& image, cv::Mat& binned, int background = 0);

/// LK measures the motion between when the events about a vector's two ends were seen, which
/// need not be the two slices' mid-times (see `EventTimeImage`). Each tracked vector of `flow`
/// is scaled about its start by the mid-times' interval over that one: the mean event time
/// within `radius` pixels of its end in `to` (by cells) minus that about its start in `from`.
/// A vector with fewer than `min_events` about either end, or whose ends' times are not at
/// least 0.3 of the interval apart (too few or too early events to judge by), stays as
/// tracked, and so does one that the scale would take out of the image; the scale is held to
/// 0.5..2. Assumes the image motion steady over the two slices.
void rescale_to_mid_times(FlowField& flow, const EventTimeImage& from, const EventTimeImage& to, int radius,
                          int min_events);

/// Wall-clock time of each step of the last `process` call, milliseconds.
struct SparseFlowTiming {
  double detect_ms = 0;   ///< corner detection (on the runner's other thread, when it has one)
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
///
/// Corner detection on slice i and the tracking of slice i-1's corners into slice i touch
/// disjoint state, so `process` hands both to a `JobRunner`: the thesis' two-thread schedule
/// (FAST beside LK, about 25 % faster on a Pi 5) is a runner with a thread, supplied by the
/// pipeline's scheduler; this type itself stays synchronous. Results are identical whatever
/// the runner: both schedules track slice i-1's corners for the pair (i-1, i).
class SparseFlow final {
public:
  using Config = SparseFlowConfig;

  /// Validates every block; throws `ConfigError` with the bad value.
  explicit SparseFlow(Config config = {});

  /// Processes the edge image (CV_8UC1) of the slice with mid-time `t_mid` (microseconds).
  /// Replaces `flow` (every tracked feature, with the two mid-times) and `kept` (indices of the
  /// vectors that passed the filter). Returns false when there was nothing to track (first
  /// slice, or no corners on the previous one). Detection runs as `runner`'s `beside` job
  /// (default: sequentially, after the tracking).
  /// `event_times`, the slice's (or null): with `local_event_times`, and the previous slice's
  /// given too, the vectors are rescaled by them before the filter. The call keeps them for
  /// the next one by swapping buffers: `event_times` comes back holding the previous slice's,
  /// for the caller to reuse.
  bool process(const cv::Mat& edge_image, std::int64_t t_mid, FlowField& flow, std::vector<std::uint32_t>& kept,
               JobRunner* runner = nullptr, EventTimeImage* event_times = nullptr);

  /// Finds at most `n` corners from the next call on (see `GradientScoredFast::set_corner_budget`).
  void set_corner_budget(int n) noexcept { detector_.set_corner_budget(n); }
  int corner_budget() const noexcept { return detector_.corner_budget(); }

  /// Forgets the previous slice (after a gap in the stream): the next call starts afresh.
  void reset() noexcept { has_previous_ = false; }

  /// Bins the next calls' images by `factor` (1 or 2; see `SparseFlowConfig::binning`). A
  /// change starts afresh: the previous slice's corners and pyramid were at the other size.
  void set_binning(int factor);
  int binning() const noexcept { return binning_; }

  /// Corners found on the last processed slice: the ones the next call will track (in the
  /// binned image's pixels when binned).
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
  EventTimeImage previous_times_;  // empty when the previous slice came without them
  std::int64_t previous_t_ = 0;
  bool has_previous_ = false;
  int binning_ = 1;
  cv::Mat binned_;
  SparseFlowTiming timing_;
};

}  // namespace evalt
