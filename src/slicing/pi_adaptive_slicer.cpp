#include "evalt/slicing/pi_adaptive_slicer.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "evalt/core/error.hpp"

namespace evalt {

PIAdaptiveSlicer::PIAdaptiveSlicer(Config config) : config_(config), window_us_(config.initial_window_us) {
  const auto fail = [](const std::string& what) { throw ConfigError("PIAdaptiveSlicer: " + what); };
  if (!(config_.setpoint_px > 0)) fail("setpoint_px must be > 0, got " + number_text(config_.setpoint_px));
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

std::int64_t PIAdaptiveSlicer::update(double mean_flow_px) {
  if (!std::isfinite(mean_flow_px)) return window_us_;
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
