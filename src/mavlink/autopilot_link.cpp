#include "evalt/mavlink/autopilot_link.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace evalt::mavlink {

Timesync ClockSync::request(std::int64_t local_ns) const noexcept { return {.tc1 = 0, .ts1 = local_ns}; }

std::optional<Timesync> ClockSync::on_timesync(const Timesync& m, const FrameHeader& from, std::int64_t local_ns) {
  if (m.tc1 == 0) {
    return Timesync{
        .tc1 = local_ns, .ts1 = m.ts1, .target_system = from.system_id, .target_component = from.component_id};
  }
  // An answer: ours when it is addressed to us (or to everyone, from a MAVLink 1 sender) and
  // echoes a time we could have sent within the last 10 s (compared, not subtracted: the
  // numbers come off the wire).
  const bool for_us = (m.target_system == 0 && m.target_component == 0) ||
                      (m.target_system == system_id_ && m.target_component == component_id_);
  constexpr std::int64_t ten_s = 10'000'000'000;
  if (!for_us || m.ts1 > local_ns || local_ns < INT64_MIN + ten_s || m.ts1 < local_ns - ten_s) return std::nullopt;
  const std::int64_t round_trip = local_ns - m.ts1;
  // The answer was stamped about halfway through the round trip.
  const long double offset =
      static_cast<long double>(m.tc1) - 0.5L * (static_cast<long double>(m.ts1) + static_cast<long double>(local_ns));
  if (!(std::fabs(offset) < 4.6e18L)) return std::nullopt;  // beyond 2^62 ns: no clock
  const Answer answer{static_cast<std::int64_t>(std::llround(offset)), round_trip};
  ++answers_;
  if (kept_ > 0) {
    const Answer& best = recent_[best_];
    const std::int64_t tolerance = 10'000'000 + best.round_trip_ns + round_trip;
    const long double apart = static_cast<long double>(answer.offset_ns) - static_cast<long double>(best.offset_ns);
    if (std::fabs(apart) > static_cast<long double>(tolerance)) {
      kept_ = next_ = 0;
      ++resets_;
    }
  }
  recent_[next_] = answer;
  next_ = (next_ + 1) % recent_.size();
  kept_ = std::min(kept_ + 1, recent_.size());
  best_ = 0;
  for (std::size_t k = 1; k < kept_; ++k) {
    if (recent_[k].round_trip_ns < recent_[best_].round_trip_ns) best_ = k;
  }
  return std::nullopt;
}

template <class Sample>
bool AutopilotInput::refused(const Sample& sample) {
  std::string why = evalt::implausible(sample);
  if (why.empty()) return false;
  if (implausible_++ == 0) first_implausible_ = std::move(why);
  return true;
}

AutopilotInput::Samples AutopilotInput::on_frame(const Frame& f) {
  Samples out;
  if (f.header.system_id != system_id_ || f.header.component_id != component_id_) return out;
  if (const auto hud = decode<VfrHud>(f)) {
    hud_ = *hud;
  } else if (const auto p = decode<LocalPositionNed>(f)) {
    position_ = *p;
  } else if (const auto imu = decode<HighresImu>(f)) {
    for (const float v : {imu->xgyro, imu->ygyro, imu->zgyro, imu->xacc, imu->yacc, imu->zacc}) {
      if (!std::isfinite(v)) return out;  // a sensor that failed: no sample rather than a wrong one
    }
    const ImuSample sample{.t = static_cast<std::int64_t>(std::min<std::uint64_t>(imu->time_usec, INT64_MAX)),
                           .gx = imu->xgyro,
                           .gy = imu->ygyro,
                           .gz = imu->zgyro,
                           .ax = imu->xacc,
                           .ay = imu->yacc,
                           .az = imu->zacc};
    if (!refused(sample)) out.imu = sample;
  } else if (const auto a = decode<Attitude>(f)) {
    if (!hud_ || !std::isfinite(hud_->airspeed)) {
      ++without_airspeed_;
      return out;
    }
    if (!std::isfinite(a->roll) || !std::isfinite(a->pitch)) return out;
    TelemetrySample t;
    t.t = static_cast<std::int64_t>(a->time_boot_ms) * 1000;
    t.airspeed = hud_->airspeed;
    t.roll = a->roll;
    t.pitch = a->pitch;
    if (std::isfinite(a->yaw)) t.yaw = a->yaw;
    if (std::isfinite(hud_->groundspeed)) t.groundspeed = hud_->groundspeed;
    if (position_ &&
        std::abs(static_cast<std::int64_t>(a->time_boot_ms) - static_cast<std::int64_t>(position_->time_boot_ms)) <=
            500 &&
        std::isfinite(position_->vx) && std::isfinite(position_->vy) && std::isfinite(position_->vz)) {
      t.vn = position_->vx;
      t.ve = position_->vy;
      t.vd = position_->vz;
    }
    if (!refused(t)) out.telemetry = t;
  }
  return out;
}

}  // namespace evalt::mavlink
