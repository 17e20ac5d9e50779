#include "evalt/evaluation/report.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "evalt/core/error.hpp"
#include "evalt/pipeline/pipeline_config.hpp"

namespace evalt {
namespace {

TraceRow row(std::int64_t t, std::optional<double> alt) {
  TraceRow r;
  r.t_us = t;
  r.window_ms = 20;
  r.events = 1000;
  r.altitude_m = alt;
  r.slack_ms = 1;
  return r;
}

TEST(Report, SaysHowMuchWasShed) {
  const std::vector<GroundTruthSample> truth = {{0, 10, ""}, {1'000'000, 10, ""}};
  std::vector<TraceRow> rows = {row(100'000, 10), row(120'000, 10), row(140'000, 10), row(160'000, 10)};
  for (TraceRow& r : rows) r.events_used = r.events;
  rows[1].events_used = 250;
  rows[3].events_used = 50;
  const Metrics m = evaluate(rows, truth, 1.0);
  EXPECT_EQ(m.events_used, 2300);
  EXPECT_EQ(m.slices_shed, 2);
  const auto j = nlohmann::ordered_json::parse(report_json(m));
  EXPECT_EQ(j["events_used"], 2300);
  EXPECT_EQ(j["slices_shed"], 2);
  EXPECT_NE(summary_text(m).find("shedding   2 of 4 slices shed; 57.5 % of the events used"), std::string::npos)
      << summary_text(m);
  EXPECT_EQ(j["slices_binned"], 0);
  EXPECT_EQ(summary_text(m).find("binning"), std::string::npos);
  Metrics binned = m;
  binned.slices_binned = 3;
  EXPECT_EQ(nlohmann::ordered_json::parse(report_json(binned))["slices_binned"], 3);
  EXPECT_NE(summary_text(binned).find("binning    3 of 4 slices' flow binned 2x2\n"), std::string::npos);
}

TEST(Report, HasEveryContractKeyInOrderAndNullWithoutEstimates) {
  const std::vector<GroundTruthSample> truth = {{0, 10, ""}, {1'000'000, 10, ""}};
  const std::string text = report_json(evaluate(std::vector<TraceRow>{row(500'000, std::nullopt)}, truth, 1.0));
  const auto j = nlohmann::ordered_json::parse(text);
  const char* keys[] = {
      "events_total",    "duration_s",     "slices",        "mean_meps",     "peak_meps",        "mre",
      "mae_m",           "rmse_m",         "p90_rel_error", "coverage",      "min_gt_m",         "realtime_fraction",
      "mean_process_ms", "fresh_fraction", "held_fraction", "within_2sigma", "mre_raw",          "coverage_raw",
      "filter_gain",     "events_used",    "slices_shed",   "slices_binned", "travel_direction", "gyro_bias",
      "per_phase",       "settings"};
  std::size_t i = 0;
  for (auto it = j.begin(); it != j.end(); ++it, ++i) {
    ASSERT_LT(i, std::size(keys));
    EXPECT_EQ(it.key(), keys[i]);
  }
  EXPECT_EQ(i, std::size(keys));
  EXPECT_TRUE(j["mre"].is_null());
  EXPECT_EQ(j["coverage"], 0.0);
  EXPECT_TRUE(j["within_2sigma"].is_null());
  EXPECT_TRUE(j["filter_gain"].is_null());
  EXPECT_TRUE(j["gyro_bias"].is_null());
  EXPECT_NE(summary_text(evaluate(std::vector<TraceRow>{row(500'000, std::nullopt)}, truth, 1.0))
                .find("accuracy   no estimate in 1 slices with truth"),
            std::string::npos);
}

TEST(Report, CountsFreshAndHeldSlicesTheSigmasCoverageAndTheFiltersGain) {
  const std::vector<GroundTruthSample> truth = {{0, 10, ""}, {1'000'000, 10, ""}};
  std::vector<TraceRow> trace(4);
  for (std::size_t i = 0; i < trace.size(); ++i) trace[i].t_us = 100'000 * static_cast<std::int64_t>(i + 1);
  // Output errors 0.5, 1, 1, none; raw errors 1, 2, none, none.
  trace[0].altitude_m = 10.5, trace[0].altitude_raw_m = 11.0, trace[0].altitude_sigma_m = 0.3;  // within 2 sigma
  trace[1].altitude_m = 9.0, trace[1].altitude_raw_m = 8.0, trace[1].altitude_sigma_m = 0.4;    // beyond
  trace[2].altitude_m = 11.0, trace[2].altitude_sigma_m = 1.0;
  trace[0].state = trace[1].state = AltitudeState::fresh;
  trace[2].state = AltitudeState::held;
  const Metrics m = evaluate(trace, truth, 1.0);
  EXPECT_DOUBLE_EQ(m.fresh_fraction, 0.5);
  EXPECT_DOUBLE_EQ(m.held_fraction, 0.25);
  EXPECT_DOUBLE_EQ(m.error.coverage, 0.75);
  ASSERT_TRUE(m.within_2sigma);
  EXPECT_DOUBLE_EQ(*m.within_2sigma, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(m.raw.mre, 0.15);
  ASSERT_TRUE(m.filter_gain);
  EXPECT_NEAR(*m.filter_gain, 0.15 - 2.5 / 30, 1e-12);
}

TEST(Report, GivesTheLearntGyroBiasInTheImusFrame) {
  Metrics m;
  m.gyro_bias = GyroBiasEstimate{{0.004, -0.002, 0.001}, {0.0005, 0.0006, 0.0007}, 7, 1};
  const auto j = nlohmann::json::parse(report_json(m));
  EXPECT_EQ(j["gyro_bias"]["rad_s"], nlohmann::json::parse("[0.004, -0.002, 0.001]"));
  EXPECT_EQ(j["gyro_bias"]["sigma_rad_s"], nlohmann::json::parse("[0.0005, 0.0006, 0.0007]"));
  EXPECT_EQ(j["gyro_bias"]["spans"], 7);
  EXPECT_EQ(j["gyro_bias"]["rejected_spans"], 1);
  // 0.004 rad/s is 0.229 deg/s.
  EXPECT_NE(summary_text(m).find("gyro bias  (0.229, -0.115, 0.057) +- (0.029, 0.034, 0.040) deg/s in the IMU frame, "
                                 "learnt over 7 spans (1 left out as outliers)\n"),
            std::string::npos)
      << summary_text(m);
  m.gyro_bias->rejected_spans = 0;
  EXPECT_NE(summary_text(m).find("learnt over 7 spans\n"), std::string::npos) << summary_text(m);
}

TEST(Report, PhaseNamesAreEscapedAndSettingsEmbedded) {
  const std::vector<GroundTruthSample> truth = {{0, 10, "a \"quoted\" \\ phase"},
                                                {1'000'000, 10, "a \"quoted\" \\ phase"}};
  PipelineConfig config;
  config.flow.tracker.window = {31, 31};
  const std::string text =
      report_json(evaluate(std::vector<TraceRow>{row(500'000, 11.0)}, truth, 1.0), settings_json(config));
  const auto j = nlohmann::json::parse(text);  // throws on anything but valid JSON
  EXPECT_DOUBLE_EQ(j["per_phase"]["a \"quoted\" \\ phase"]["mre"].get<double>(), 0.1);
  EXPECT_EQ(j["settings"]["lk_window"], 31);
  EXPECT_EQ(j["settings"]["binning"], 1);
  EXPECT_EQ(j["settings"]["derotation"], "spherical");
  EXPECT_THROW(report_json(Metrics{}, "[1, 2]"), ConfigError);
}

}  // namespace
}  // namespace evalt
