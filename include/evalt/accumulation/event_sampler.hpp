#pragma once
/// @file
/// Load shedding: which of a slice's events the edge image takes when the slice holds more
/// than the processor can afford.

#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "evalt/core/event.hpp"

namespace evalt {

/// EventSampler's parameters.
struct EventSamplerConfig {
  /// The most events one slice accumulates, a hard bound; 0: every event (no shedding).
  std::size_t max_events = 0;
  /// Consecutive events taken together, 1..4096: 4 fill one 64-byte cache line. Each run
  /// costs a few branches and often a cache miss, so longer runs cost less per event: at 2000
  /// MEPS with 200 000 events used, runs of 4 took a third of the time of single events and
  /// runs of 16 half that (bench/accumulation/load_shedding_bench.cpp). But consecutive events
  /// are neighbours, and 16 of them cover fewer places: on a densified mission at 160x120,
  /// half the events in runs of 16 gave 18.4 % MRE against 13.7 % in runs of 4.
  std::size_t run = 4;
  /// The share of `max_events` that the stride aims at, 0.1..1: the rest absorbs a slice that
  /// holds more events than the previous one's rate promised, before the stride must double.
  double target_fraction = 0.8;
  /// Each taken event adds w times the stride (at most 255) instead of w, so that the count
  /// image approximates the full slice's; see docs/performance.md for the measurement.
  bool scale_contribution = false;
};

/// A deterministic, evenly spread subset of each slice's events, taken as the slice arrives
/// in parts.
///
/// A slice is a sequence of events numbered from 0 across all its parts; the subset depends
/// only on those numbers, the events' timestamps and what `begin_slice` is told, never on
/// where the parts are cut, so the same stream gives the same subset whatever the batching or
/// the thread schedule.
///
/// The slice is cut into strata of `run * stride` events and one run of `run` events is taken
/// from each, at an offset within the stratum that a hash of the stratum's number chooses: a
/// stride through the whole slice, never its first N, and one that no periodic pattern in the
/// stream (a sensor's row-by-row readout) can alias with. The stride (a fraction, in 1/256ths)
/// is chosen at the slice's start from the events expected, so that the slice takes
/// `target_fraction` of `max_events`.
///
/// On course, the used count grows as the target's share of the window gone by (timed from
/// the slice's first event). When it strays from that course by more than the cap's spare
/// share (`max_events` minus the target), the stride is chosen anew: the events expected in
/// the rest of the window, at the rate measured since the last change, over what the budget
/// has left (up to the target, or half of what is left below the cap when already past it).
/// So a rate that jumps 100 times within a slice is met within a few runs and the rest of the
/// window is still sampled. The used count never exceeds `max_events`: a run is cut short at
/// the cap.
class EventSampler final {
public:
  using Config = EventSamplerConfig;
  /// The stride's unit: strides are kept in 1/256ths of an event.
  static constexpr std::uint64_t stride_unit = 256;

  /// Validates the config; throws `ConfigError` with the bad value.
  explicit EventSampler(Config config = {});

  /// Starts a slice of `window_us` expected to hold `expected_events` (0 or less: unknown,
  /// stride 1 until the schedule says otherwise).
  void begin_slice(double expected_events, std::int64_t window_us);

  /// Hands `take(EventView run, std::uint64_t stride)` each chosen run of `part`, the slice's
  /// next events (stride in `stride_unit`s). With `max_events` 0, all of `part` at stride 1.
  template <class Take>
  void select(EventView part, Take&& take);

  /// Changes the cap from the next slice on (0: every event).
  void set_max_events(std::size_t max_events) noexcept { config_.max_events = max_events; }

  /// The slice's events so far: taken, and handed to `select`.
  std::size_t used() const noexcept { return static_cast<std::size_t>(used_); }
  std::size_t seen() const noexcept { return static_cast<std::size_t>(seen_); }
  /// The stride now, in `stride_unit`s.
  std::uint64_t stride() const noexcept { return stride_; }
  const Config& config() const noexcept { return config_; }

private:
  bool next_run() noexcept;
  /// Asks the memory for the stratum `lookahead` strata ahead, when it lies in `part`: the
  /// strata's offsets vary, so the hardware's prefetchers do not see a stride to follow, and
  /// without this each run would wait for its own cache miss.
  void prefetch(EventView part, std::uint64_t begin) const noexcept {
    static constexpr std::uint64_t lookahead = 16;
    if (stride_ == stride_unit) return;
    const std::uint64_t ahead = (next_ + lookahead * config_.run * stride_) / stride_unit;
    if (ahead >= begin && ahead - begin < part.size()) __builtin_prefetch(part.data() + (ahead - begin));
  }
  void run_done(std::int64_t last_t) noexcept;

  Config config_;
  std::uint64_t cap_ = 0;     // this slice's `max_events`
  std::uint64_t target_ = 0;  // of it, what the stride aims at
  std::int64_t window_us_ = 0;
  double window_ = 0, course_per_us_ = 0, slack_ = 0;  // the course: the target's share of the time
  std::int64_t first_t_ = 0;                           // the slice's first event
  std::uint64_t seen_ = 0;                             // events of the slice handed to `select`
  std::uint64_t used_ = 0;                             // of those, taken
  std::uint64_t stride_ = stride_unit;
  std::uint64_t stratum_ = 0;       // the next stratum's number
  std::uint64_t next_ = 0;          // the next stratum's first event, in 1/256ths
  std::uint64_t run_end_ = 0;       // the current run: up to here (event numbers)
  std::uint64_t taken_ = 0;         // the current run: taken up to here
  std::uint64_t change_event_ = 0;  // where the stride last changed: the event number,
  std::int64_t change_t_ = 0;       // its time,
  std::uint64_t runs_since_ = 0;    // and the runs since
};

template <class Take>
void EventSampler::select(EventView part, Take&& take) {
  const std::uint64_t begin = seen_, end = seen_ + part.size();
  seen_ = end;
  if (cap_ == 0) {
    used_ += part.size();
    if (!part.empty()) take(part, stride_unit);
    return;
  }
  if (begin == 0 && !part.empty()) first_t_ = change_t_ = part.front().t;
  for (;;) {
    if (taken_ >= run_end_ && !next_run()) return;
    const std::uint64_t from = std::max(taken_, begin);
    if (from >= end) return;  // the run begins in a later part
    const std::uint64_t to = std::min(run_end_, end);
    prefetch(part, begin);
    take(part.subspan(static_cast<std::size_t>(from - begin), static_cast<std::size_t>(to - from)), stride_);
    used_ += to - from;
    taken_ = to;
    if (to == run_end_) run_done(part[static_cast<std::size_t>(to - 1 - begin)].t);
    if (to == end) return;  // the slice's next events are in the next part
  }
}

}  // namespace evalt
