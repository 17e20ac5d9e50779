#include "evalt/pipeline/sensor_sync.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

constexpr std::int64_t never = std::numeric_limits<std::int64_t>::min();

}  // namespace

SensorSync::SensorSync(Config config, GyroIntegratorConfig gyro)
    : config_(config), gyro_(gyro), oldest_needed_t_(never) {
  if (config_.max_lag_us < 0) throw ConfigError("SensorSync: max_lag_us must be >= 0");
  if (config_.max_telemetry_gap_us <= 0) throw ConfigError("SensorSync: max_telemetry_gap_us must be > 0");
  if (config_.telemetry_hold_us < 0 || config_.telemetry_hold_us > config_.max_telemetry_gap_us)
    throw ConfigError("SensorSync: telemetry_hold_us must be in [0, max_telemetry_gap_us]");
  if (config_.keep_history_us < 0) throw ConfigError("SensorSync: keep_history_us must be >= 0");
}

template <class Sample>
void SensorSync::append(std::vector<Sample>& to, std::span<const Sample> samples, const char* what) {
  for (const Sample& s : samples) {
    if (!to.empty() && s.t < to.back().t) {
      throw InputError(what, "timestamp " + std::to_string(s.t) + " us is earlier than the previous " +
                                 std::to_string(to.back().t) + " us");
    }
    to.push_back(s);
  }
  if (oldest_needed_t_ == never) return;
  const std::int64_t keep_from = oldest_needed_t_ - config_.keep_history_us;
  if (to.size() > config_.forget_above_samples && to.front().t < keep_from) {
    // The last sample before `keep_from` stays: a lookup after a gap still has its sample
    // before the gap (the gyro integrates from it, the telemetry bridges from it).
    const auto it = std::prev(
        std::lower_bound(to.begin(), to.end(), keep_from, [](const Sample& x, std::int64_t v) { return x.t < v; }));
    if (static_cast<std::size_t>(it - to.begin()) > to.size() / 2) to.erase(to.begin(), it);
  }
}

void SensorSync::push_imu(std::span<const ImuSample> samples) { append(imu_, samples, "imu"); }

void SensorSync::push_telemetry(std::span<const TelemetrySample> samples) { append(telemetry_, samples, "telemetry"); }

std::int64_t SensorSync::ready_until() const noexcept {
  if (imu_.empty() || telemetry_.empty()) return never;
  const std::int64_t last = telemetry_.back().t;
  const std::int64_t held = last > INT64_MAX - config_.telemetry_hold_us ? INT64_MAX : last + config_.telemetry_hold_us;
  return std::min(imu_.back().t, held);
}

std::int64_t SensorSync::events_ready_until(std::int64_t newest_event_t) const noexcept {
  const std::int64_t waited = newest_event_t < never + config_.max_lag_us ? never : newest_event_t - config_.max_lag_us;
  return std::max(ready_until(), waited);
}

SensorReading<CameraRotation> SensorSync::rotation(std::int64_t t_from, std::int64_t t_to) const {
  SensorReading<CameraRotation> out;
  if (const auto r = gyro_.rotation(imu_, t_from, t_to)) {
    out.status = SensorStatus::ready;
    out.value = *r;
  } else {
    out.status = imu_.empty() || t_to > imu_.back().t ? SensorStatus::wait : SensorStatus::gap;
  }
  return out;
}

SensorReading<TelemetrySample> SensorSync::flight_state(std::int64_t t) const {
  SensorReading<TelemetrySample> out;
  const std::vector<TelemetrySample>& s = telemetry_;
  if (!s.empty() && t > s.back().t && t - s.back().t <= config_.telemetry_hold_us) {
    out.status = SensorStatus::ready;
    out.value = s.back();
    return out;
  }
  if (s.empty() || t > s.back().t) {
    out.status = SensorStatus::wait;
    return out;
  }
  if (t < s.front().t) return out;  // gap
  const auto it =
      std::lower_bound(s.begin(), s.end(), t, [](const TelemetrySample& x, std::int64_t v) { return x.t < v; });
  out.status = SensorStatus::ready;
  if (it->t == t) {
    out.value = *it;
    return out;
  }
  const TelemetrySample& b = *it;
  const TelemetrySample& a = *std::prev(it);
  if (b.t - a.t > config_.max_telemetry_gap_us) {
    out.status = SensorStatus::gap;
    return out;
  }
  const double f = static_cast<double>(t - a.t) / static_cast<double>(b.t - a.t);
  TelemetrySample& v = out.value;
  v.t = t;
  v.airspeed = a.airspeed + f * (b.airspeed - a.airspeed);
  // Angles the short way round: from 179 to -179 degrees is 2 degrees, not 358 (a heading
  // through south; a roll through inverted, a quadrotor's flip). The pitch stays within 90.
  const auto turned = [f](double x, double y) {
    return std::remainder(x + f * std::remainder(y - x, 2 * std::numbers::pi), 2 * std::numbers::pi);
  };
  v.roll = turned(a.roll, b.roll);
  v.pitch = a.pitch + f * (b.pitch - a.pitch);
  const auto blend = [f](const std::optional<double>& x, const std::optional<double>& y) -> std::optional<double> {
    if (!x || !y) return std::nullopt;
    return *x + f * (*y - *x);
  };
  v.groundspeed = blend(a.groundspeed, b.groundspeed);
  v.vn = blend(a.vn, b.vn);
  v.ve = blend(a.ve, b.ve);
  v.vd = blend(a.vd, b.vd);
  if (a.yaw && b.yaw) v.yaw = turned(*a.yaw, *b.yaw);
  return out;
}

}  // namespace evalt
