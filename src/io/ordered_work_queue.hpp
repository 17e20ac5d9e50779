#pragma once
// The decoding pool the event readers share: numbered jobs on the process's decoding threads,
// taken back in the order they were submitted, with a bounded number in flight.

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "evalt/core/error.hpp"

namespace evalt::io_detail {

/// Beyond this, more decoding threads than any machine evalt runs on has cores.
inline constexpr int max_io_threads = 64;

/// Throws `ConfigError` naming `who` unless 1 <= `io_threads` <= `max_io_threads`.
inline void check_io_threads(const std::string& who, int io_threads) {
  if (io_threads < 1 || io_threads > max_io_threads) {
    throw ConfigError(who + ": io_threads must be 1.." + std::to_string(max_io_threads) + ", got " +
                      std::to_string(io_threads));
  }
}

/// The decoding threads this process has started: a queue takes idle ones before it starts any.
std::size_t decoding_threads_started();

/// Runs jobs on decoding threads and on the caller's, and hands them back in submission order,
/// at most `depth` of them between `submit` and `take`: a reader decodes ahead of its consumer
/// in memory bounded by `depth` slots, whatever the file's size. While `take` waits, the caller
/// runs the jobs that no thread has started: it never sleeps while there is work, and a
/// machine busy with other programs costs it no thread wake-up per job.
///
/// The caller keeps each slot's input and output (an array of `depth` of them); a job is the
/// slot it works on. Slots are used in turn, so a slot handed back by `take` stays the caller's
/// until `submit` returns it again, `depth` submissions later.
class OrderedWorkQueue {
public:
  /// The job for `slot` (0 .. depth - 1), on a decoding thread or the caller's. The decoding
  /// threads outlive the queue: state a job keeps `thread_local` (buffers, codec contexts) is
  /// reused by every job and every later queue, so a file opened after another faults in no
  /// fresh pages.
  using Work = std::function<void(std::size_t slot)>;

  /// Runs on `threads` of the process's decoding threads (started where too few are idle);
  /// `depth` (at least `threads` + 1) jobs may be in flight.
  OrderedWorkQueue(std::size_t threads, std::size_t depth, Work work);
  /// Jobs not started never run; running ones finish; then the threads go back to the process.
  ~OrderedWorkQueue();
  OrderedWorkQueue(const OrderedWorkQueue&) = delete;
  OrderedWorkQueue& operator=(const OrderedWorkQueue&) = delete;

  std::size_t depth() const noexcept { return slots_.size(); }
  /// Jobs submitted and not yet taken back.
  std::size_t in_flight() const noexcept { return submitted_ - taken_; }
  bool full() const noexcept { return in_flight() == depth(); }

  /// The slot the next `submit` queues: the caller sets its input first.
  std::size_t next_slot() const noexcept { return submitted_ % depth(); }
  /// Queues the job of `next_slot()`. Precondition: `!full()`.
  void submit();
  /// Waits for the oldest job in flight and returns its slot; rethrows what the job threw.
  /// Precondition: `in_flight() > 0`.
  std::size_t take();
  /// Forgets the jobs in flight: those not started never run, and it returns once the running
  /// ones are done. The next submission goes to slot 0.
  void clear();

private:
  struct Slot {
    bool done = false;
    std::exception_ptr error;
  };
  void loop();
  void stop() noexcept;
  void run_next(std::unique_lock<std::mutex>& lock);  // the next job not started

  Work work_;
  std::vector<Slot> slots_;
  std::mutex mutex_;
  std::condition_variable wake_, finished_;
  std::size_t submitted_ = 0;              // written by the caller under mutex_, read by workers under it
  std::size_t taken_ = 0;                  // the caller's
  std::size_t started_ = 0, running_ = 0;  // under mutex_
  bool stop_ = false;
  std::size_t loops_ = 0;       // under mutex_: this queue's loops not yet returned from
  std::size_t generation_ = 0;  // the process's forks when it was made
};

}  // namespace evalt::io_detail
