#include "evalt/mavlink/messages.hpp"

#include <stdexcept>

namespace evalt::mavlink {

// Each pack and unpack lists the fields in wire order: the base fields by the size of their
// type (8, 4, 2, 1 bytes; stable within a size), then the extensions as declared.

void Heartbeat::pack(PayloadWriter& w) const {
  w.put(custom_mode);
  w.put(type);
  w.put(autopilot);
  w.put(base_mode);
  w.put(system_status);
  w.put(mavlink_version);
}
Heartbeat Heartbeat::unpack(PayloadReader r) {
  Heartbeat m;
  m.custom_mode = r.get<std::uint32_t>();
  m.type = r.get<std::uint8_t>();
  m.autopilot = r.get<std::uint8_t>();
  m.base_mode = r.get<std::uint8_t>();
  m.system_status = r.get<std::uint8_t>();
  m.mavlink_version = r.get<std::uint8_t>();
  return m;
}

void SystemTime::pack(PayloadWriter& w) const {
  w.put(time_unix_usec);
  w.put(time_boot_ms);
}
SystemTime SystemTime::unpack(PayloadReader r) {
  SystemTime m;
  m.time_unix_usec = r.get<std::uint64_t>();
  m.time_boot_ms = r.get<std::uint32_t>();
  return m;
}

void Attitude::pack(PayloadWriter& w) const {
  w.put(time_boot_ms);
  for (const float f : {roll, pitch, yaw, rollspeed, pitchspeed, yawspeed}) w.put(f);
}
Attitude Attitude::unpack(PayloadReader r) {
  Attitude m;
  m.time_boot_ms = r.get<std::uint32_t>();
  for (float* f : {&m.roll, &m.pitch, &m.yaw, &m.rollspeed, &m.pitchspeed, &m.yawspeed}) *f = r.get<float>();
  return m;
}

void LocalPositionNed::pack(PayloadWriter& w) const {
  w.put(time_boot_ms);
  for (const float f : {x, y, z, vx, vy, vz}) w.put(f);
}
LocalPositionNed LocalPositionNed::unpack(PayloadReader r) {
  LocalPositionNed m;
  m.time_boot_ms = r.get<std::uint32_t>();
  for (float* f : {&m.x, &m.y, &m.z, &m.vx, &m.vy, &m.vz}) *f = r.get<float>();
  return m;
}

void AttitudeQuaternion::pack(PayloadWriter& w) const {
  w.put(time_boot_ms);
  for (const float f : {q1, q2, q3, q4, rollspeed, pitchspeed, yawspeed}) w.put(f);
  w.put(repr_offset_q);
}
AttitudeQuaternion AttitudeQuaternion::unpack(PayloadReader r) {
  AttitudeQuaternion m;
  m.time_boot_ms = r.get<std::uint32_t>();
  for (float* f : {&m.q1, &m.q2, &m.q3, &m.q4, &m.rollspeed, &m.pitchspeed, &m.yawspeed}) *f = r.get<float>();
  r.get(m.repr_offset_q);
  return m;
}

void VfrHud::pack(PayloadWriter& w) const {
  for (const float f : {airspeed, groundspeed, alt, climb}) w.put(f);
  w.put(heading);
  w.put(throttle);
}
VfrHud VfrHud::unpack(PayloadReader r) {
  VfrHud m;
  for (float* f : {&m.airspeed, &m.groundspeed, &m.alt, &m.climb}) *f = r.get<float>();
  m.heading = r.get<std::int16_t>();
  m.throttle = r.get<std::uint16_t>();
  return m;
}

void VisionPositionEstimate::pack(PayloadWriter& w) const {
  w.put(usec);
  for (const float f : {x, y, z, roll, pitch, yaw}) w.put(f);
  w.put(covariance);
  w.put(reset_counter);
}
VisionPositionEstimate VisionPositionEstimate::unpack(PayloadReader r) {
  VisionPositionEstimate m;
  m.usec = r.get<std::uint64_t>();
  for (float* f : {&m.x, &m.y, &m.z, &m.roll, &m.pitch, &m.yaw}) *f = r.get<float>();
  r.get(m.covariance);
  m.reset_counter = r.get<std::uint8_t>();
  return m;
}

void HighresImu::pack(PayloadWriter& w) const {
  w.put(time_usec);
  for (const float f : {xacc, yacc, zacc, xgyro, ygyro, zgyro, xmag, ymag, zmag, abs_pressure, diff_pressure,
                        pressure_alt, temperature}) {
    w.put(f);
  }
  w.put(fields_updated);
  w.put(id_);
}
HighresImu HighresImu::unpack(PayloadReader r) {
  HighresImu m;
  m.time_usec = r.get<std::uint64_t>();
  for (float* f : {&m.xacc, &m.yacc, &m.zacc, &m.xgyro, &m.ygyro, &m.zgyro, &m.xmag, &m.ymag, &m.zmag, &m.abs_pressure,
                   &m.diff_pressure, &m.pressure_alt, &m.temperature}) {
    *f = r.get<float>();
  }
  m.fields_updated = r.get<std::uint16_t>();
  m.id_ = r.get<std::uint8_t>();
  return m;
}

void Timesync::pack(PayloadWriter& w) const {
  w.put(tc1);
  w.put(ts1);
  w.put(target_system);
  w.put(target_component);
}
Timesync Timesync::unpack(PayloadReader r) {
  Timesync m;
  m.tc1 = r.get<std::int64_t>();
  m.ts1 = r.get<std::int64_t>();
  m.target_system = r.get<std::uint8_t>();
  m.target_component = r.get<std::uint8_t>();
  return m;
}

void DistanceSensor::pack(PayloadWriter& w) const {
  w.put(time_boot_ms);
  w.put(min_distance);
  w.put(max_distance);
  w.put(current_distance);
  w.put(type);
  w.put(id_);
  w.put(orientation);
  w.put(covariance);
  w.put(horizontal_fov);
  w.put(vertical_fov);
  w.put(quaternion);
  w.put(signal_quality);
}
DistanceSensor DistanceSensor::unpack(PayloadReader r) {
  DistanceSensor m;
  m.time_boot_ms = r.get<std::uint32_t>();
  m.min_distance = r.get<std::uint16_t>();
  m.max_distance = r.get<std::uint16_t>();
  m.current_distance = r.get<std::uint16_t>();
  m.type = r.get<std::uint8_t>();
  m.id_ = r.get<std::uint8_t>();
  m.orientation = r.get<std::uint8_t>();
  m.covariance = r.get<std::uint8_t>();
  m.horizontal_fov = r.get<float>();
  m.vertical_fov = r.get<float>();
  r.get(m.quaternion);
  m.signal_quality = r.get<std::uint8_t>();
  return m;
}

void Odometry::pack(PayloadWriter& w) const {
  w.put(time_usec);
  for (const float f : {x, y, z}) w.put(f);
  w.put(q);
  for (const float f : {vx, vy, vz, rollspeed, pitchspeed, yawspeed}) w.put(f);
  w.put(pose_covariance);
  w.put(velocity_covariance);
  w.put(frame_id);
  w.put(child_frame_id);
  w.put(reset_counter);
  w.put(estimator_type);
  w.put(quality);
}
Odometry Odometry::unpack(PayloadReader r) {
  Odometry m;
  m.time_usec = r.get<std::uint64_t>();
  for (float* f : {&m.x, &m.y, &m.z}) *f = r.get<float>();
  r.get(m.q);
  for (float* f : {&m.vx, &m.vy, &m.vz, &m.rollspeed, &m.pitchspeed, &m.yawspeed}) *f = r.get<float>();
  r.get(m.pose_covariance);
  r.get(m.velocity_covariance);
  m.frame_id = r.get<std::uint8_t>();
  m.child_frame_id = r.get<std::uint8_t>();
  m.reset_counter = r.get<std::uint8_t>();
  m.estimator_type = r.get<std::uint8_t>();
  m.quality = r.get<std::int8_t>();
  return m;
}

std::optional<std::uint8_t> crc_extra_of(std::uint32_t message_id) noexcept {
  switch (message_id) {
    case Heartbeat::id:
      return Heartbeat::crc_extra;
    case SystemTime::id:
      return SystemTime::crc_extra;
    case Attitude::id:
      return Attitude::crc_extra;
    case LocalPositionNed::id:
      return LocalPositionNed::crc_extra;
    case AttitudeQuaternion::id:
      return AttitudeQuaternion::crc_extra;
    case VfrHud::id:
      return VfrHud::crc_extra;
    case VisionPositionEstimate::id:
      return VisionPositionEstimate::crc_extra;
    case HighresImu::id:
      return HighresImu::crc_extra;
    case Timesync::id:
      return Timesync::crc_extra;
    case DistanceSensor::id:
      return DistanceSensor::crc_extra;
    case Odometry::id:
      return Odometry::crc_extra;
    default:
      return std::nullopt;
  }
}

FrameWriter::FrameWriter(std::uint8_t system_id, std::uint8_t component_id, int version)
    : system_id_(system_id), component_id_(component_id), version_(version) {
  if (version != 1 && version != 2) throw std::invalid_argument("mavlink: the version must be 1 or 2");
}

std::string_view message_name(std::uint32_t message_id) noexcept {
  switch (message_id) {
    case Heartbeat::id: return "HEARTBEAT";
    case SystemTime::id: return "SYSTEM_TIME";
    case Attitude::id: return "ATTITUDE";
    case LocalPositionNed::id: return "LOCAL_POSITION_NED";
    case AttitudeQuaternion::id: return "ATTITUDE_QUATERNION";
    case VfrHud::id: return "VFR_HUD";
    case VisionPositionEstimate::id: return "VISION_POSITION_ESTIMATE";
    case HighresImu::id: return "HIGHRES_IMU";
    case Timesync::id: return "TIMESYNC";
    case DistanceSensor::id: return "DISTANCE_SENSOR";
    case Odometry::id: return "ODOMETRY";
    default: return {};
  }
}

}  // namespace evalt::mavlink
