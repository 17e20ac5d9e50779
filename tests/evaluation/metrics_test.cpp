#include "evalt/evaluation/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace evalt {
namespace {

TraceRow row(std::int64_t t, std::optional<double> alt, double slack = 5, std::int64_t events = 1000) {
  TraceRow r;
  r.t_us = t;
  r.window_ms = 20;
  r.events = events;
  r.altitude_m = alt;
  r.altitude_raw_m = alt;
  r.process_ms = 20 - slack;
  r.slack_ms = slack;
  return r;
}

TEST(Evaluation, HandComputedMetrics) {
  // Truth 10 m falling linearly to 0 m over 1 s; phases by time.
  const std::vector<GroundTruthSample> truth = {{0, 10, "descent"}, {500'000, 5, "descent"}, {1'000'000, 0, "landing"}};
  const std::vector<TraceRow> trace = {
      row(100'000, 9.9),           // truth 9 -> rel 0.1
      row(250'000, 7.5 * 0.8),     // truth 7.5 -> rel 0.2
      row(500'000, std::nullopt),  // truth 5: no estimate (coverage)
      row(800'000, 2.0, -1),       // truth 2: rel 0, late slice
      row(950'000, 3.0),           // truth 0.5 < min_gt: not counted
  };
  const Metrics m = evaluate(trace, truth, 1.0);
  EXPECT_EQ(m.slices, 5);
  EXPECT_EQ(m.events_total, 5000);
  EXPECT_EQ(m.error.eligible, 4);
  EXPECT_EQ(m.error.estimated, 3);
  EXPECT_DOUBLE_EQ(m.error.coverage, 0.75);
  EXPECT_NEAR(m.error.mre, (0.1 + 0.2 + 0.0) / 3, 1e-12);
  EXPECT_NEAR(m.error.mae_m, (0.9 + 1.5 + 0.0) / 3, 1e-12);
  EXPECT_NEAR(m.error.rmse_m, std::sqrt((0.81 + 2.25) / 3), 1e-12);
  EXPECT_NEAR(m.error.p90_rel_error, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(m.realtime_fraction, 0.8);
  EXPECT_NEAR(m.peak_meps, 1000 / 20e3, 1e-12);
  EXPECT_NEAR(m.duration_s, 0.85 + 0.02, 1e-12);
  ASSERT_EQ(m.per_phase.count("descent"), 1u);
  EXPECT_EQ(m.per_phase.at("descent").eligible, 3);
  EXPECT_EQ(m.per_phase.at("landing").eligible, 1);
  // A lower floor counts the last slice too.
  EXPECT_EQ(evaluate(trace, truth, 0.2).error.eligible, 5);
}

TEST(Evaluation, TruthIsInterpolatedInsideItsSpanOnly) {
  const std::vector<GroundTruthSample> truth = {{1'000'000, 10, ""}, {2'000'000, 20, ""}};
  EXPECT_DOUBLE_EQ(*truth_at(truth, 1'500'000), 15.0);
  EXPECT_DOUBLE_EQ(*truth_at(truth, 2'000'000), 20.0);
  EXPECT_FALSE(truth_at(truth, 999'999).has_value());
  EXPECT_FALSE(truth_at(truth, 2'000'001).has_value());
  EXPECT_FALSE(truth_at({}, 0).has_value());
}

}  // namespace
}  // namespace evalt
