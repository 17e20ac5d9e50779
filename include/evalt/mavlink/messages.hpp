#pragma once
/// @file
/// The MAVLink common-set messages evalt sends and reads, with the field names, types and units
/// of the published message definitions (common.xml, minimal.xml). Each message knows its id,
/// its CRC_EXTRA and its payload lengths (`base_length`: the fields before the definition's
/// extensions, all that MAVLink 1 carries); `pack` writes and `unpack` reads the fields in wire
/// order. Floats that the definitions allow as "unknown" are NaN.

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string_view>

#include "evalt/mavlink/frame.hpp"
#include "evalt/mavlink/payload.hpp"

namespace evalt::mavlink {

inline constexpr float unknown = std::numeric_limits<float>::quiet_NaN();

/// Enum values of the definitions that evalt uses.
namespace values {
inline constexpr std::uint8_t mav_type_onboard_controller = 18;
inline constexpr std::uint8_t mav_autopilot_invalid = 8;
inline constexpr std::uint8_t mav_state_active = 4;
inline constexpr std::uint8_t mavlink_version = 3;  ///< HEARTBEAT.mavlink_version: the protocol's XML version
inline constexpr std::uint8_t comp_id_autopilot = 1;
inline constexpr std::uint8_t comp_id_visual_inertial_odometry = 197;
inline constexpr std::uint8_t mav_distance_sensor_unknown = 4;
inline constexpr std::uint8_t sensor_rotation_pitch_270 = 25;  ///< facing down
inline constexpr std::uint8_t mav_frame_local_ned = 1;
inline constexpr std::uint8_t mav_frame_body_frd = 12;
inline constexpr std::uint8_t mav_frame_local_frd = 20;
inline constexpr std::uint8_t mav_estimator_type_vision = 2;
/// Index of each variance in a 21-float covariance (the 6x6 matrix's upper triangle, row by
/// row): x, y, z, roll, pitch, yaw.
inline constexpr std::array<std::size_t, 6> covariance_diagonal{0, 6, 11, 15, 18, 20};
}  // namespace values

struct Heartbeat {
  static constexpr std::uint32_t id = 0;
  static constexpr std::uint8_t crc_extra = 50;
  static constexpr std::size_t base_length = 9, length = 9;
  std::uint32_t custom_mode = 0;
  std::uint8_t type = 0, autopilot = 0, base_mode = 0, system_status = 0;
  std::uint8_t mavlink_version = values::mavlink_version;
  void pack(PayloadWriter& w) const;
  static Heartbeat unpack(PayloadReader r);
};

struct SystemTime {
  static constexpr std::uint32_t id = 2;
  static constexpr std::uint8_t crc_extra = 137;
  static constexpr std::size_t base_length = 12, length = 12;
  std::uint64_t time_unix_usec = 0;  ///< us
  std::uint32_t time_boot_ms = 0;
  void pack(PayloadWriter& w) const;
  static SystemTime unpack(PayloadReader r);
};

struct Attitude {
  static constexpr std::uint32_t id = 30;
  static constexpr std::uint8_t crc_extra = 39;
  static constexpr std::size_t base_length = 28, length = 28;
  std::uint32_t time_boot_ms = 0;
  float roll = 0, pitch = 0, yaw = 0;                 ///< rad
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;  ///< rad/s
  void pack(PayloadWriter& w) const;
  static Attitude unpack(PayloadReader r);
};

struct LocalPositionNed {
  static constexpr std::uint32_t id = 32;
  static constexpr std::uint8_t crc_extra = 185;
  static constexpr std::size_t base_length = 28, length = 28;
  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0;     ///< m, north-east-down from the local origin
  float vx = 0, vy = 0, vz = 0;  ///< m/s, north-east-down: the ground velocity
  void pack(PayloadWriter& w) const;
  static LocalPositionNed unpack(PayloadReader r);
};

struct AttitudeQuaternion {
  static constexpr std::uint32_t id = 31;
  static constexpr std::uint8_t crc_extra = 246;
  static constexpr std::size_t base_length = 32, length = 48;
  std::uint32_t time_boot_ms = 0;
  float q1 = 1, q2 = 0, q3 = 0, q4 = 0;  ///< w, x, y, z
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;
  std::array<float, 4> repr_offset_q{};  ///< extension
  void pack(PayloadWriter& w) const;
  static AttitudeQuaternion unpack(PayloadReader r);
};

struct VfrHud {
  static constexpr std::uint32_t id = 74;
  static constexpr std::uint8_t crc_extra = 20;
  static constexpr std::size_t base_length = 20, length = 20;
  float airspeed = 0, groundspeed = 0;  ///< m/s
  float alt = 0;                        ///< m, above mean sea level
  float climb = 0;                      ///< m/s
  std::int16_t heading = 0;             ///< degrees, 0 north
  std::uint16_t throttle = 0;           ///< %
  void pack(PayloadWriter& w) const;
  static VfrHud unpack(PayloadReader r);
};

struct VisionPositionEstimate {
  static constexpr std::uint32_t id = 102;
  static constexpr std::uint8_t crc_extra = 158;
  static constexpr std::size_t base_length = 32, length = 117;
  std::uint64_t usec = 0;
  float x = 0, y = 0, z = 0, roll = 0, pitch = 0, yaw = 0;
  std::array<float, 21> covariance{};  ///< extension
  std::uint8_t reset_counter = 0;      ///< extension
  void pack(PayloadWriter& w) const;
  static VisionPositionEstimate unpack(PayloadReader r);
};

struct HighresImu {
  static constexpr std::uint32_t id = 105;
  static constexpr std::uint8_t crc_extra = 93;
  static constexpr std::size_t base_length = 62, length = 63;
  std::uint64_t time_usec = 0;
  float xacc = 0, yacc = 0, zacc = 0;         ///< m/s^2
  float xgyro = 0, ygyro = 0, zgyro = 0;      ///< rad/s
  float xmag = 0, ymag = 0, zmag = 0;         ///< gauss
  float abs_pressure = 0, diff_pressure = 0;  ///< hPa
  float pressure_alt = 0;
  float temperature = 0;  ///< degrees C
  std::uint16_t fields_updated = 0;
  std::uint8_t id_ = 0;  ///< the IMU's index (the definition's `id`), extension
  void pack(PayloadWriter& w) const;
  static HighresImu unpack(PayloadReader r);
};

struct Timesync {
  static constexpr std::uint32_t id = 111;
  static constexpr std::uint8_t crc_extra = 34;
  static constexpr std::size_t base_length = 16, length = 18;
  std::int64_t tc1 = 0;                                  ///< ns; 0 in a request
  std::int64_t ts1 = 0;                                  ///< ns
  std::uint8_t target_system = 0, target_component = 0;  ///< extensions
  void pack(PayloadWriter& w) const;
  static Timesync unpack(PayloadReader r);
};

struct DistanceSensor {
  static constexpr std::uint32_t id = 132;
  static constexpr std::uint8_t crc_extra = 85;
  static constexpr std::size_t base_length = 14, length = 39;
  std::uint32_t time_boot_ms = 0;
  std::uint16_t min_distance = 0, max_distance = 0, current_distance = 0;  ///< cm
  std::uint8_t type = 0;
  std::uint8_t id_ = 0;  ///< the sensor's instance (the definition's `id`)
  std::uint8_t orientation = 0;
  std::uint8_t covariance = 255;               ///< the variance, cm^2; 255 unknown
  float horizontal_fov = 0, vertical_fov = 0;  ///< rad, extensions
  std::array<float, 4> quaternion{};           ///< extension
  std::uint8_t signal_quality = 0;             ///< %, extension; 0 unknown, 1 invalid, 100 perfect
  void pack(PayloadWriter& w) const;
  static DistanceSensor unpack(PayloadReader r);
};

struct Odometry {
  static constexpr std::uint32_t id = 331;
  static constexpr std::uint8_t crc_extra = 91;
  static constexpr std::size_t base_length = 230, length = 233;
  std::uint64_t time_usec = 0;
  float x = 0, y = 0, z = 0;  ///< m, in `frame_id`
  std::array<float, 4> q{1, 0, 0, 0};
  float vx = 0, vy = 0, vz = 0;  ///< m/s, in `child_frame_id`
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;
  std::array<float, 21> pose_covariance{}, velocity_covariance{};
  std::uint8_t frame_id = 0, child_frame_id = 0;
  std::uint8_t reset_counter = 0, estimator_type = 0;  ///< extensions
  std::int8_t quality = 0;                             ///< %, extension; -1 failed, 0 unknown
  void pack(PayloadWriter& w) const;
  static Odometry unpack(PayloadReader r);
};

/// The CRC_EXTRA of the messages above; none for any other id.
std::optional<std::uint8_t> crc_extra_of(std::uint32_t message_id) noexcept;
/// The definitions' name of a message evalt knows ("HEARTBEAT"); empty for any other.
std::string_view message_name(std::uint32_t message_id) noexcept;

/// `message` from `frame`, or none when the frame holds another message.
template <class Message>
std::optional<Message> decode(const Frame& frame) {
  if (frame.header.message_id != Message::id) return std::nullopt;
  return Message::unpack(PayloadReader(frame.payload));
}

/// Encodes messages as one component: its ids and its sequence numbers.
class FrameWriter {
public:
  FrameWriter(std::uint8_t system_id, std::uint8_t component_id, int version = 2);

  /// The frame of `message`, valid until the next call.
  template <class Message>
  std::span<const std::uint8_t> encode(const Message& message) {
    PayloadWriter w;
    message.pack(w);
    const std::size_t n = version_ == 1 ? Message::base_length : Message::length;
    const FrameHeader header{.version = version_,
                             .sequence = sequence_++,
                             .system_id = system_id_,
                             .component_id = component_id_,
                             .message_id = Message::id};
    return std::span(buffer_).first(encode_frame(header, std::span(w.bytes()).first(n), Message::crc_extra, buffer_));
  }

private:
  std::uint8_t system_id_, component_id_;
  int version_;
  std::uint8_t sequence_ = 0;
  std::array<std::uint8_t, max_frame_bytes> buffer_{};
};

}  // namespace evalt::mavlink
