#pragma once
/// @file
/// The window controller of adaptive time slicing (thesis section 4.7, Algorithm 1, Table 4.1).

#include <cstdint>

namespace evalt {

/// PIAdaptiveSlicer's parameters. Defaults are Table 4.1's.
struct PIAdaptiveSlicerConfig {
  double setpoint_px = 7.0;                 ///< mu_set: wanted mean derotated flow per slice pair, pixels, > 0
  double kp = 0.5;                          ///< proportional gain, >= 0
  double ki = 0.05;                         ///< integral gain, >= 0
  double threshold = 10.0;                  ///< epsilon: |u_PI| must exceed this to change the window, >= 0
  std::int64_t step_us = 1'000;             ///< window change per decision, microseconds, >= 1
  std::int64_t min_window_us = 10'000;      ///< tau_min
  std::int64_t max_window_us = 25'000;      ///< tau_max
  std::int64_t initial_window_us = 20'000;  ///< T_0
};

/// PI control of the slice window on the mean derotated flow magnitude.
///
/// Per new flow measurement mu: e = mu_set - mu, I += e, u = Kp e + Ki I. Only when |u| exceeds
/// the threshold does the window move, by one step (longer when u > 0, i.e. too little flow;
/// shorter when u < 0), clamped to [tau_min, tau_max]; the integral then restarts from zero,
/// which prevents wind-up. Below the threshold nothing changes and the integral keeps
/// accumulating: that is the hysteresis that stops noisy flow from making the window jitter.
///
/// The thesis' pseudo-code places the reset in the branch below the threshold; its text says
/// the integral resets "whenever a trigger is detected", which is what is done here (and what
/// makes the integral term useful at all: reset below the threshold, it could never grow).
class PIAdaptiveSlicer final {
public:
  using Config = PIAdaptiveSlicerConfig;

  /// Validates the config; throws `ConfigError` with the bad value.
  explicit PIAdaptiveSlicer(Config config = {});

  /// Feeds one mean flow magnitude (pixels) and returns the window for the next slice, us.
  std::int64_t update(double mean_flow_px);

  std::int64_t window_us() const noexcept { return window_us_; }
  double integral() const noexcept { return integral_; }
  /// Output of the last update, before the threshold.
  double last_output() const noexcept { return last_output_; }
  void reset() noexcept;

  const Config& config() const noexcept { return config_; }

private:
  Config config_;
  std::int64_t window_us_;
  double integral_ = 0;
  double last_output_ = 0;
};

}  // namespace evalt
