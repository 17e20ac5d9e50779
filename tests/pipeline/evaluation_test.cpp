#include "evalt/pipeline/evaluation.hpp"

#include <gtest/gtest.h>

#include "evalt/core/error.hpp"
#include "test_util.hpp"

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
      row(100'000, 9.9),            // truth 9 -> rel 0.1
      row(250'000, 7.5 * 0.8),      // truth 7.5 -> rel 0.2
      row(500'000, std::nullopt),   // truth 5: no estimate (coverage)
      row(800'000, 2.0, -1),        // truth 2: rel 0, late slice
      row(950'000, 3.0),            // truth 0.5 < min_gt: not counted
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

TEST(Evaluation, TimeOffsetShiftsTheTruth) {
  const std::vector<GroundTruthSample> truth = {{0, 10, ""}, {1'000'000, 20, ""}};
  EXPECT_DOUBLE_EQ(*truth_at(truth, 1'500'000, 1'000'000), 15.0);
  EXPECT_FALSE(truth_at(truth, 1'500'000, 0).has_value());
}

TEST(Evaluation, TraceRoundTripsThroughCsv) {
  test::TempDir dir;
  std::vector<TraceRow> trace = {row(1000, 12.5), row(2000, std::nullopt)};
  trace[1].skip = "no vectors";
  trace[0].gt_m = 12.0;
  write_trace_csv(dir / "t.csv", trace, true);
  const std::string text = test::read_text(dir / "t.csv");
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "t_us,window_ms,events,features,vectors,altitude_raw_m,altitude_m,process_ms,slack_ms,gt_m,skip");
  const auto back = read_trace_csv(dir / "t.csv");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].t_us, 1000);
  EXPECT_EQ(back[0].altitude_m, 12.5);
  EXPECT_FALSE(back[1].altitude_m.has_value());
  EXPECT_THROW(read_trace_csv(dir.write("bad.csv", "t_us,window_ms\n1,2\n")), InputError);
}

TEST(Evaluation, ReportHasEveryContractKey) {
  const std::string j = report_json(evaluate(std::vector<TraceRow>{row(0, 1.0)}, std::vector<GroundTruthSample>{}, 1.0));
  for (const char* k : {"events_total", "duration_s", "slices", "mean_meps", "peak_meps", "mre", "mae_m", "rmse_m",
                        "p90_rel_error", "coverage", "min_gt_m", "realtime_fraction", "mean_process_ms"}) {
    EXPECT_NE(j.find(std::string("\"") + k + "\": "), std::string::npos) << k;
  }
}

}  // namespace
}  // namespace evalt
