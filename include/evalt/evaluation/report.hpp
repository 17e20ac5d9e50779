#pragma once
/// @file
/// The report of a run: the JSON file (`evalt run --report`) and the summary printed on stdout.

#include <string>

#include "evalt/evaluation/metrics.hpp"

namespace evalt {

/// The report JSON: the file contract's keys (`events_total, duration_s, slices, mean_meps,
/// peak_meps, mre, mae_m, rmse_m, p90_rel_error, coverage, min_gt_m, realtime_fraction,
/// mean_process_ms`; error figures null without an estimate), then `per_phase` (an object per
/// phase with `mre, mae_m, coverage, slices`) and `settings` (`settings_json`, a JSON object
/// as text, for example `evalt::settings_json(config)`). Throws `ConfigError` when
/// `settings_json` is not a JSON object.
std::string report_json(const Metrics& metrics, const std::string& settings_json = "{}");

/// A one-screen summary for people.
std::string summary_text(const Metrics& metrics);

}  // namespace evalt
