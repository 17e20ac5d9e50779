#pragma once
/// @file
/// The output stage: smoothing of the raw altitude (thesis section 4.5.2), a Kalman filter, and
/// the robust filter that neither a bad slice nor a bad start can wreck.

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "evalt/core/altitude_state.hpp"

namespace evalt {

enum class AltitudeFilterMode {
  /// Thesis: h_f += K (h - h_f) dt. Lags a ramp by v / K (0.3 m at 0.75 m/s and K = 2.5).
  low_pass,
  /// Constant-velocity Kalman filter on (h, h_dot), started from the first estimate, every
  /// estimate accepted; the measurement noise is relative (sigma = relative_noise * h).
  kalman,
  /// Constant-velocity Kalman filter on (h, dh/dt) whose measurement is ln h: depth from flow
  /// errs by a factor, so in log altitude the noise is closest to constant, while the motion
  /// (a steady descent, a vertical acceleration) is plain in metres. It starts only when two
  /// estimates agree within their sigmas, weighs each by its own sigma, down-weights (Huber)
  /// and beyond a gate rejects an estimate its prediction does not expect, re-starts after a
  /// run of rejections (the truth moved, not the estimates), and bounds the vertical rate by
  /// the airspeed and a fixed-wing's steepest flight path.
  robust,
};

/// Parses "low-pass", "kalman" or "robust"; throws `ConfigError` otherwise.
AltitudeFilterMode parse_altitude_filter_mode(std::string_view name);
std::string_view to_string(AltitudeFilterMode mode) noexcept;

/// AltitudeFilter's parameters.
struct AltitudeFilterConfig {
  AltitudeFilterMode mode = AltitudeFilterMode::low_pass;
  double gain_per_s = 2.5;          ///< low_pass: K, 1/s, > 0 (thesis: 2.5)
  double acceleration_noise = 1.0;  ///< kalman, robust: vertical acceleration noise density, m/s^2, > 0
  /// kalman: raw altitude noise, fraction of the altitude, > 0; robust: the same for an estimate
  /// that brings no sigma of its own.
  double relative_noise = 0.15;
  /// Every mode: without an accepted estimate the output holds (low_pass) or predicts for at
  /// most this long, then there is no altitude until the filter starts again. ms, > 0.
  double max_hold_ms = 300;
  /// robust: an estimate whose normalised innovation exceeds this is rejected, > 0.
  double gate_sigma = 3;
  /// robust: beyond this normalised innovation an estimate's variance grows with it (Huber),
  /// 0 < huber_sigma <= gate_sigma.
  double huber_sigma = 2;
  /// robust: this many rejections start the filter again from the estimates, >= 1; each
  /// accepted estimate takes one off the count.
  int max_rejections = 5;
  /// robust: two estimates agree, and may start the filter, within this many sigmas of their
  /// difference, > 0.
  double agreement_sigma = 3;
  /// robust: the steepest flight path, degrees above or below the horizon (0..90): the vertical
  /// rate is at most the airspeed times its sine. A fixed-wing approaches at 3-6 degrees and
  /// climbs at about 10; 15 leaves room for gusts.
  double max_flight_path_deg = 15;
  /// robust: the part of every estimate's relative error that consecutive slices share besides
  /// its model-error budget (the derotation's bias, the ground's slope, the tracker's bias on
  /// this ground), 0..1. Averaging slices does not shrink it, so the output's sigma never falls
  /// below it and the budget. It is widened as the consistency check widens the filter's own
  /// sigma: estimates that scatter wider than they claim share more too. 1 %: the least that
  /// kept every simulated dev flight without a sensor fault (ten, none of the robustness
  /// suite's) within 2 sigma at least 95 % of the time, before the budget and the check.
  double shared_relative_sigma = 0.01;
  /// robust: the consistency check's window, slices (2 s at 50 slices a second), 11..100000.
  /// The innovations (each estimate against the prediction, over the sigma it claims) should
  /// have unit scale and no correlation. Their scale comes from the median of their squares.
  /// Where scale or correlation say the estimates' average errs more than the filter assumes
  /// (LK's errors on nearby features are not independent), the output's sigma is widened by
  /// the square root of the ratio. Scaling every noise alike would leave a Kalman filter's gain
  /// as it is, so the weights stay; but the gate and the Huber weight judge in the widened
  /// sigmas, which changes what is accepted.
  int consistency_window = 100;
  /// robust: the check also looks at how the innovations correlate with the next this many,
  /// 0 .. (consistency_window - 1) / 2: errors that consecutive slices share (a texture the
  /// tracker half-follows for a second) make averaging gain less than the filter counts on.
  int consistency_lags = 5;
  /// robust: the widest that check makes the sigma, times, >= 1.
  double max_sigma_inflation = 10;
  /// robust: what the check assumes for the sigma before it has seen enough, 1 ..
  /// max_sigma_inflation. It is the whole of it until twice the lags and one innovations (at
  /// least 10) have come, then blended with what they say until half a window has. The gate
  /// blends towards 1 instead. Over the photographs of seven simulated flights the check found
  /// 1.2 to 4 (each flight's median), over the simulator's own textures 1.0. 1.5: on the
  /// outside suite 2 put 22 of 28 flights above 99 % within 2 sigma, 1.5 put 17, and no flight
  /// fell below 86 % with either.
  double startup_sigma_inflation = 1.5;
  /// robust: on a slice without an estimate (too few events, no vectors), take the vertical
  /// rate of the aircraft's velocity (`update`'s `rate`) as a measurement of the altitude's
  /// rate. Without it the prediction runs on with the rate the noisy altitudes alone imply.
  bool use_vertical_rate = true;
  /// robust: the ground's slope along the track, root-mean-square, 0..1: the rate of the
  /// height above ground is the vertical rate plus the horizontal speed times it, so that part
  /// of the rate's sigma is `VerticalRate::horizontal_speed_mps` times this. 3 %: farmland and
  /// airfields; the simulator's ground is flat, so it was not chosen on simulated flights.
  double terrain_slope_sigma = 0.03;
};

/// A measurement of the vertical rate for the robust filter: the velocity's vertical part.
struct VerticalRate {
  double mps = 0;        ///< climbing positive, m/s
  double sigma_mps = 0;  ///< its standard deviation over flat ground, m/s (>= 0)
  /// The speed over the ground along the track, m/s (>= 0): the terrain's slope turns it into
  /// a rate of the height above ground.
  double horizontal_speed_mps = 0;
};

/// One filtered output.
struct FilteredAltitude {
  std::optional<double> altitude_m;  ///< empty in state none
  /// The output's standard deviation, m (kalman, robust; empty for low_pass and in state none).
  std::optional<double> sigma_m;
  double vertical_rate_mps = 0;  ///< kalman, robust: d(altitude)/dt, m/s (positive climbing); 0 for low_pass
  AltitudeState state = AltitudeState::none;
  bool held() const noexcept { return state == AltitudeState::held; }
  bool rejected = false;   ///< robust: this slice's estimate was rejected as an outlier
  bool rate_used = false;  ///< robust: this slice's vertical rate corrected the filter's
  /// robust: the factor the consistency check widened the filter's own sigma by (1: the
  /// estimates agree with it as their sigmas say); it also applies to the estimates' sigmas.
  double sigma_inflation = 1;
};

/// Filters raw altitudes slice by slice. It never starts from 0 m, and it says of every slice
/// whether its output is fresh, held or none.
class AltitudeFilter final {
public:
  using Config = AltitudeFilterConfig;

  /// Validates the config; throws `ConfigError` with the bad value.
  explicit AltitudeFilter(Config config = {});

  /// `t_us`: the slice's timestamp (an earlier one than the last counts as the last); `raw`: its
  /// raw altitude, if any (outside 1 mm .. 1000 km: none), with its standard deviation
  /// `raw_sigma_m` (robust; <= 0 or not finite: relative_noise of it; over half of it: no
  /// evidence, as none) and the speed the estimate used, `speed_mps` (robust: bounds the
  /// vertical rate; <= 0: unbounded), and the relative sigma of the errors that consecutive
  /// slices share, `shared_model_sigma` (robust: the velocity's, the camera's, the attitude's,
  /// the flow's scale; averaging does not shrink them, so they are part of the output's sigma
  /// floor; the latest estimate's count), and the vertical rate of the aircraft's velocity,
  /// `rate` (robust, with `use_vertical_rate`, where `raw` is none; the terrain's share of its
  /// sigma is added here).
  FilteredAltitude update(std::int64_t t_us, std::optional<double> raw, double raw_sigma_m = 0, double speed_mps = 0,
                          double shared_model_sigma = 0, std::optional<VerticalRate> rate = std::nullopt);
  /// `shared_model_sigma` as the filter takes it: 0..0.999, and 0.999 (nothing known) where
  /// it is not a number.
  static double clamped_model_sigma(double relative) noexcept;
  void reset() noexcept;

private:
  struct Candidate {  // robust: a recent estimate that may start the filter with another
    std::int64_t t_us;
    double z, variance;  // ln h and its variance
  };
  FilteredAltitude update_robust(std::int64_t t_us, std::optional<double> raw, double raw_sigma_m, double speed_mps,
                                 double shared_model_sigma, std::optional<VerticalRate> rate);
  bool correct_rate(const VerticalRate& rate);   // robust: gated; false if rejected
  void record_consistency(double normalised);    // robust: one innovation over its claimed sigma
  std::size_t min_innovations() const noexcept;  // robust: the fewest that say anything
  // robust: what the innovations say, the variance of their average against the assumed one
  // (1 when they say nothing) and how far it is trusted yet, 0..1
  struct Consistency {
    double variance = 1, weight = 0;
  };
  Consistency measure_consistency();
  // robust: the consistency check's factor, blended with `assumed` until it is trusted (the
  // start's assumption for the sigma, 1 for the gate)
  double sigma_inflation(double assumed) const noexcept;
  bool start_from_agreement(std::int64_t t_us, double z, double variance, double speed_mps);
  double max_climb_mps(double speed_mps) const;
  std::int64_t hold_us() const noexcept;
  void stay_above_ground() noexcept;  // robust: h_ at least min_altitude_m, and then not descending
  // The constant-velocity Kalman filter on (h_, rate_) that kalman and robust share (robust
  // linearises its log-altitude measurement around h_).
  void predict(std::int64_t t_us, double acceleration_variance);
  void correct(double innovation, double variance);

  Config config_;
  bool started_ = false;
  std::int64_t last_t_ = 0, last_accepted_t_ = 0;
  static constexpr double min_altitude_m = 0.01;
  double h_ = 0, rate_ = 0;             // state: h, dh/dt
  double p00_ = 0, p01_ = 0, p11_ = 0;  // kalman, robust covariance (of h_, rate_)
  int rejections_ = 0;
  double model_sigma_ = 0;  // robust: the latest estimate's shared errors, relative
  std::vector<Candidate> candidates_;
  std::vector<double> innovations_;  // robust: the last consistency_window normalised, a ring
  std::size_t next_innovation_ = 0;
  std::vector<double> squares_;  // scratch for their median
  Consistency consistency_;      // robust: measured at the end of each update
};

}  // namespace evalt
