#include "evalt/evaluation/metrics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "evalt/core/error.hpp"
#include "evalt/evaluation/plot.hpp"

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

TEST(Evaluation, ATruthOfZeroHasNoRelativeErrorEvenWithNoFloor) {
  const std::vector<GroundTruthSample> truth = {{0, 0, ""}, {1'000'000, 0, ""}, {2'000'000, 10, ""}};
  const std::vector<TraceRow> trace = {row(500'000, 0.0), row(2'000'000, 11.0)};
  const Metrics m = evaluate(trace, truth, 0.0);
  EXPECT_EQ(m.error.eligible, 1);
  EXPECT_DOUBLE_EQ(m.error.p90_rel_error, 0.1);
  EXPECT_DOUBLE_EQ(m.error.mre, 0.1);
}

TEST(Evaluation, TruthIsInterpolatedInsideItsSpanOnly) {
  const std::vector<GroundTruthSample> truth = {{1'000'000, 10, ""}, {2'000'000, 20, ""}};
  EXPECT_DOUBLE_EQ(*truth_at(truth, 1'500'000), 15.0);
  EXPECT_DOUBLE_EQ(*truth_at(truth, 2'000'000), 20.0);
  EXPECT_FALSE(truth_at(truth, 999'999).has_value());
  EXPECT_FALSE(truth_at(truth, 2'000'001).has_value());
  EXPECT_FALSE(truth_at({}, 0).has_value());
}

TEST(Evaluation, TheTruthCursorAnswersAsTheLookupsOverTheWholeLog) {
  // Irregular times, a repeated timestamp and phases that change between samples.
  const std::vector<GroundTruthSample> truth = {{1'000, 10, "a"}, {1'500, 12, "a"}, {1'500, 13, "b"},
                                                {4'000, 7, "b"},  {4'010, 8, ""},   {9'000, 2, "c"}};
  SampleViewSource<GroundTruthSample> source(truth);
  TruthCursor cursor(source);
  for (std::int64_t t = 0; t <= 10'000; t += 7) {
    const TruthCursor::Reading r = cursor.at(t);
    EXPECT_EQ(r.altitude, truth_at(truth, t)) << t;
    if (!r.altitude) continue;
    // The nearest sample's phase; on a tie the earlier one.
    const auto after = std::lower_bound(truth.begin(), truth.end(), t,
                                        [](const GroundTruthSample& g, std::int64_t v) { return g.t < v; });
    const GroundTruthSample& expected =
        after == truth.begin() || after->t - t < t - std::prev(after)->t ? *after : *std::prev(after);
    EXPECT_EQ(r.phase, expected.phase) << t;
  }
  EXPECT_THROW(cursor.at(5), ConfigError);
}

TEST(Evaluation, TheP90IsExactThenWithinItsBinOnLongFlights) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> error(-0.4, 0.4);
  for (const std::size_t n : {std::size_t{1000}, ErrorAccumulator::exact_p90_up_to + 1, std::size_t{300'000}}) {
    ErrorAccumulator acc;
    std::vector<double> rel;
    for (std::size_t i = 0; i < n; ++i) {
      const double truth = 10.0 + static_cast<double>(i % 7);
      const double estimate = truth * (1 + error(rng));
      acc.add(truth, estimate);
      rel.push_back(std::abs(estimate - truth) / truth);
    }
    acc.add(20.0, std::nullopt);
    std::sort(rel.begin(), rel.end());
    const double exact = rel[static_cast<std::size_t>(std::ceil(0.9 * static_cast<double>(n))) - 1];
    const ErrorMetrics m = acc.result();
    EXPECT_EQ(m.estimated, static_cast<std::int64_t>(n));
    EXPECT_EQ(m.eligible, static_cast<std::int64_t>(n) + 1);
    if (n <= ErrorAccumulator::exact_p90_up_to) {
      EXPECT_EQ(m.p90_rel_error, exact);
    } else {
      EXPECT_GE(m.p90_rel_error, exact * (1 - 5e-4));
      EXPECT_LE(m.p90_rel_error, exact * (1 + 5e-4));
    }
  }
}

TEST(Evaluation, PlotRowsStayBoundedAndKeepTheEnds) {
  for (const std::int64_t n : {5, 100, 101, 1'000, 100'003}) {
    PlotRows plot(100);
    for (std::int64_t i = 0; i < n; ++i) plot.add(row(i * 1'000, 1.0));
    const std::vector<TraceRow> rows = plot.rows();
    EXPECT_LE(rows.size(), 101u) << n;
    EXPECT_GE(rows.size(), std::min<std::size_t>(static_cast<std::size_t>(n), 50u)) << n;
    EXPECT_EQ(rows.front().t_us, 0);
    EXPECT_EQ(rows.back().t_us, (n - 1) * 1'000);
    // Evenly spaced but for the last.
    for (std::size_t i = 2; i + 1 < rows.size(); ++i) {
      EXPECT_EQ(rows[i].t_us - rows[i - 1].t_us, rows[1].t_us - rows[0].t_us) << n;
    }
  }
}

}  // namespace
}  // namespace evalt
