#pragma once
/// @file
/// The error of an altitude trace against ground truth: the report's figures.

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "evalt/core/gyro_bias_estimate.hpp"
#include "evalt/core/sample_source.hpp"
#include "evalt/core/samples.hpp"
#include "evalt/evaluation/trace.hpp"

namespace evalt {

/// Error figures over one set of slices.
struct ErrorMetrics {
  double mre = 0;  ///< mean of |h_est - h_true| / h_true over the estimates
  double mae_m = 0, rmse_m = 0;
  double p90_rel_error = 0;    ///< 90th percentile of the relative error
  double coverage = 0;         ///< of the truth-eligible slices, the fraction with an estimate
  std::int64_t eligible = 0;   ///< slices with truth >= min_gt_m and > 0
  std::int64_t estimated = 0;  ///< of those, with an estimate
};

/// The report's figures (the file contract's report keys).
struct Metrics {
  std::int64_t events_total = 0;
  /// Load shedding: the events accumulated, and the slices that left some out.
  std::int64_t events_used = 0, slices_shed = 0;
  /// Of the slices, those whose flow was binned 2x2 (`tracker.binning`, or `auto` shedding); a
  /// run counts them, a trace does not record them.
  std::int64_t slices_binned = 0;
  double duration_s = 0;
  std::int64_t slices = 0;
  double mean_meps = 0, peak_meps = 0;
  ErrorMetrics error;
  double min_gt_m = 1.0;
  double realtime_fraction = 0;  ///< of slices with slack_ms >= 0
  double mean_process_ms = 0;
  std::map<std::string, ErrorMetrics> per_phase;  ///< when the truth has a phase column
  /// The same figures of the raw (unfiltered) estimate; `filter_gain` = raw MRE - MRE, set when
  /// both have estimates (positive: the filter helped).
  ErrorMetrics raw;
  std::optional<double> filter_gain;
  /// Of the truth-eligible slices: with an altitude accepted this slice, and held within the
  /// filter's limit (coverage is their sum).
  double fresh_fraction = 0, held_fraction = 0;
  /// Of the truth-eligible slices with an altitude and its sigma: those within two sigmas of
  /// the truth (0.95 if the sigma is right and the errors Gaussian); empty without sigmas.
  std::optional<double> within_2sigma;
  /// The direction of travel calibrated from the flow at the run's end (its angle of attack and
  /// sideslip), when the velocity came from the flow's direction.
  std::optional<TravelDirectionEstimate> travel_direction;
  /// The gyro's bias learnt against the attitude by the run's end.
  std::optional<GyroBiasEstimate> gyro_bias;
};

/// Ground truth interpolated linearly at `t`; nothing outside the samples.
std::optional<double> truth_at(std::span<const GroundTruthSample> truth, std::int64_t t);

/// `truth_at` and the nearest sample's phase over a truth stream, asked at times that never
/// decrease (a run's slices): it keeps only the two samples around the time asked.
class TruthCursor final {
public:
  explicit TruthCursor(SampleSource<GroundTruthSample>& truth);

  struct Reading {
    std::optional<double> altitude;  ///< as `truth_at`
    std::string_view phase;          ///< of the nearest sample, when `altitude` is set; valid until the next call
  };
  /// The truth at `t`; `t` must not be earlier than the previous call's (else `ConfigError`).
  Reading at(std::int64_t t);

private:
  SampleSource<GroundTruthSample>* source_;
  GroundTruthSample before_, after_;  // before_.t < t <= after_.t, the samples around the time asked
  bool has_before_ = false, has_after_ = false;
  std::int64_t last_t_;
};

/// Error figures accumulated one slice at a time in bounded memory. The p90 is exact over the
/// first `exact_p90_up_to` estimates; beyond them it comes from a histogram of the relative
/// error with bins 0.05 % wide (a bin's largest value is returned), so it is within 0.05 % of
/// its value.
class ErrorAccumulator final {
public:
  static constexpr std::size_t exact_p90_up_to = 65'536;

  /// One truth-eligible slice: its truth and its estimate (none: not estimated).
  void add(double truth_m, std::optional<double> estimate_m);
  ErrorMetrics result() const;

private:
  struct Bin {
    std::int64_t count = 0;
    double max = 0;
  };
  ErrorMetrics m_;
  double rel_sum_ = 0, abs_sum_ = 0, sq_sum_ = 0;
  bool exact_ = true;
  std::vector<double> rel_;           // while exact
  std::map<std::int32_t, Bin> bins_;  // always
};

/// The report's figures accumulated one trace row at a time (rows in time order, as a run
/// makes them); `evaluate` is this over a whole trace. Memory is bounded but for one error
/// accumulator (at most about 600 KB) per distinct phase name of the truth.
class MetricsAccumulator final {
public:
  explicit MetricsAccumulator(double min_gt_m);
  /// One slice; `truth_m` is its truth, `phase` the nearest truth sample's (empty: none).
  void add(const TraceRow& row, std::optional<double> truth_m, std::string_view phase);
  Metrics result() const;

private:
  Metrics m_;
  ErrorAccumulator all_, raw_;
  std::int64_t fresh_ = 0, held_ = 0, with_sigma_ = 0, within_2sigma_ = 0;
  std::map<std::string, ErrorAccumulator, std::less<>> phases_;
  std::int64_t realtime_ = 0;
  double process_ = 0;
  std::optional<TraceRow> first_, last_;
};

/// Computes the metrics. MRE and friends use `altitude_m` (the filtered output) against the
/// truth interpolated at `t_us`, over the slices whose truth is >= `min_gt_m`; a slice counts
/// towards its phase by the nearest truth sample.
Metrics evaluate(std::span<const TraceRow> trace, std::span<const GroundTruthSample> truth, double min_gt_m);

}  // namespace evalt
