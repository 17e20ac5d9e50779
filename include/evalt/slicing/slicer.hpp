#pragma once
/// @file
/// Cuts an event stream into slices (thesis section 4.1).

#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core/types.hpp>

#include "evalt/core/event.hpp"
#include "evalt/core/function_ref.hpp"

namespace evalt {

/// A batch of consecutive events and the time interval it stands for.
/// @warning `events` is a view into the caller's batch or the Slicer's own buffer: it is valid
/// only during the callback that receives the slice. Copy what must outlive it.
struct Slice {
  std::int64_t t_begin = 0;  ///< microseconds, inclusive
  std::int64_t t_end = 0;    ///< microseconds, exclusive
  EventView events;          ///< ordered by non-decreasing t, all inside [t_begin, t_end)
  std::int64_t index = 0;    ///< 0-based position in the stream, empty slices included

  /// The slice's timestamp: the mid-time of its interval, microseconds.
  std::int64_t mid_time() const noexcept { return t_begin + (t_end - t_begin) / 2; }
  std::int64_t duration() const noexcept { return t_end - t_begin; }
};

/// How the Slicer decides where a slice ends; see Slicer.
enum class SliceMode { time_window, event_count, area_count };

/// Slicer's parameters (thesis section 4.1).
struct SlicerConfig {
  SliceMode mode = SliceMode::time_window;
  /// time_window: slice length, microseconds, 1 .. 10 s. The thesis uses 10-25 ms and
  /// starts its adaptive slicer at 20 ms.
  std::int64_t window_us = 20'000;
  /// time_window: begin of the first window, microseconds; earlier events are dropped.
  /// Unset: the first event's timestamp.
  std::optional<std::int64_t> start_time_us = std::nullopt;
  /// time_window: longest run of empty windows emitted one by one, >= 1.
  std::int64_t max_empty_slices = 1000;
  /// event_count: events per slice, >= 1.
  std::size_t event_count = 100'000;
  /// area_count: sensor size (width, height), pixels.
  cv::Size resolution{640, 480};
  /// area_count: block size (width, height), pixels (thesis: 20x20 on 640x480, a 32x24 grid).
  cv::Size block{20, 20};
  /// area_count: events in one block that cut a slice, >= 1 (thesis example: 1000).
  std::int32_t block_trigger = 1000;
};

/// Where `Slicer::push_parts` ends a slice: its interval and index, and how many events it
/// handed out for it.
struct SliceEnd {
  std::int64_t t_begin = 0;  ///< microseconds, inclusive
  std::int64_t t_end = 0;    ///< microseconds, exclusive
  std::int64_t index = 0;
  std::size_t events = 0;

  std::int64_t mid_time() const noexcept { return t_begin + (t_end - t_begin) / 2; }
  std::int64_t duration() const noexcept { return t_end - t_begin; }
};

/// Streaming slicer: push batches of any size, receive slices through a callback.
///
/// Slice boundaries depend only on the events, never on how they were batched. A slice's
/// events are handed out as a view into the pushed batch when the slice lies inside one batch
/// (no copy); only a slice that spans batches is gathered in an internal buffer, whose
/// capacity is kept, so after warm-up no slice allocates. A consumer that can take a slice in
/// pieces (the edge accumulator can) uses `push_parts` instead and nothing is ever copied.
///
/// Modes:
/// - `time_window`: consecutive windows `[t0 + k w, ...)`; every window is emitted, an empty one
///   as an empty slice, so downstream sees gaps. The window length can change between slices
///   (`set_window_us`, driven by the adaptive slicer). A silent gap longer than
///   `max_empty_slices` windows (a clock jump) is emitted as a single empty slice ending at the
///   next event, which then starts a new window.
/// - `event_count`: every `event_count` events; interval `[first t, last t + 1)`.
/// - `area_count`: the sensor is divided into blocks of `block` pixels; a slice is cut when
///   one block has received `block_trigger` events; counters restart with each slice.
///   Interval as in `event_count`. Events outside `resolution` throw `InputError`.
///
/// Timestamps must be non-decreasing. Across batches this is checked (throws `InputError`);
/// within a batch it is a debug assert (readers guarantee order).
class Slicer final {
public:
  using Mode = SliceMode;
  using Config = SlicerConfig;
  using Sink = FunctionRef<void(const Slice&)>;
  using PartSink = FunctionRef<void(EventView)>;
  using EndSink = FunctionRef<void(const SliceEnd&)>;

  /// Validates the config; throws `ConfigError` with the bad value.
  explicit Slicer(Config config = {});

  /// Consumes `batch`, calling `on_slice` for every slice completed by it, in order.
  /// A time window is complete when an event at or after its end arrives.
  void push(EventView batch, Sink on_slice);
  /// End of stream: emits the slice in progress if it holds events (a time window keeps its
  /// nominal end). Pushing may continue afterwards.
  void flush(Sink on_slice);

  /// The same slicing without gathering: the events of the slice in progress go to `on_part`
  /// as views into `batch` (valid during the call; never empty), in order, and once the slice
  /// is complete `on_end` receives its interval. Every part after an `on_end` belongs to the
  /// next slice. Boundaries are exactly those of `push`; do not mix the two forms on one Slicer.
  void push_parts(EventView batch, PartSink on_part, EndSink on_end);
  /// End of stream for `push_parts`, as `flush`.
  void flush_parts(EndSink on_end);

  /// Sets the window length for the next window to begin, microseconds. Called from inside
  /// the callback for slice i, it sets the length of slice i + 1.
  void set_window_us(std::int64_t window_us);
  std::int64_t window_us() const noexcept { return window_us_; }

  /// Events dropped because they came before `start_time_us`.
  std::int64_t events_dropped() const noexcept { return dropped_; }
  const Config& config() const noexcept { return config_; }

private:
  class Gather;
  class Forward;
  void check_order(EventView batch);
  template <class Out>
  void dispatch(EventView batch, Out& out);
  template <class Out>
  void push_time(EventView batch, Out& out);
  template <class Out>
  void push_count(EventView batch, Out& out);
  template <class Out>
  void push_area(EventView batch, Out& out);
  template <class Out>
  void part(EventView events, Out& out);
  template <class Out>
  void end(std::int64_t t_begin, std::int64_t t_end, Out& out);
  template <class Out>
  void flush_to(Out& out);

  Config config_;
  std::int64_t window_us_;
  bool started_ = false;
  std::int64_t t_begin_ = 0;  // time_window: the window in progress
  std::int64_t t_end_ = 0;
  std::int64_t index_ = 0;
  std::int64_t last_t_;
  std::int64_t dropped_ = 0;
  std::size_t in_progress_ = 0;  // events of the slice in progress so far
  std::int64_t first_t_ = 0;     // its first event's time
  EventBuffer pending_;          // push: events of the slice in progress that came in earlier batches
  // area_count
  int grid_cols_ = 0;
  std::vector<std::uint16_t> block_of_x_, block_of_y_;
  std::vector<std::int32_t> block_counts_;
};

}  // namespace evalt
