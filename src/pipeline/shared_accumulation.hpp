#pragma once
// Internal to the pipeline's scheduler: one batch of events accumulated by two threads at once,
// each into its own edge image, so that neither writes what the other reads.

#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>

#include <opencv2/core/mat.hpp>

#include "evalt/accumulation/edge_accumulator.hpp"
#include "evalt/accumulation/event_time_image.hpp"
#include "evalt/core/event.hpp"

namespace evalt::detail {

/// The caller's thread accumulates a batch chunk by chunk, and the worker, whenever it is free
/// during the batch (idle when the batch begins, or done with the flow of the previous slice in
/// the middle of it), takes chunks from the same cursor into its own image. Count images add up,
/// saturation included, so the two images' sum does not depend on who took which chunk; so do
/// event time images (whole microseconds, summed exactly in integers).
class SharedAccumulation final {
public:
  /// 32 Ki events (512 KiB): long enough that taking one costs nothing, short enough that the
  /// caller's wait for the worker's last chunk at a batch's end stays near 0.1 ms.
  static constexpr std::size_t chunk_events = std::size_t{1} << 15;

  /// The caller's thread: accumulates `events` into `own` while a helping worker takes chunks
  /// into `helper` (both started by `accumulator.reset`), and returns once every chunk is done
  /// and the worker has let go of the batch. An error (an event outside the image) is the one of
  /// the earliest failing chunk, so it is the same error whoever took the chunks. With
  /// `own_times` and `helper_times` (both reset for the slice, or both null) each chunk's event
  /// times go beside its edges; `first_event` is the index of `events`' first in the slice.
  void accumulate(const EdgeAccumulator& accumulator, EventView events, cv::Mat& own, cv::Mat& helper,
                  EventTimeImage* own_times = nullptr, EventTimeImage* helper_times = nullptr,
                  std::uint64_t first_event = 0);

  /// The worker's thread: helps with the batch in progress, if any, until its chunks are all
  /// taken. Never throws (errors go to the caller). Returns at once when no batch is open.
  void help() noexcept;

private:
  struct Batch;
  std::atomic<Batch*> open_{nullptr};
  std::atomic<int> helping_{0};
};

}  // namespace evalt::detail
