#pragma once
/// @file
/// The error of an altitude trace against ground truth: the report's figures.

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>

#include "evalt/core/samples.hpp"
#include "evalt/evaluation/trace.hpp"

namespace evalt {

/// Error figures over one set of slices.
struct ErrorMetrics {
  double mre = 0;  ///< mean of |h_est - h_true| / h_true over the estimates
  double mae_m = 0, rmse_m = 0;
  double p90_rel_error = 0;    ///< 90th percentile of the relative error
  double coverage = 0;         ///< of the truth-eligible slices, the fraction with an estimate
  std::int64_t eligible = 0;   ///< slices with truth >= min_gt_m
  std::int64_t estimated = 0;  ///< of those, with an estimate
};

/// The report's figures (the file contract's report keys).
struct Metrics {
  std::int64_t events_total = 0;
  double duration_s = 0;
  std::int64_t slices = 0;
  double mean_meps = 0, peak_meps = 0;
  ErrorMetrics error;
  double min_gt_m = 1.0;
  double realtime_fraction = 0;  ///< of slices with slack_ms >= 0
  double mean_process_ms = 0;
  std::map<std::string, ErrorMetrics> per_phase;  ///< when the truth has a phase column
};

/// Ground truth interpolated linearly at `t`; nothing outside the samples.
std::optional<double> truth_at(std::span<const GroundTruthSample> truth, std::int64_t t);

/// Computes the metrics. MRE and friends use `altitude_m` (the filtered output) against the
/// truth interpolated at `t_us`, over the slices whose truth is >= `min_gt_m`; a slice counts
/// towards its phase by the nearest truth sample.
Metrics evaluate(std::span<const TraceRow> trace, std::span<const GroundTruthSample> truth, double min_gt_m);

}  // namespace evalt
