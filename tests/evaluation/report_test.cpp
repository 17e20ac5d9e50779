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

TEST(Report, HasEveryContractKeyInOrderAndNullWithoutEstimates) {
  const std::vector<GroundTruthSample> truth = {{0, 10, ""}, {1'000'000, 10, ""}};
  const std::string text = report_json(evaluate(std::vector<TraceRow>{row(500'000, std::nullopt)}, truth, 1.0));
  const auto j = nlohmann::ordered_json::parse(text);
  const char* keys[] = {"events_total",    "duration_s", "slices",        "mean_meps", "peak_meps", "mre",
                        "mae_m",           "rmse_m",     "p90_rel_error", "coverage",  "min_gt_m",  "realtime_fraction",
                        "mean_process_ms", "per_phase",  "settings"};
  std::size_t i = 0;
  for (auto it = j.begin(); it != j.end(); ++it, ++i) {
    ASSERT_LT(i, std::size(keys));
    EXPECT_EQ(it.key(), keys[i]);
  }
  EXPECT_EQ(i, std::size(keys));
  EXPECT_TRUE(j["mre"].is_null());
  EXPECT_EQ(j["coverage"], 0.0);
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
  EXPECT_EQ(j["settings"]["derotation"], "spherical");
  EXPECT_THROW(report_json(Metrics{}, "[1, 2]"), ConfigError);
}

}  // namespace
}  // namespace evalt
