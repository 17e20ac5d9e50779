#pragma once
/// @file
/// The automatic cap of load shedding (`accumulator.max_events_per_slice: auto`): the events
/// per slice that the measured cost leaves room for.

#include <array>
#include <cstddef>

namespace evalt {

/// ShedController's parameters.
struct ShedControllerConfig {
  /// The cap before any slice was timed, events. 200 000 kept every 10 ms window at 640x480 in
  /// real time at 2000 MEPS on one core of a 2-core x86-64 VM, and the MRE within 0.25 points of
  /// every event's on 24 densified flights; 2 000 000 had `evalt bench` spend its few slices at
  /// 2000 MEPS coming down from it.
  std::size_t initial_cap = 200'000;
  /// The cap never falls below this, events: an edge image needs some thousands of events
  /// for FAST to find corners, and a slice this small costs little.
  std::size_t min_cap = 20'000;
  /// Nor rises above this, events (1 << 40 is the sampler's own bound).
  std::size_t max_cap = std::size_t{1} << 40;
  /// The share of the window that a slice's processing may take, 0.01..1: the rest is the
  /// margin for the slices whose cost the last one did not predict.
  double target_load = 0.8;
  /// The most the cap rises per slice, as a factor, > 1: after a slice that a busy machine
  /// preempted, the cap comes back over a few slices rather than overshooting.
  double max_step = 2;
  /// The most it falls per slice, as a factor, > 1: an overload is met within a slice or two,
  /// since a late slice makes the lag that the next ones inherit.
  double max_fall = 10;
  /// The corner budget never falls below this: the direction of travel needs 8 vectors and
  /// the filter drops some.
  int min_corners = 30;
  /// With accumulation on the same thread, the flow's share of the target: when the flow alone
  /// takes more (a slow core, a large sensor), the corner budget falls, since tracking is the
  /// part of the flow that grows with the corners. The rest is left to accumulation.
  double flow_share = 0.6;
  /// Whether it may bin the flow's images 2x2 (`SparseFlowConfig::binning`): when the flow's
  /// fixed part (corner detection and the pyramids: what grows with the pixels, not with the
  /// corners) takes more than `bin_above_share` of the flow's budget, fewer corners cannot pay
  /// for it. It unbins when four times the binned fixed part would fit in that share: the part
  /// that does not shrink with the pixels makes that an overestimate, and so the margin
  /// against flapping.
  bool binning = true;
  double bin_above_share = 0.5;
  /// The fixed part judged is the lower median of the last this many slices' (1..16) since the
  /// start or the last switch, the first tracked one left out (its buffers are cold): a slice
  /// the machine preempted is no reason, but an overload from the start is met on the second
  /// tracked slice. After a switch it bins again only on a full window of slices, and unbins
  /// only after twice that: each switch costs a slice without flow and a cold one.
  int binning_slices = 5;
};

/// One slice's timing, as `SliceResult` reports it.
struct SliceCost {
  double window_ms = 0;      ///< the slice's window
  double accumulate_ms = 0;  ///< its accumulation: the part that scales with the events used
  double rest_ms = 0;        ///< the rest of its processing: per slice, not per event
  std::size_t events = 0;    ///< the slice's events
  std::size_t events_used = 0;
  double track_ms = 0;              ///< of `rest_ms`, LK: the part that scales with the corners
  std::size_t corners_tracked = 0;  ///< the corners LK tracked
};

/// Chooses the next slices' cap from the last slice's cost.
///
/// The cost per used event is the slice's accumulation time over its used events (the image's
/// clearing included, so it errs high on sparse slices). The cap is the number of events that
/// fits the window's `target_load` beside the per-slice rest, or beside nothing when the rest
/// runs on another thread (`overlapped`: accumulation beside flow). It rises by `max_step` and
/// falls by `max_fall` at most per slice and stays within twice the slice's events: a quiet stretch must not let it
/// grow far past what a burst would then need, and then lag the burst by many slices.
///
/// When the flow alone overruns its share of the window, events cannot pay for it: the
/// corner budget then falls to what fits, from the measured LK cost per corner beside the
/// flow's fixed part (detection, pyramids, derotation, estimation), with the same limits per
/// slice, and rises back to the detector's `max_corners` when there is room. When the fixed
/// part alone overruns, the flow's images are binned.
///
/// The decision depends on the machine's timing, so results with it vary from run to run.
class ShedController final {
public:
  using Config = ShedControllerConfig;

  /// Validates the config; throws `ConfigError` with the bad value. `max_corners`, the
  /// detector's own, is the corner budget's start and ceiling; a budget below `min_corners`
  /// never moves.
  explicit ShedController(Config config = {}, int max_corners = 150);

  /// The cap (and the corner budget) for the next slices after one that cost `cost`.
  std::size_t update(const SliceCost& cost, bool overlapped);

  /// The cap now.
  std::size_t cap() const noexcept { return cap_; }
  /// The most corners the next detections keep.
  int corner_budget() const noexcept { return corners_; }
  /// The flow's binning for the next slices: 1 or 2.
  int binning() const noexcept { return binning_; }
  const Config& config() const noexcept { return config_; }

private:
  void update_corners(const SliceCost& cost, bool overlapped);
  void update_binning(double fixed_ms, double limit_ms);

  Config config_;
  std::size_t cap_;
  int max_corners_, corners_;
  int binning_ = 1;
  std::array<double, 16> fixed_ms_{};  // the last slices' fixed parts, since the last switch
  int next_fixed_ = 0, held_ = 0, since_switch_ = 0;
  bool cold_ = true;       // the next tracked slice is the first at its size
  bool switched_ = false;  // it has switched once: no single slice decides any more
};

}  // namespace evalt
