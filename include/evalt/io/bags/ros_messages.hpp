#pragma once
/// @file
/// The ROS messages evalt reads from bags, decoded from either serialization:
/// - ROS 1: packed little-endian, no padding; `time` is uint32 sec + uint32 nsec; strings and
///   variable arrays have a uint32 length prefix; std_msgs/Header is uint32 seq, time stamp,
///   string frame_id.
/// - CDR (ROS 2): a 4-byte encapsulation header (byte 1: 0x00 big-endian, 0x01 little-endian),
///   then each field aligned to its own size, counted from the byte after that header; strings
///   are a uint32 length that counts the closing NUL; sequences a uint32 count; the Header is
///   builtin_interfaces/Time (int32 sec, uint32 nanosec) and string frame_id, with no seq.
/// Times become int64 microseconds exactly, nanoseconds rounded down (floor).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "evalt/core/event.hpp"
#include "evalt/core/samples.hpp"
#include "evalt/io/bags/bag_container.hpp"

namespace evalt {

/// The message types evalt decodes.
enum class RosMessageType {
  unknown,
  dvs_event_array,        ///< dvs_msgs/EventArray: Header, uint32 height, width, Event[]
  prophesee_event_array,  ///< prophesee_event_msgs/EventArray: the same layout (and md5sum)
  event_packet,           ///< event_camera_msgs/EventPacket: encoded events in a uint8[]
  imu,                    ///< sensor_msgs/Imu
  pose_stamped,           ///< geometry_msgs/PoseStamped
  transform_stamped,      ///< geometry_msgs/TransformStamped
  odometry,               ///< nav_msgs/Odometry
  range,                  ///< sensor_msgs/Range
};

/// The ROS 1 name ("dvs_msgs/EventArray"); "unknown" for `unknown`.
std::string_view ros1_name(RosMessageType type) noexcept;
bool is_event_type(RosMessageType type) noexcept;
bool is_pose_type(RosMessageType type) noexcept;

/// What a topic's messages are.
struct RosTypeMatch {
  RosMessageType type = RosMessageType::unknown;
  /// Why a known type name is not read: a ROS 1 md5sum other than the definition evalt
  /// decodes (a changed definition). Empty when `type` is known or the name is not one of ours.
  std::string refusal;
};

/// Recognises a topic by its type name (ROS 1 "pkg/Type" or ROS 2 "pkg/msg/Type"), checking a
/// ROS 1 topic's md5sum against the definition evalt decodes.
RosTypeMatch match_message_type(const BagTopic& topic);

/// A reader of one serialized message. Every length and count is checked against the bytes
/// left; damage is an `InputError` naming the source, the message's byte offset and the byte
/// within its payload.
class MessageCursor {
public:
  /// A CDR payload must start with a CDR_BE or CDR_LE encapsulation header.
  MessageCursor(std::span<const std::uint8_t> payload, BagSerialization serialization, const std::string& source,
                std::int64_t offset);

  std::uint8_t u8();
  bool boolean() { return u8() != 0; }
  std::uint16_t u16();
  std::uint32_t u32();
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  std::uint64_t u64();
  float f32();
  double f64();
  /// Skips `n` float64 values (a covariance, an orientation not used).
  void skip_f64(std::size_t n);
  std::string_view string();
  /// A sequence's element count, checked against the bytes left at `min_element_bytes` each.
  std::uint32_t count(std::size_t min_element_bytes);
  /// A ROS 1 `time` or a builtin_interfaces/Time, in microseconds (floor).
  std::int64_t time_us();

  /// A std_msgs/Header: the stamp in microseconds and whether it was left zero.
  struct Header {
    std::int64_t stamp_us = 0;
    bool stamp_zero = true;
    std::string_view frame_id;
  };
  Header header();

  /// The raw bytes from the current position; `advance` moves past what a caller decoded.
  const std::uint8_t* data() const noexcept { return payload_.data() + pos_; }
  std::size_t remaining() const noexcept { return payload_.size() - pos_; }
  void advance(std::size_t n) noexcept { pos_ += n; }
  /// Moves to the next multiple of `n` from the CDR origin (a no-op for ROS 1).
  void align(std::size_t n);
  /// Where, relative to the CDR origin (0 for ROS 1), the cursor is: what alignment counts from.
  std::size_t aligned_position() const noexcept { return pos_ - origin_; }
  bool cdr() const noexcept { return cdr_; }
  bool big_endian() const noexcept { return big_endian_; }
  std::size_t position() const noexcept { return pos_; }

  [[noreturn]] void fail(const std::string& message) const;
  [[noreturn]] void fail_at(std::size_t payload_position, const std::string& message) const;
  const std::string& source() const noexcept { return *source_; }
  std::int64_t offset() const noexcept { return offset_; }

private:
  const std::uint8_t* take(std::size_t size, std::string_view what);

  std::span<const std::uint8_t> payload_;
  std::size_t pos_ = 0, origin_ = 0;
  bool cdr_ = false, big_endian_ = false;
  const std::string* source_;
  std::int64_t offset_;
};

/// The fields of an event_camera_msgs/EventPacket but its header.
struct EventPacketFields {
  std::uint32_t width = 0, height = 0;
  std::uint64_t seq = 0;
  std::uint64_t time_base = 0;  ///< nanoseconds: event ROS time = time_base + decoded time
  std::string_view encoding;    ///< "evt3", "mono", ...
  bool is_bigendian = false;
  std::span<const std::uint8_t> events;  ///< the encoded events
  std::int64_t stamp_us = 0;             ///< the header stamp
};

/// Decodes the encoded events of one packet, appending them to `out`: where a codec that
/// lives elsewhere (Prophesee's EVT3) plugs in. Throws `InputError` on damage.
class PacketEventDecoder {
public:
  virtual ~PacketEventDecoder() = default;
  virtual void decode(const EventPacketFields& packet, EventBuffer& out) = 0;
  /// Back to the state before the first packet (a reader starting its events over).
  virtual void reset() {}
};

/// The codecs of the encodings an EventPacket names that this module does not hold.
struct PacketDecoders {
  std::shared_ptr<PacketEventDecoder> evt3;  ///< empty: evt3 packets are refused
};

/// What an event message declares.
struct EventMessageInfo {
  std::uint32_t width = 0, height = 0;
  std::int64_t stamp_us = 0;
  std::size_t events = 0;  ///< appended to `out`
};

/// Decodes an event message of `type`, appending its events to `out`. Each event keeps its
/// own time (its `ts`, or the packet's time base plus its offset). An event outside the
/// declared width x height, or earlier than the one before it, is an `InputError`.
EventMessageInfo decode_event_message(RosMessageType type, MessageCursor& cursor, EventBuffer& out,
                                      const PacketDecoders& decoders = {});

/// The header stamp of a message, or `record_time_us` where the stamp is zero (a publisher
/// that left it unset); `fell_back` says which.
struct MessageTime {
  std::int64_t record_time_us = 0;
  bool fell_back = false;
};

/// sensor_msgs/Imu: angular velocity (rad/s) and linear acceleration (m/s^2); the orientation
/// and covariances are skipped.
ImuSample decode_imu(MessageCursor& cursor, MessageTime& time);
/// geometry_msgs/PoseStamped, geometry_msgs/TransformStamped or nav_msgs/Odometry (its pose).
PoseSample decode_pose(RosMessageType type, MessageCursor& cursor, MessageTime& time);
/// sensor_msgs/Range: the range in metres (non-finite ranges, "no return", pass through).
RangeSample decode_range(MessageCursor& cursor, MessageTime& time);

}  // namespace evalt
