#include "evalt/altitude/altitude_filter.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "evalt/core/enum_names.hpp"
#include "evalt/core/error.hpp"

namespace evalt {

constexpr EnumName<AltitudeFilterMode> filter_mode_names[] = {
    {AltitudeFilterMode::low_pass, "low-pass"},
    {AltitudeFilterMode::kalman, "kalman"},
};

AltitudeFilterMode parse_altitude_filter_mode(std::string_view name) {
  return parse_enum(filter_mode_names, name, "altitude filter");
}

std::string_view to_string(AltitudeFilterMode mode) noexcept { return enum_name(filter_mode_names, mode); }

AltitudeFilter::AltitudeFilter(Config config) : config_(config) {
  if (!(config_.gain_per_s > 0 && config_.gain_per_s < 1e3)) {
    throw ConfigError("AltitudeFilter: gain_per_s must be in (0, 1000), got " + std::to_string(config_.gain_per_s));
  }
  if (!(config_.acceleration_noise > 0)) {
    throw ConfigError("AltitudeFilter: acceleration_noise must be > 0, got " +
                      std::to_string(config_.acceleration_noise));
  }
  if (!(config_.relative_noise > 0)) {
    throw ConfigError("AltitudeFilter: relative_noise must be > 0, got " + std::to_string(config_.relative_noise));
  }
}

FilteredAltitude AltitudeFilter::update(std::int64_t t_us, std::optional<double> raw) {
  FilteredAltitude out;
  if (!started_) {
    if (!raw) return out;
    started_ = true;
    last_t_ = t_us;
    h_ = *raw;
    rate_ = 0;
    const double r = config_.relative_noise * *raw;
    p00_ = r * r;
    p01_ = 0;
    p11_ = 4.0;  // (2 m/s)^2: the descent rate is unknown at first
    out.altitude_m = h_;
    return out;
  }
  if (config_.mode == AltitudeFilterMode::low_pass) {
    if (raw) {
      // dt is the time since the last measurement (thesis 4.5.2), a held slice included.
      const double dt = std::max(0.0, static_cast<double>(t_us - last_t_) * 1e-6);
      last_t_ = t_us;
      // K dt above 1 (a long gap) would overshoot: the step is capped at the measurement.
      h_ += std::min(1.0, config_.gain_per_s * dt) * (*raw - h_);
    }
    out.altitude_m = h_;
    out.held = !raw;
    return out;
  }

  // Predict with constant vertical rate to this slice; white acceleration noise q.
  const double dt = std::max(0.0, static_cast<double>(t_us - last_t_) * 1e-6);
  last_t_ = t_us;
  const double q = config_.acceleration_noise * config_.acceleration_noise;
  h_ += rate_ * dt;
  const double dt2 = dt * dt, dt3 = dt2 * dt, dt4 = dt3 * dt;
  const double n00 = p00_ + 2 * dt * p01_ + dt2 * p11_ + q * dt4 / 4;
  const double n01 = p01_ + dt * p11_ + q * dt3 / 2;
  const double n11 = p11_ + q * dt2;
  p00_ = n00;
  p01_ = n01;
  p11_ = n11;
  if (raw) {
    const double sigma = config_.relative_noise * std::max(std::abs(*raw), 0.1);
    const double s = p00_ + sigma * sigma;
    const double k0 = p00_ / s, k1 = p01_ / s;
    const double innovation = *raw - h_;
    h_ += k0 * innovation;
    rate_ += k1 * innovation;
    const double a = p00_, b = p01_, c = p11_;
    p00_ = (1 - k0) * a;
    p01_ = (1 - k0) * b;
    p11_ = c - k1 * b;
  }
  out.altitude_m = h_;
  out.vertical_rate_mps = rate_;
  out.held = !raw;
  return out;
}

}  // namespace evalt
