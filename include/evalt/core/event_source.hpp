#pragma once
/// @file
/// Where a stream of events comes from: a file reader, the simulator, a buffer in memory.
/// Consumers (the pipeline's drivers, `evalt run`, `evalt bench`) pull batches without caring
/// which.

#include <chrono>
#include <cstddef>
#include <string>

#include "evalt/core/event.hpp"

namespace evalt {

/// A stream of events pulled in batches, in time order across batches.
class EventSource {
public:
  virtual ~EventSource() = default;
  /// Replaces `batch` with the next events (possibly none: a simulator step without events);
  /// false, with `batch` empty, when the stream has ended. Throws `InputError` on bad input.
  virtual bool read(EventBuffer& batch) = 0;
};

/// A stream whose events arrive as they happen (a camera on the network): read with a
/// timeout, so that the reader can serve its other links while it waits.
class RealTimeEventSource : public EventSource {
public:
  /// Waits at most `timeout` for events: true with what came (possibly none in time), false,
  /// with `batch` empty, when the stream has ended. Throws `InputError` on bad input.
  virtual bool read_for(EventBuffer& batch, std::chrono::microseconds timeout) = 0;
  /// Names the stream in errors (its address).
  virtual std::string name() const = 0;
};

/// Hands out the events of a buffer the caller keeps alive, `batch_size` at a time.
class EventViewSource final : public EventSource {
public:
  explicit EventViewSource(EventView events, std::size_t batch_size = 65'536) noexcept
      : events_(events), batch_size_(batch_size > 0 ? batch_size : 1) {}

  bool read(EventBuffer& batch) override {
    batch.clear();
    if (next_ >= events_.size()) return false;
    const std::size_t n = events_.size() - next_ < batch_size_ ? events_.size() - next_ : batch_size_;
    batch.assign(events_.begin() + static_cast<std::ptrdiff_t>(next_),
                 events_.begin() + static_cast<std::ptrdiff_t>(next_ + n));
    next_ += n;
    return true;
  }

private:
  EventView events_;
  std::size_t batch_size_;
  std::size_t next_ = 0;
};

/// Every remaining event of `source` in one buffer (short streams: tests, benchmarks).
inline EventBuffer read_all(EventSource& source) {
  EventBuffer all, batch;
  while (source.read(batch)) all.insert(all.end(), batch.begin(), batch.end());
  return all;
}

}  // namespace evalt
