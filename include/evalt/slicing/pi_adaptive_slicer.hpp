#pragma once
/// @file
/// The window controller of adaptive time slicing (thesis section 4.7, Algorithm 1, Table 4.1).

#include <cstdint>
#include <string_view>

namespace evalt {

/// How the window follows the flow.
enum class WindowControl {
  /// The thesis' Algorithm 1: one step when the PI output crosses the threshold. With Table
  /// 4.1's gains it moves about 1 ms a second, far slower than a landing changes the flow.
  pi,
  /// The flow grows in proportion to the window, so the next window is this one times the
  /// setpoint over the flow, `ratio_gain` of the way in log space and by at most `max_ratio`
  /// per slice: it follows a descent or a climb within a few slices. Within 10-25 ms it ties
  /// the PI (pipeline 10, robustness suite: median 0.66 % both, worst 2.36 against 2.50 %;
  /// outside suite: median 2.99 % both, mean 4.17 against 4.04 %); up to 50 ms it was worse
  /// (median 0.91 against 0.65 %): a window that changes every slice makes edge images differ.
  ratio,
};

/// "ratio" or "pi"; throws `ConfigError` otherwise.
WindowControl parse_window_control(std::string_view name);
std::string_view to_string(WindowControl c) noexcept;

/// PIAdaptiveSlicer's parameters. The PI's and the window's range are Table 4.1's; over sparse
/// ground the ratio control may go past that range, up to `max_sparse_window_us`.
struct PIAdaptiveSlicerConfig {
  WindowControl control = WindowControl::pi;
  double ratio_gain = 0.5;  ///< ratio: the share of the log step taken, (0, 1]
  double max_ratio = 1.25;  ///< ratio: the most the window changes per slice, a factor > 1
  /// A slice with fewer events per pixel than this lengthens the window by `max_ratio`,
  /// whatever its flow, up to `max_sparse_window_us`: LK on a few hundred events finds flow in
  /// noise, and trusting it shortens the window into fewer events still (a cruise over a lawn
  /// read 1 m for 20 m).
  double min_event_density = 0.02;
  /// The longest window for sparse slices, us. Over a lawn at 20 m a 25 ms slice holds
  /// too few events (a 4 s cruise: MRE 15 % at 25 ms, 3.7 % at 40 ms); over dense ground
  /// windows past 25 ms smear the turns' rotation into the image (a 10 s mission: 1.3 % at
  /// 50 ms against 1.0 % at 25 ms).
  std::int64_t max_sparse_window_us = 50'000;
  double setpoint_px = 7.0;                 ///< mu_set: wanted mean derotated flow per slice pair, pixels, > 0
  double kp = 0.5;                          ///< proportional gain, >= 0
  double ki = 0.05;                         ///< integral gain, >= 0
  double threshold = 10.0;                  ///< epsilon: |u_PI| must exceed this to change the window, >= 0
  std::int64_t step_us = 1'000;             ///< window change per decision, microseconds, >= 1
  std::int64_t min_window_us = 10'000;      ///< tau_min
  std::int64_t max_window_us = 25'000;      ///< tau_max
  std::int64_t initial_window_us = 20'000;  ///< T_0
};

/// Control of the slice window on the mean derotated flow magnitude: by ratio (ours), or by
/// the thesis' PI.
///
/// The PI:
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

  /// Feeds one mean flow magnitude (pixels) and the slice's events per pixel, and returns the
  /// window for the next slice, us. The PI ignores the density.
  std::int64_t update(double mean_flow_px, double event_density = 1);

  /// Whether a slice with `event_density` events per pixel is too sparse to trust its flow:
  /// `update` then lengthens the window without one.
  bool sparse(double event_density) const noexcept { return event_density < config_.min_event_density; }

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
