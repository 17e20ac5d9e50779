#include "evalt/evaluation/memory_bandwidth.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

TEST(MemoryRead, MeasuresARateOnEachThreadCountAndStatesItInEvents) {
  for (const int threads : {1, 2}) {
    const MemoryReadRate r = measure_memory_read(threads, std::size_t{8} << 20, 2);
    EXPECT_EQ(r.threads, threads);
    EXPECT_TRUE(std::isfinite(r.bytes_per_s));
    // Far slower than any cache and far faster than a disk: above 100 MB/s on any machine.
    EXPECT_GT(r.bytes_per_s, 1e8);
    EXPECT_DOUBLE_EQ(r.meps(), r.bytes_per_s / 16 * 1e-6);
  }
}

TEST(MemoryRead, RejectsDegenerateRequests) {
  EXPECT_THROW(measure_memory_read(0), ConfigError);
  EXPECT_THROW(measure_memory_read(257), ConfigError);
  EXPECT_THROW(measure_memory_read(2, std::size_t{1} << 20), ConfigError);  // half a MiB each
  EXPECT_THROW(measure_memory_read(1, std::size_t{8} << 20, 0), ConfigError);
}

}  // namespace
}  // namespace evalt
