#include "evalt/mavlink/altitude_output.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "evalt/core/error.hpp"

namespace evalt::mavlink {
namespace {

std::uint16_t centimetres(double metres) {
  const double cm = std::round(metres * 100);
  return static_cast<std::uint16_t>(std::clamp(std::isfinite(cm) ? cm : 0.0, 0.0, 65535.0));
}

}  // namespace

void SentMessages::add(std::span<const std::uint8_t> frame) noexcept {
  std::optional<std::uint32_t> id;
  if (frame.size() >= header_bytes_v2 && frame[0] == stx_v2) {
    id = static_cast<std::uint32_t>(frame[7] | (frame[8] << 8) | (frame[9] << 16));
  } else if (frame.size() >= header_bytes_v1 && frame[0] == stx_v1) {
    id = frame[5];
  }
  if (id == DistanceSensor::id) {
    ++distance_sensor;
  } else if (id == Odometry::id) {
    ++odometry;
  } else if (id == Heartbeat::id) {
    ++heartbeat;
  } else {
    ++other;
  }
}

std::string sent_messages_text(const SentMessages& s) {
  std::string text = std::to_string(s.distance_sensor) + " DISTANCE_SENSOR, " + std::to_string(s.odometry) +
                     " ODOMETRY, " + std::to_string(s.heartbeat) + " HEARTBEAT";
  if (s.other > 0) text += ", " + std::to_string(s.other) + " other";
  return text;
}

std::string tilt_warning(std::int64_t tilted, std::int64_t estimates) {
  if (tilted <= 0) return {};
  return std::to_string(tilted) + " of " + std::to_string(estimates) +
         " estimates sent no DISTANCE_SENSOR: the tilt was beyond 60 degrees, where the body's down axis barely "
         "meets the ground";
}

Heartbeat companion_heartbeat() noexcept {
  return {.custom_mode = 0,
          .type = values::mav_type_onboard_controller,
          .autopilot = values::mav_autopilot_invalid,
          .base_mode = 0,
          .system_status = values::mav_state_active};
}

AltitudeOutput::AltitudeOutput(Config config)
    : config_(config), writer_(config.system_id, config.component_id, config.version == 1 ? 1 : 2) {
  if (!config_.distance_sensor && !config_.odometry)
    throw ConfigError("mavlink: send DISTANCE_SENSOR, ODOMETRY or both");
  if (config_.system_id == 0 || config_.component_id == 0)
    throw ConfigError("mavlink: system and component ids are 1..255 (0 is a broadcast address)");
  if (!(config_.min_distance_m > 0 && config_.min_distance_m < config_.max_distance_m &&
        config_.max_distance_m <= 655.35)) {
    throw ConfigError("mavlink: the distance sensor's range must satisfy 0 < min < max <= 655.35 m");
  }
  if (config_.heartbeat_period_us < 1'000 || config_.heartbeat_period_us > 60'000'000)
    throw ConfigError("mavlink: the heartbeat period must be 1 ms .. 60 s");
  if (config_.version != 1 && config_.version != 2) throw ConfigError("mavlink: the version must be 1 or 2");
  if (config_.version == 1 && config_.odometry) throw ConfigError("mavlink: MAVLink 1 cannot carry ODOMETRY");
}

void AltitudeOutput::heartbeat_until(std::int64_t t_us, Send send) {
  if (!next_heartbeat_us_) {
    boot_us_ = t_us;
    next_heartbeat_us_ = t_us;
  }
  // The heartbeats of a gap between estimates are sent, up to a minute's; after a longer one
  // (a clock jump, a paused replay) one heartbeat says the component is back.
  if (t_us > *next_heartbeat_us_ && static_cast<std::uint64_t>(t_us) - static_cast<std::uint64_t>(*next_heartbeat_us_) >
                                        60 * static_cast<std::uint64_t>(config_.heartbeat_period_us)) {
    *next_heartbeat_us_ = t_us;
  }
  while (*next_heartbeat_us_ <= t_us) {
    send(*next_heartbeat_us_, writer_.encode(companion_heartbeat()));
    const std::int64_t next = *next_heartbeat_us_;
    *next_heartbeat_us_ =
        next > INT64_MAX - config_.heartbeat_period_us ? INT64_MAX : next + config_.heartbeat_period_us;
    if (next == INT64_MAX) break;
  }
}

void AltitudeOutput::publish(const AltitudeEstimate& e, Send send) {
  heartbeat_until(e.ready_us, send);
  ++estimates_;
  if (config_.distance_sensor) send_range(e, send);
  if (config_.odometry) send_height(e, send);
}

void AltitudeOutput::send_range(const AltitudeEstimate& e, Send send) {
  double cos_tilt = 1;
  if (e.roll_rad && e.pitch_rad) cos_tilt = std::cos(*e.roll_rad) * std::cos(*e.pitch_rad);
  // Past 60 degrees of tilt the body's down axis barely meets the ground: no range to send.
  if (!(cos_tilt >= 0.5)) {
    ++tilted_;
    return;
  }
  const double range_m = e.altitude_m / cos_tilt, sigma_cm = 100 * e.sigma_m / cos_tilt;
  DistanceSensor d;
  const std::int64_t since_boot_ms = std::max<std::int64_t>(e.t_us - *boot_us_, 0) / 1000;
  d.time_boot_ms = static_cast<std::uint32_t>(static_cast<std::uint64_t>(since_boot_ms) & 0xFFFFFFFFu);
  d.min_distance = centimetres(config_.min_distance_m);
  d.max_distance = centimetres(config_.max_distance_m);
  d.current_distance = centimetres(range_m);
  d.type = values::mav_distance_sensor_unknown;
  d.id_ = config_.sensor_id;
  d.orientation = values::sensor_rotation_pitch_270;
  d.covariance = std::isfinite(sigma_cm)
                     ? static_cast<std::uint8_t>(std::clamp(std::round(sigma_cm * sigma_cm), 0.0, 254.0))
                     : 255;
  send(e.ready_us, writer_.encode(d));
}

void AltitudeOutput::send_height(const AltitudeEstimate& e, Send send) {
  Odometry o;
  o.time_usec = static_cast<std::uint64_t>(std::max<std::int64_t>(e.synced_t_us.value_or(e.t_us), 0));
  o.frame_id = values::mav_frame_local_frd;
  o.child_frame_id = values::mav_frame_body_frd;
  // PX4 takes a vision position only when all three axes are finite: x and y are 0 with a
  // variance that says they carry nothing.
  o.x = o.y = 0;
  o.z = static_cast<float>(-e.altitude_m);
  o.q = {unknown, unknown, unknown, unknown};
  o.vx = o.vy = o.vz = o.rollspeed = o.pitchspeed = o.yawspeed = unknown;
  o.pose_covariance.fill(0);
  for (const std::size_t i : values::covariance_diagonal) o.pose_covariance[i] = unknown;
  o.pose_covariance[0] = o.pose_covariance[6] = unknown_position_variance;
  o.pose_covariance[11] = static_cast<float>(e.sigma_m * e.sigma_m);
  o.velocity_covariance.fill(unknown);
  o.estimator_type = values::mav_estimator_type_vision;
  send(e.ready_us, writer_.encode(o));
}

}  // namespace evalt::mavlink
