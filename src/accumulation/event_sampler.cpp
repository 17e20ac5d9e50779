#include "evalt/accumulation/event_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

/// Past this the stride stops doubling: a slice would need 2^40 events to reach it.
constexpr std::uint64_t max_stride = EventSampler::stride_unit << 32;
constexpr std::uint64_t max_cap = std::uint64_t{1} << 40;
/// At stride 1, events are taken in runs of this many, after each of which the schedule is
/// checked: a slice far denser than expected overshoots its schedule by at most one of them.
constexpr std::uint64_t contiguous_run = 512;
/// Runs between two changes of the stride, the least that measures the rate by.
constexpr std::uint64_t min_runs_between_changes = 8;

/// The offset of stratum k within `room + 1` places: the fractional part of k times the
/// golden ratio (a Weyl sequence, Knuth's multiplicative hashing), so that consecutive strata
/// spread their offsets evenly and none repeats a period of the stream.
constexpr std::uint64_t offset(std::uint64_t k, std::uint64_t room) noexcept {
  const std::uint64_t fraction = (k * 0x9E3779B97F4A7C15ULL) >> 32;  // 32 bits of it
  return fraction * (std::min<std::uint64_t>(room, 0xFFFFFFFFu) + 1) >> 32;
}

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

void EventSampler::begin_slice(double expected_events, std::int64_t window_us) {
  cap_ = std::min<std::uint64_t>(config_.max_events, max_cap);
  target_ = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(static_cast<double>(cap_) * config_.target_fraction));
  window_us_ = window_us;
  window_ = static_cast<double>(window_us);
  course_per_us_ = window_us > 0 ? static_cast<double>(target_) / window_ : 0.0;
  slack_ = static_cast<double>(cap_ - std::min(target_, cap_));
  seen_ = used_ = stratum_ = next_ = run_end_ = taken_ = change_event_ = runs_since_ = 0;
  stride_ = stride_unit;
  if (cap_ > 0 && expected_events > static_cast<double>(target_)) {
    const double stride = std::round(expected_events / static_cast<double>(target_) * stride_unit);
    stride_ = stride >= static_cast<double>(max_stride) ? max_stride : static_cast<std::uint64_t>(stride);
  }
}

bool EventSampler::next_run() noexcept {
  if (used_ >= cap_) return false;
  std::uint64_t start = next_ / stride_unit;
  std::uint64_t length = contiguous_run;
  if (stride_ == stride_unit) {
    next_ += contiguous_run * stride_unit;  // every event, in runs that let the schedule be checked
  } else {
    length = config_.run;
    next_ += config_.run * stride_;
    const std::uint64_t room = next_ / stride_unit - start - std::min(length, next_ / stride_unit - start);
    start += offset(stratum_, room);
  }
  ++stratum_;
  taken_ = start;
  run_end_ = start + std::min(length, cap_ - used_);
  return true;
}

void EventSampler::run_done(std::int64_t last_t) noexcept {
  ++runs_since_;
  if (window_us_ <= 0) return;
  // On course within the slack (or behind it at stride 1 already), or too few runs since the
  // last change to measure the rate by: nothing to do. Two multiplications per run.
  const double elapsed = std::clamp(static_cast<double>(last_t - first_t_), 0.0, window_);
  const double course = course_per_us_ * elapsed;
  const double used = static_cast<double>(used_);
  const bool ahead = used > course + slack_, behind = used < course - slack_;
  if (!ahead && !(behind && stride_ > stride_unit)) return;
  if (stride_ != stride_unit && runs_since_ < min_runs_between_changes) return;
  const double left = window_ - elapsed;
  std::uint64_t next = stride_;
  if (last_t <= change_t_) {
    // No time has passed: a camera reads its pixels out in frames, and one frame's events share
    // a timestamp. There is no rate to measure, only a used count running ahead.
    if (ahead && stride_ < max_stride) next = 2 * stride_;
  } else {
    // The events to come at the rate measured since the last change, over what the budget has
    // left (up to the target, or half of what is left below the cap when already past it).
    const double rate = static_cast<double>(taken_ - change_event_) / static_cast<double>(last_t - change_t_);
    const double budget = std::max(static_cast<double>(target_) - used, (static_cast<double>(cap_) - used) / 2);
    const double wanted = std::round(std::max(1.0, rate * left / std::max(1.0, budget)) * stride_unit);
    const std::uint64_t q = wanted >= static_cast<double>(max_stride) ? max_stride : static_cast<std::uint64_t>(wanted);
    // Ahead, the stride only grows; behind, it only shrinks: a burst or a lull measured over a
    // short span must not turn the stride the wrong way.
    next = ahead ? std::max(stride_, q) : std::min(stride_, q);
  }
  stride_ = next;
  change_event_ = taken_;
  change_t_ = last_t;
  runs_since_ = 0;
}

}  // namespace evalt
