#include "evalt/accumulation/event_sampler.hpp"

#include <cmath>
#include <string>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

/// Past this the stride stops doubling: a slice would need 2^40 events to reach it.
constexpr std::uint64_t max_stride = EventSampler::stride_unit << 32;
constexpr std::uint64_t max_cap = std::uint64_t{1} << 40;

}  // namespace

EventSampler::EventSampler(Config config) : config_(config) {
  if (config_.max_events > max_cap) {
    throw ConfigError("EventSampler: max_events must be at most 2^40, got " + std::to_string(config_.max_events));
  }
  if (config_.run < 1 || config_.run > 4096) {
    throw ConfigError("EventSampler: run must be 1..4096, got " + std::to_string(config_.run));
  }
  if (!(config_.target_fraction >= 0.1 && config_.target_fraction <= 1)) {
    throw ConfigError("EventSampler: target_fraction must be 0.1..1, got " + std::to_string(config_.target_fraction));
  }
}

void EventSampler::begin_slice(double expected_events) {
  cap_ = std::min<std::uint64_t>(config_.max_events, max_cap);
  seen_ = used_ = next_ = run_end_ = taken_ = 0;
  const auto target =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(static_cast<double>(cap_) * config_.target_fraction));
  mark_ = target + (cap_ - std::min(target, cap_)) / 2;
  stride_ = stride_unit;
  if (cap_ > 0 && expected_events > static_cast<double>(target)) {
    const double stride = std::round(expected_events / static_cast<double>(target) * stride_unit);
    stride_ = stride >= static_cast<double>(max_stride) ? max_stride : static_cast<std::uint64_t>(stride);
  }
}

bool EventSampler::next_run() noexcept {
  if (used_ >= cap_) return false;
  while (used_ >= mark_ && mark_ < cap_) {
    if (stride_ < max_stride) stride_ *= 2;
    mark_ += (cap_ - mark_ + 1) / 2;
  }
  const std::uint64_t start = next_ / stride_unit;
  // At stride 1 the run is everything up to the next mark: one call for the whole slice.
  const std::uint64_t length = stride_ == stride_unit ? mark_ - used_ : config_.run;
  taken_ = start;
  run_end_ = start + std::min(length, cap_ - used_);
  next_ = stride_ == stride_unit ? run_end_ * stride_unit : next_ + config_.run * stride_;
  return true;
}

}  // namespace evalt
