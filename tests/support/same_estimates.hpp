#pragma once
// Two traces with the same estimates: every column but the timing ones, which differ from
// run to run.

#include <gtest/gtest.h>

#include <vector>

#include "evalt/evaluation/trace.hpp"

namespace evalt::test {

inline void expect_same_estimates(const std::vector<TraceRow>& a, const std::vector<TraceRow>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].t_us, b[i].t_us) << i;
    EXPECT_EQ(a[i].window_ms, b[i].window_ms) << i;
    EXPECT_EQ(a[i].events, b[i].events) << i;
    EXPECT_EQ(a[i].events_used, b[i].events_used) << i;
    EXPECT_EQ(a[i].features, b[i].features) << i;
    EXPECT_EQ(a[i].vectors, b[i].vectors) << i;
    EXPECT_EQ(a[i].altitude_raw_m, b[i].altitude_raw_m) << i;
    EXPECT_EQ(a[i].altitude_m, b[i].altitude_m) << i;
    EXPECT_EQ(a[i].gt_m, b[i].gt_m) << i;
    EXPECT_EQ(a[i].skip, b[i].skip) << i;
  }
}

}  // namespace evalt::test
