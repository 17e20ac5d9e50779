#include "evalt/accumulation/shed_controller.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "evalt/core/error.hpp"

namespace evalt {

ShedController::ShedController(Config config, int max_corners)
    : config_(config), cap_(config.initial_cap), max_corners_(max_corners), corners_(max_corners) {
  if (config_.min_cap < 1 || config_.max_cap < config_.min_cap || config_.max_cap > (std::size_t{1} << 40)) {
    throw ConfigError("ShedController: min_cap and max_cap must satisfy 1 <= min_cap <= max_cap <= 2^40, got " +
                      std::to_string(config_.min_cap) + " and " + std::to_string(config_.max_cap));
  }
  if (config_.initial_cap < config_.min_cap || config_.initial_cap > config_.max_cap) {
    throw ConfigError("ShedController: initial_cap must be min_cap..max_cap, got " +
                      std::to_string(config_.initial_cap));
  }
  if (!(config_.target_load >= 0.01 && config_.target_load <= 1)) {
    throw ConfigError("ShedController: target_load must be 0.01..1, got " + std::to_string(config_.target_load));
  }
  if (!(config_.max_step > 1 && config_.max_step <= 100)) {
    throw ConfigError("ShedController: max_step must be above 1 and at most 100, got " +
                      std::to_string(config_.max_step));
  }
  if (!(config_.max_fall > 1 && config_.max_fall <= 100)) {
    throw ConfigError("ShedController: max_fall must be above 1 and at most 100, got " +
                      std::to_string(config_.max_fall));
  }
  if (config_.min_corners < 1 || max_corners < 1) {
    throw ConfigError("ShedController: min_corners and max_corners must be >= 1, got " +
                      std::to_string(config_.min_corners) + " and " + std::to_string(max_corners));
  }
  if (!(config_.flow_share >= 0.1 && config_.flow_share <= 1)) {
    throw ConfigError("ShedController: flow_share must be 0.1..1, got " + std::to_string(config_.flow_share));
  }
  if (!(config_.bin_above_share > 0 && config_.bin_above_share <= 1)) {
    throw ConfigError("ShedController: bin_above_share must be in (0, 1], got " +
                      std::to_string(config_.bin_above_share));
  }
  if (config_.binning_slices < 1 || config_.binning_slices > static_cast<int>(fixed_ms_.size())) {
    throw ConfigError("ShedController: binning_slices must be 1..16, got " + std::to_string(config_.binning_slices));
  }
}

std::size_t ShedController::update(const SliceCost& cost, bool overlapped) {
  const double cap = static_cast<double>(cap_);
  double wanted = cap * config_.max_step;  // no cost measured: as fast as allowed
  if (cost.events_used > 0 && cost.accumulate_ms > 0 && std::isfinite(cost.accumulate_ms)) {
    const double per_event_ms = cost.accumulate_ms / static_cast<double>(cost.events_used);
    const double budget_ms = config_.target_load * cost.window_ms - (overlapped ? 0.0 : std::max(0.0, cost.rest_ms));
    wanted = std::max(0.0, budget_ms) / per_event_ms;
  }
  wanted = std::clamp(wanted, cap / config_.max_fall, cap * config_.max_step);
  wanted = std::min(wanted, 2.0 * static_cast<double>(cost.events));
  wanted = std::clamp(wanted, static_cast<double>(config_.min_cap), static_cast<double>(config_.max_cap));
  cap_ = static_cast<std::size_t>(std::llround(wanted));
  update_corners(cost, overlapped);
  return cap_;
}

void ShedController::update_corners(const SliceCost& cost, bool overlapped) {
  if (cost.corners_tracked == 0 || !(cost.track_ms > 0) || !std::isfinite(cost.track_ms) ||
      !std::isfinite(cost.rest_ms)) {
    return;  // no tracking to learn from (the first slice, a blank one): keep the budget
  }
  const double corners = static_cast<double>(corners_);
  const double per_corner_ms = cost.track_ms / static_cast<double>(cost.corners_tracked);
  const double fixed_ms = std::max(0.0, cost.rest_ms - cost.track_ms);
  const double budget_ms = config_.target_load * cost.window_ms * (overlapped ? 1.0 : config_.flow_share);
  if (config_.binning) update_binning(fixed_ms, config_.bin_above_share * budget_ms);
  if (max_corners_ <= config_.min_corners) return;
  double wanted = std::max(0.0, budget_ms - fixed_ms) / per_corner_ms;
  wanted = std::clamp(wanted, corners / config_.max_fall, corners * config_.max_step);
  wanted = std::clamp(wanted, static_cast<double>(config_.min_corners), static_cast<double>(max_corners_));
  corners_ = static_cast<int>(std::lround(wanted));
}

void ShedController::update_binning(double fixed_ms, double limit_ms) {
  // The first slice tracked at a size fills its buffers afresh: at 640x480 on two threads it
  // cost 5.4 ms, the next ones 1.9.
  if (std::exchange(cold_, false)) return;
  const int n = config_.binning_slices;
  fixed_ms_[static_cast<std::size_t>(next_fixed_)] = fixed_ms;
  next_fixed_ = (next_fixed_ + 1) % n;
  held_ = std::min(held_ + 1, n);
  since_switch_ = std::min(since_switch_ + 1, 2 * n);
  // The lower median of what the ring holds: of two slices, the cheaper.
  std::array<double, 16> sorted = fixed_ms_;
  const auto held = static_cast<std::size_t>(held_);
  const auto mid = sorted.begin() + static_cast<std::ptrdiff_t>((held - 1) / 2);
  std::nth_element(sorted.begin(), mid, sorted.begin() + static_cast<std::ptrdiff_t>(held));
  const double typical_ms = *mid;
  // From the start one slice may decide (an overload must be met at once); after a switch, a
  // full window of them, and unbinning waits twice that.
  const bool settled = !switched_ || held_ == n;
  const bool switch_over =
      binning_ == 1 ? settled && typical_ms > limit_ms : since_switch_ >= 2 * n && 4 * typical_ms < limit_ms;
  if (!switch_over) return;
  switched_ = true;
  binning_ = 3 - binning_;
  next_fixed_ = held_ = since_switch_ = 0;
  cold_ = true;
}

}  // namespace evalt
