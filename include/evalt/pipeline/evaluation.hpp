#pragma once
/// @file
/// Altitude traces and their error against ground truth (the contract's trace CSV and report).

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "evalt/core/samples.hpp"
#include "evalt/pipeline/pipeline.hpp"

namespace evalt {

/// One row of the trace CSV:
/// `t_us,window_ms,events,features,vectors,altitude_raw_m,altitude_m,process_ms,slack_ms[,gt_m]`
/// followed by our own `skip` column (why no estimate was made).
struct TraceRow {
  std::int64_t t_us = 0;
  double window_ms = 0;
  std::int64_t events = 0;
  std::int64_t features = 0, vectors = 0;
  std::optional<double> altitude_raw_m, altitude_m;
  double process_ms = 0, slack_ms = 0;
  std::optional<double> gt_m;
  std::string skip;

  static TraceRow from(const SliceResult& r);
};

/// Error figures over one set of slices.
struct ErrorMetrics {
  double mre = 0, mae_m = 0, rmse_m = 0, p90_rel_error = 0;
  double coverage = 0;          ///< of the truth-eligible slices, the fraction with an estimate
  std::int64_t eligible = 0;    ///< slices with truth >= min_gt_m
  std::int64_t estimated = 0;   ///< of those, with an estimate
};

/// The report's figures (contract: report JSON keys).
struct Metrics {
  std::int64_t events_total = 0;
  double duration_s = 0;
  std::int64_t slices = 0;
  double mean_meps = 0, peak_meps = 0;
  ErrorMetrics error;
  double min_gt_m = 1.0;
  double realtime_fraction = 0;
  double mean_process_ms = 0;
  std::map<std::string, ErrorMetrics> per_phase;  ///< when the truth has a phase column
};

/// Ground truth interpolated linearly at `t` (truth timestamps + `offset_us`); nothing outside.
std::optional<double> truth_at(std::span<const GroundTruthSample> truth, std::int64_t t, std::int64_t offset_us = 0);

/// Computes the metrics. MRE and friends use `altitude_m` (the filtered output) against the
/// truth interpolated at `t_us`, over the slices whose truth is >= `min_gt_m`.
Metrics evaluate(std::span<const TraceRow> trace, std::span<const GroundTruthSample> truth, double min_gt_m,
                 std::int64_t offset_us = 0);

void write_trace_csv(const std::filesystem::path& path, std::span<const TraceRow> trace, bool with_truth);
/// Reads a trace CSV (the contract's columns, found by name). Throws `InputError`.
std::vector<TraceRow> read_trace_csv(const std::filesystem::path& path);

/// The report JSON (contract keys, then `per_phase` and `settings` objects).
std::string report_json(const Metrics& m, const std::string& settings_json = "{}");
/// A one-screen summary.
std::string summary_text(const Metrics& m);

/// Draws the altitude (raw, filtered, truth), the window and the slack over time into a PNG
/// (thesis figures 4.21 and 5.12). Throws `InputError` when the file cannot be written.
void write_altitude_plot(const std::filesystem::path& path, std::span<const TraceRow> trace,
                         std::span<const GroundTruthSample> truth, std::int64_t offset_us, const std::string& title);

}  // namespace evalt
