#include "evalt/flow/flow_filter.hpp"

#include <gtest/gtest.h>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

FlowField field_of(std::initializer_list<float> dx, std::initializer_list<bool> tracked = {}) {
  FlowField f;
  auto t = tracked.begin();
  for (const float d : dx) {
    const bool ok = t == tracked.end() ? true : *t++;
    f.vectors.push_back({{100, 100}, {100 + d, 100}, 0.0f, ok});
  }
  return f;
}

std::vector<std::uint32_t> select(const FlowField& f, FlowFilterConfig c = {}) {
  FlowFilter filter(c);
  std::vector<std::uint32_t> kept;
  filter.select(f, kept);
  return kept;
}

TEST(FlowFilter, DropsLongVectorsThenIqrOutliers) {
  // Magnitudes 5,6,7,8,9,10,70,25: 70 > 60 goes first; of the seven left, Q1 = 6.5,
  // Q3 = 9.5 (type 7), IQR = 3, fences [2, 14]: 25 is out.
  const auto f = field_of({5, 6, -7, 8, 9, 10, 70, 25});
  EXPECT_EQ(select(f), (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5}));
}

TEST(FlowFilter, KeepsEverythingInsideTheFences) {
  const auto f = field_of({7, 7.5, 8, 6.5, 7.2});
  EXPECT_EQ(select(f), (std::vector<std::uint32_t>{0, 1, 2, 3, 4}));
}

TEST(FlowFilter, LowOutliersGoToo) {
  // 20 equal-ish vectors and one near zero (a feature stuck on a static blob).
  FlowField f = field_of({10, 10.2, 9.8, 10.1, 9.9, 10, 10.3, 9.7, 0.1});
  const auto kept = select(f);
  EXPECT_EQ(kept.size(), 8u);
  EXPECT_EQ(std::find(kept.begin(), kept.end(), 8u), kept.end());
}

TEST(FlowFilter, UntrackedNeverPass) {
  const auto f = field_of({5, 5, 5, 5, 5}, {true, false, true, true, true});
  EXPECT_EQ(select(f), (std::vector<std::uint32_t>{0, 2, 3, 4}));
}

TEST(FlowFilter, FewerThanFourSkipTheIqrStage) {
  // Three vectors, wildly different: only the magnitude cap applies.
  const auto f = field_of({1, 30, 59, 61});
  EXPECT_EQ(select(f), (std::vector<std::uint32_t>{0, 1, 2}));
  EXPECT_TRUE(select(field_of({})).empty());
}

TEST(FlowFilter, CapIsConfigurableAndInclusive) {
  const auto f = field_of({10, 20, 30});
  EXPECT_EQ(select(f, {.max_magnitude_px = 20}), (std::vector<std::uint32_t>{0, 1}));
}

TEST(FlowFilter, RejectsBadConfig) {
  EXPECT_THROW(FlowFilter({.max_magnitude_px = 0}), ConfigError);
  EXPECT_THROW(FlowFilter({.iqr_factor = -1}), ConfigError);
  EXPECT_THROW(FlowFilter({.min_vectors_for_iqr = 3}), ConfigError);
}

}  // namespace
}  // namespace evalt
