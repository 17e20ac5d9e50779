#include "pipeline/shared_accumulation.hpp"

#include <algorithm>
#include <limits>
#include <thread>

namespace evalt::detail {

struct SharedAccumulation::Batch {
  Batch(const EdgeAccumulator& a, EventView e, cv::Mat& helper, EventTimeImage* times, std::uint64_t first)
      : accumulator(a), events(e), helper_image(helper), helper_times(times), first_event(first) {}

  const EdgeAccumulator& accumulator;
  EventView events;
  cv::Mat& helper_image;
  EventTimeImage* helper_times;
  std::uint64_t first_event;  // events[0]'s index in the slice
  std::atomic<std::size_t> cursor{0};
  std::mutex failure_mutex;
  std::size_t failed_at = std::numeric_limits<std::size_t>::max();
  std::exception_ptr failure;

  /// Takes chunks until none is left; after a failure no new chunk is taken by anyone.
  void take(cv::Mat& image, EventTimeImage* times) noexcept {
    const std::size_t n = events.size();
    for (;;) {
      const std::size_t begin = cursor.fetch_add(chunk_events, std::memory_order_relaxed);
      if (begin >= n) return;
      try {
        accumulator.add(events.subspan(begin, std::min(chunk_events, n - begin)), image, times, first_event + begin);
      } catch (...) {
        const std::lock_guard lock(failure_mutex);
        if (begin < failed_at) {
          failed_at = begin;
          failure = std::current_exception();
        }
        cursor.store(n, std::memory_order_relaxed);
        return;
      }
    }
  }
};

void SharedAccumulation::accumulate(const EdgeAccumulator& accumulator, EventView events, cv::Mat& own, cv::Mat& helper,
                                    EventTimeImage* own_times, EventTimeImage* helper_times,
                                    std::uint64_t first_event) {
  Batch batch(accumulator, events, helper, helper_times, first_event);
  open_.store(&batch);
  batch.take(own, own_times);
  open_.store(nullptr);
  // The worker may still be on its last chunk (a tenth of a millisecond at most), or about to
  // find that the batch has closed; either way it is counted in `helping_` before it looks.
  while (helping_.load() != 0) std::this_thread::yield();
  if (batch.failure) std::rethrow_exception(batch.failure);
}

void SharedAccumulation::help() noexcept {
  Batch* const seen = open_.load();
  if (seen == nullptr) return;
  helping_.fetch_add(1);
  // Only a batch still open after this thread is counted can be touched: its caller waits for
  // the count before the batch goes (a later batch at the same address is open, so just as safe).
  if (open_.load() == seen) seen->take(seen->helper_image, seen->helper_times);
  helping_.fetch_sub(1);
}

}  // namespace evalt::detail
