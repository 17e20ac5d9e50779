#pragma once
/// @file
/// Smoothing of the raw altitude (thesis section 4.5.2) and a rate-aware alternative.

#include <cstdint>
#include <optional>
#include <string_view>

namespace evalt {

enum class AltitudeFilterMode {
  /// Thesis: h_f += K (h - h_f) dt. Lags a ramp by v / K (0.3 m at 0.75 m/s and K = 2.5).
  low_pass,
  /// Constant-velocity Kalman filter on (h, h_dot): follows a steady descent without lag.
  /// The measurement noise is relative (sigma = relative_noise * h): altitude errors scale
  /// with altitude, since depth from flow does.
  kalman,
};

/// Parses "low-pass" or "kalman"; throws `ConfigError` otherwise.
AltitudeFilterMode parse_altitude_filter_mode(std::string_view name);
std::string_view to_string(AltitudeFilterMode mode) noexcept;

/// AltitudeFilter's parameters.
struct AltitudeFilterConfig {
  AltitudeFilterMode mode = AltitudeFilterMode::low_pass;
  double gain_per_s = 2.5;          ///< low_pass: K, 1/s, > 0 (thesis: 2.5)
  double acceleration_noise = 1.0;  ///< kalman: vertical acceleration noise density, m/s^2, > 0
  double relative_noise = 0.15;     ///< kalman: raw altitude noise, fraction of the altitude, > 0
};

/// One filtered output.
struct FilteredAltitude {
  std::optional<double> altitude_m;  ///< empty before the first valid raw estimate
  double vertical_rate_mps = 0;      ///< kalman: d(altitude)/dt, m/s (positive climbing); 0 for low_pass
  bool held = false;                 ///< true when this slice had no raw estimate and the last value was held
};

/// Filters raw altitudes slice by slice. It starts from the first valid estimate (never from
/// 0 m), and when a slice has no estimate it holds (low_pass) or predicts (kalman) and says so.
class AltitudeFilter final {
public:
  using Config = AltitudeFilterConfig;

  /// Validates the config; throws `ConfigError` with the bad value.
  explicit AltitudeFilter(Config config = {});

  /// `t_us`: the slice's timestamp; `raw`: its raw altitude, if any.
  FilteredAltitude update(std::int64_t t_us, std::optional<double> raw);
  void reset() noexcept { started_ = false; }

private:
  Config config_;
  bool started_ = false;
  std::int64_t last_t_ = 0;
  double h_ = 0, rate_ = 0;             // state
  double p00_ = 0, p01_ = 0, p11_ = 0;  // kalman covariance
};

}  // namespace evalt
