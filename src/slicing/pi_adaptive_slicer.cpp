#include "evalt/slicing/pi_adaptive_slicer.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "evalt/core/enum_names.hpp"
#include "evalt/core/error.hpp"

namespace evalt {

constexpr EnumName<WindowControl> window_control_names[] = {{WindowControl::ratio, "ratio"}, {WindowControl::pi, "pi"}};

WindowControl parse_window_control(std::string_view name) {
  return parse_enum(window_control_names, name, "window control");
}
std::string_view to_string(WindowControl c) noexcept { return enum_name(window_control_names, c); }

PIAdaptiveSlicer::PIAdaptiveSlicer(Config config) : config_(config), window_us_(config.initial_window_us) {
  const auto fail = [](const std::string& what) { throw ConfigError("PIAdaptiveSlicer: " + what); };
  if (!(config_.setpoint_px > 0)) fail("setpoint_px must be > 0, got " + number_text(config_.setpoint_px));
  if (!(config_.ratio_gain > 0 && config_.ratio_gain <= 1)) {
    fail("ratio_gain must be in (0, 1], got " + number_text(config_.ratio_gain));
  }
  if (config_.max_sparse_window_us < config_.max_window_us) {
    fail("max_sparse_window_us must be at least max_window_us, got " + std::to_string(config_.max_sparse_window_us));
  }
  if (!(config_.min_event_density >= 0 && config_.min_event_density <= 100)) {
    fail("min_event_density must be 0..100, got " + number_text(config_.min_event_density));
  }
  if (!(config_.max_ratio > 1 && config_.max_ratio <= 10)) {
    fail("max_ratio must be above 1 and at most 10, got " + number_text(config_.max_ratio));
  }
  if (!(config_.kp >= 0) || !(config_.ki >= 0)) fail("kp and ki must be >= 0");
  if (!(config_.threshold >= 0)) fail("threshold must be >= 0, got " + number_text(config_.threshold));
  if (config_.step_us < 1) fail("step_us must be >= 1, got " + std::to_string(config_.step_us));
  if (config_.min_window_us < 1 || config_.max_window_us < config_.min_window_us) {
    fail("min_window_us must be >= 1 and at most max_window_us, got " + std::to_string(config_.min_window_us) + ".." +
         std::to_string(config_.max_window_us));
  }
  if (config_.initial_window_us < config_.min_window_us || config_.initial_window_us > config_.max_window_us) {
    fail("initial_window_us must lie in [min_window_us, max_window_us], got " +
         std::to_string(config_.initial_window_us));
  }
}

std::int64_t PIAdaptiveSlicer::update(double mean_flow_px, double event_density) {
  const auto scaled = [&](double factor) {
    return static_cast<std::int64_t>(std::llround(static_cast<double>(window_us_) * factor));
  };
  // Too few events: longer, whatever the flow says, up to the sparse ceiling.
  if (sparse(event_density)) {
    window_us_ = std::clamp(scaled(config_.max_ratio), config_.min_window_us, config_.max_sparse_window_us);
    integral_ = 0;
    return window_us_;
  }
  // Back from a sparse stretch into the range by max_ratio a slice at most.
  if (window_us_ > config_.max_window_us) {
    window_us_ = std::max(scaled(1 / config_.max_ratio), config_.max_window_us);
    integral_ = 0;
    return window_us_;
  }
  if (!std::isfinite(mean_flow_px)) return window_us_;
  if (config_.control == WindowControl::ratio) {
    if (!(mean_flow_px > 0)) return window_us_;
    const double wanted = std::pow(config_.setpoint_px / mean_flow_px, config_.ratio_gain);
    window_us_ = std::clamp(scaled(std::clamp(wanted, 1 / config_.max_ratio, config_.max_ratio)), config_.min_window_us,
                            config_.max_window_us);
    return window_us_;
  }
  const double error = config_.setpoint_px - mean_flow_px;
  integral_ += error;
  last_output_ = config_.kp * error + config_.ki * integral_;
  if (std::abs(last_output_) > config_.threshold) {
    if (last_output_ > 0 && window_us_ < config_.max_window_us) {
      window_us_ = std::min(window_us_ + config_.step_us, config_.max_window_us);
    } else if (last_output_ < 0 && window_us_ > config_.min_window_us) {
      window_us_ = std::max(window_us_ - config_.step_us, config_.min_window_us);
    }
    integral_ = 0;
  }
  return window_us_;
}

void PIAdaptiveSlicer::reset() noexcept {
  window_us_ = config_.initial_window_us;
  integral_ = 0;
  last_output_ = 0;
}

}  // namespace evalt
