#pragma once
/// @file
/// What the pipeline makes of one slice. A light header (core types only): the evaluation
/// tools read and write results without depending on any stage.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

#include "evalt/core/altitude_state.hpp"
#include "evalt/core/gyro_bias_estimate.hpp"
#include "evalt/core/travel_direction_estimate.hpp"
#include "evalt/core/velocity_source.hpp"

namespace evalt {

/// Why a slice has no raw altitude, or why its raw altitude did not reach the output.
enum class SkipReason {
  none,         ///< an estimate was made
  first_slice,  ///< nothing to track from yet
  no_events,    ///< the slice is empty
  /// fewer events per pixel than `min_event_density`: LK's tracks on so few read long flow short
  too_few_events,
  no_features,   ///< the previous slice had no corners to track
  no_vectors,    ///< every flow vector was lost or filtered out
  no_imu,        ///< the gyro does not cover the interval between the two slices
  no_telemetry,  ///< no airspeed and attitude at the slice's mid-time
  unobservable,  ///< the estimator rejected the geometry (horizon, low parallax, too few features)
  rejected,      ///< there was a raw altitude, and the output filter rejected it as an outlier
};

/// The name in traces: "" for `none`, else "first slice", "no events", "too few events", "no features",
/// "no vectors", "no imu", "no telemetry", "unobservable", "rejected".
std::string_view to_string(SkipReason reason) noexcept;
/// Parses a trace's name (the empty name is `none`); throws `ConfigError` otherwise.
SkipReason parse_skip_reason(std::string_view name);

/// One slice's result.
struct SliceResult {
  std::int64_t t_us = 0;        ///< the slice's mid-time
  std::int64_t window_us = 0;   ///< the slice's length
  std::size_t events = 0;       ///< the slice's events
  std::size_t events_used = 0;  ///< of those, accumulated: fewer when load shedding drops some
  std::size_t features = 0;     ///< corners tracked into this slice (from the previous one)
  std::size_t vectors = 0;      ///< flow vectors that passed the filter
  /// The most corners this slice's detection kept: the config's `max_corners`, or fewer where
  /// load shedding (`auto`) found the flow alone overrunning the window.
  int corner_budget = 0;
  int binning = 1;  ///< the flow's images binned 2x2 (2) or not (1)
  std::optional<double> altitude_raw_m;
  std::optional<double> altitude_m;                              ///< filtered; held from the last estimate when `held`
  std::optional<double> altitude_raw_sigma_m, altitude_sigma_m;  ///< their standard deviations
  AltitudeState state = AltitudeState::none;
  bool held() const noexcept { return state == AltitudeState::held; }
  double mean_flow_px = 0;  ///< mean derotated displacement
  /// The output filter's consistency check: how far it widened the filter's own sigma (1: the
  /// estimates scatter as their sigmas say).
  double sigma_inflation = 1;
  SkipReason skip_reason = SkipReason::none;              ///< why there is no raw altitude, or it was rejected
  VelocitySource velocity_source = VelocitySource::none;  ///< the velocity the estimate used
  /// The direction of travel calibrated from the flow so far (its angle of attack and
  /// sideslip), once a slice's flow was learnt from.
  std::optional<TravelDirectionEstimate> travel_direction;
  /// The gyro's bias learnt so far, once a span was learnt from.
  std::optional<GyroBiasEstimate> gyro_bias;
  /// The telemetry's attitude at the slice's mid-time, rad, when the slice got that far.
  std::optional<double> roll_rad, pitch_rad;
  /// Time spent on this slice: accumulation plus everything after it. With accumulation
  /// beside flow the two parts run on different threads, overlapping other slices.
  double process_ms = 0;
  double slack_ms = 0;  ///< window - process time; negative: behind real time
  double accumulate_ms = 0, detect_ms = 0, pyramid_ms = 0, track_ms = 0, derotate_ms = 0, estimate_ms = 0;
};

}  // namespace evalt
