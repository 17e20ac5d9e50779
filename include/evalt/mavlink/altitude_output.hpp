#pragma once
/// @file
/// The altitude estimate as an autopilot takes it over MAVLink: DISTANCE_SENSOR (a downward
/// range finder), ODOMETRY (an external vision height), or both, with a HEARTBEAT every
/// second so that the autopilot and ground stations see the component.

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "evalt/core/function_ref.hpp"
#include "evalt/mavlink/messages.hpp"

namespace evalt::mavlink {

/// One estimate to send.
struct AltitudeEstimate {
  std::int64_t t_us = 0;      ///< when it was measured (a slice's mid-time), on the flight's clock
  std::int64_t ready_us = 0;  ///< when it was ready to go out (the slice's end)
  double altitude_m = 0;      ///< above the ground
  double sigma_m = 0;         ///< its standard deviation
  /// The body's attitude at `t_us`, rad: a range finder measures along the body's down axis,
  /// and the autopilot tilts its range back to a height.
  std::optional<double> roll_rad, pitch_rad;
  /// The same instant on the clock the autopilot knows through TIMESYNC (live: ours, us), for
  /// ODOMETRY.time_usec; none: `t_us` (an offline run, whose .tlog is on the flight's clock).
  std::optional<std::int64_t> synced_t_us = std::nullopt;
};

/// AltitudeOutput's parameters.
struct AltitudeOutputConfig {
  bool distance_sensor = true;
  bool odometry = false;
  /// The vehicle's system id (a companion computer shares the autopilot's), 1..255.
  std::uint8_t system_id = 1;
  /// MAV_COMP_ID_VISUAL_INERTIAL_ODOMETRY, 1..255.
  std::uint8_t component_id = values::comp_id_visual_inertial_odometry;
  std::uint8_t sensor_id = 0;  ///< DISTANCE_SENSOR.id: the range finder's instance
  /// DISTANCE_SENSOR's valid range, m (0 < min < max <= 655.35): an autopilot ignores ranges outside it.
  double min_distance_m = 0.3, max_distance_m = 300;
  std::int64_t heartbeat_period_us = 1'000'000;  ///< 1 ms .. 60 s
  int version = 2;                               ///< MAVLink 1 cannot carry ODOMETRY (its id is over 255)
};

/// The frames that went out, by message (each counted from its id as encoded).
struct SentMessages {
  std::int64_t distance_sensor = 0, odometry = 0, heartbeat = 0, other = 0;
  /// Counts one whole frame as `FrameWriter` encodes it; bytes that are no frame count as other.
  void add(std::span<const std::uint8_t> frame) noexcept;
  std::int64_t frames() const noexcept { return distance_sensor + odometry + heartbeat + other; }
};

/// "3 DISTANCE_SENSOR, 3 ODOMETRY, 2 HEARTBEAT" (and "1 other" when there were others).
std::string sent_messages_text(const SentMessages& sent);

/// The warning for `tilted` of `estimates` estimates that sent no DISTANCE_SENSOR because the
/// tilt was beyond 60 degrees; empty when none.
std::string tilt_warning(std::int64_t tilted, std::int64_t estimates);

/// ODOMETRY's variance of x and y, m^2: the axes it does not measure.
inline constexpr float unknown_position_variance = 1e6f;

/// The HEARTBEAT of evalt's component: an onboard controller, no autopilot, active.
Heartbeat companion_heartbeat() noexcept;

/// Turns estimates into frames. DISTANCE_SENSOR carries the range along the body's down axis,
/// altitude / (cos roll cos pitch), since the autopilot multiplies a downward range by that
/// cosine (the altitude itself when no attitude is known; nothing past 60 degrees of tilt),
/// and its variance in cm^2, at most 254 (15.9 cm: the byte holds no more; 255 means
/// unknown). ODOMETRY carries z = -altitude in a local FRD frame with its variance in
/// `pose_covariance[11]`; x and y are 0 with a variance of `unknown_position_variance` (PX4
/// drops a vision position with a NaN axis), the attitude and the velocities NaN. A
/// heartbeat goes out every `heartbeat_period_us` of the flight's clock (those of a gap between
/// estimates too, up to a minute's; after a longer gap, one).
/// Times: DISTANCE_SENSOR.time_boot_ms counts from the first frame this output made (PX4 stamps
/// a range on arrival); ODOMETRY.time_usec is `synced_t_us`, else the flight's clock.
class AltitudeOutput {
public:
  using Config = AltitudeOutputConfig;
  /// Takes each frame with the time it goes out, on the flight's clock.
  using Send = FunctionRef<void(std::int64_t t_us, std::span<const std::uint8_t> frame)>;

  /// Validates the config; throws `ConfigError`.
  explicit AltitudeOutput(Config config = {});

  /// The heartbeats due up to `estimate.ready_us`, then the estimate's messages at that time.
  void publish(const AltitudeEstimate& estimate, Send send);
  /// The heartbeats due up to `t_us` (while no estimate comes).
  void heartbeat_until(std::int64_t t_us, Send send);

  /// Another message of this component (TIMESYNC, SYSTEM_TIME), in the same sequence.
  template <class Message>
  std::span<const std::uint8_t> encode(const Message& message) {
    return writer_.encode(message);
  }

  const Config& config() const noexcept { return config_; }
  /// Estimates published, and those of them that sent no DISTANCE_SENSOR because the tilt was
  /// beyond 60 degrees (with DISTANCE_SENSOR alone, nothing went out for them).
  std::int64_t estimates() const noexcept { return estimates_; }
  std::int64_t tilted() const noexcept { return tilted_; }

private:
  void send_range(const AltitudeEstimate& e, Send send);
  void send_height(const AltitudeEstimate& e, Send send);

  Config config_;
  FrameWriter writer_;
  std::optional<std::int64_t> boot_us_, next_heartbeat_us_;
  std::int64_t estimates_ = 0, tilted_ = 0;
};

}  // namespace evalt::mavlink
