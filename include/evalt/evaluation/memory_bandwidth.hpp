#pragma once
/// @file
/// What main memory can feed the accumulation: a STREAM-like read of a buffer far larger than
/// the caches, on one or more threads, beside `evalt bench`'s pipeline figures.

#include <cstddef>

#include "evalt/core/event.hpp"

namespace evalt {

/// One read measurement.
struct MemoryReadRate {
  int threads = 1;
  double bytes_per_s = 0;  ///< all threads together, the best of the repeats
  /// The same as a rate of events, `sizeof(Event)` bytes each, millions per second: no
  /// accumulation that reads every event from memory can go faster.
  double meps() const noexcept { return bytes_per_s / static_cast<double>(sizeof(Event)) * 1e-6; }
};

/// Reads `bytes` (rounded down to whole 64-byte lines per thread) with `threads` threads, each a
/// contiguous share from start to end, as accumulation reads a batch; the buffer is written
/// once before timing so that every page is mapped. Best of `repeats`. Throws `ConfigError` for
/// threads outside 1..256, fewer than 1 MiB per thread, or repeats < 1.
MemoryReadRate measure_memory_read(int threads, std::size_t bytes = std::size_t{512} << 20, int repeats = 3);

}  // namespace evalt
