#include "evalt/evaluation/memory_bandwidth.hpp"

#include <algorithm>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "evalt/core/error.hpp"
#include "evalt/core/stopwatch.hpp"

namespace evalt {
namespace {

/// Sums a share of 64-bit words in four independent lanes, so that the loop waits on memory
/// and not on one chain of additions; the sum is returned so the reads cannot be dropped.
std::uint64_t read_share(const std::uint64_t* begin, const std::uint64_t* end) noexcept {
  std::uint64_t a = 0, b = 0, c = 0, d = 0;
  for (const std::uint64_t* p = begin; p < end; p += 4) {
    a += p[0];
    b += p[1];
    c += p[2];
    d += p[3];
  }
  return a ^ b ^ c ^ d;
}

}  // namespace

MemoryReadRate measure_memory_read(int threads, std::size_t bytes, int repeats) {
  if (threads < 1 || threads > 256 || repeats < 1 ||
      bytes / static_cast<std::size_t>(threads) < (std::size_t{1} << 20)) {
    throw ConfigError("memory read: needs 1..256 threads, at least 1 MiB each and a repeat, got " +
                      std::to_string(threads) + " threads, " + std::to_string(bytes) + " bytes, " +
                      std::to_string(repeats) + " repeats");
  }
  constexpr std::size_t line_words = 64 / sizeof(std::uint64_t);
  const std::size_t share = bytes / sizeof(std::uint64_t) / static_cast<std::size_t>(threads) / line_words * line_words;
  std::vector<std::uint64_t> buffer(share * static_cast<std::size_t>(threads));
  for (std::size_t i = 0; i < buffer.size(); ++i) buffer[i] = i;
  std::vector<std::uint64_t> sums(static_cast<std::size_t>(threads));

  MemoryReadRate best{threads, 0};
  std::vector<std::thread> pool;
  for (int r = 0; r < repeats; ++r) {
    pool.clear();
    const Stopwatch watch;
    // Thread 0 is the caller, as in the pipeline's schedule.
    for (int k = 1; k < threads; ++k) {
      pool.emplace_back([&, k] {
        const std::uint64_t* from = buffer.data() + share * static_cast<std::size_t>(k);
        sums[static_cast<std::size_t>(k)] = read_share(from, from + share);
      });
    }
    sums[0] = read_share(buffer.data(), buffer.data() + share);
    for (std::thread& t : pool) t.join();
    const double seconds = watch.ms() * 1e-3;
    best.bytes_per_s = std::max(best.bytes_per_s, static_cast<double>(buffer.size() * sizeof(std::uint64_t)) / seconds);
  }
  // Keeps the sums observable (and the reads with them) without printing anything.
  volatile std::uint64_t sink = 0;
  for (const std::uint64_t s : sums) sink = sink ^ s;
  return best;
}

}  // namespace evalt
