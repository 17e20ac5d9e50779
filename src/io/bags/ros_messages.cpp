#include "evalt/io/bags/ros_messages.hpp"

#include <array>
#include <bit>
#include <cstring>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

struct KnownType {
  RosMessageType type;
  std::string_view ros1, ros2;
  std::string_view md5;  // of the ROS 1 definition evalt decodes
};

// The md5sums are genmsg's over the published definitions (Debian's ROS packages for the
// standard messages; the drivers' .msg files for the event messages).
constexpr std::array<KnownType, 8> known_types{{
    {RosMessageType::dvs_event_array, "dvs_msgs/EventArray", "dvs_msgs/msg/EventArray",
     "5e8beee5a6c107e504c2e78903c224b8"},
    {RosMessageType::prophesee_event_array, "prophesee_event_msgs/EventArray", "prophesee_event_msgs/msg/EventArray",
     "5e8beee5a6c107e504c2e78903c224b8"},
    {RosMessageType::event_packet, "event_camera_msgs/EventPacket", "event_camera_msgs/msg/EventPacket",
     "8a6101b351a64529ac77bd8b71074e52"},
    {RosMessageType::imu, "sensor_msgs/Imu", "sensor_msgs/msg/Imu", "6a62c6daae103f4ff57a132d6f95cec2"},
    {RosMessageType::pose_stamped, "geometry_msgs/PoseStamped", "geometry_msgs/msg/PoseStamped",
     "d3812c3cbc69362b77dc0b19b345f8f5"},
    {RosMessageType::transform_stamped, "geometry_msgs/TransformStamped", "geometry_msgs/msg/TransformStamped",
     "b5764a33bfeb3588febc2682852579b0"},
    {RosMessageType::odometry, "nav_msgs/Odometry", "nav_msgs/msg/Odometry", "cd5e73d190d741a2f92e81eda573aca7"},
    {RosMessageType::range, "sensor_msgs/Range", "sensor_msgs/msg/Range", "c005c34273dc426c67a020a87bc24148"},
}};

template <class T>
T load(const std::uint8_t* p, bool big_endian) noexcept {
  T v;
  std::memcpy(&v, p, sizeof v);
  if (big_endian != (std::endian::native == std::endian::big)) {
    auto* b = reinterpret_cast<std::uint8_t*>(&v);
    for (std::size_t i = 0; i < sizeof v / 2; ++i) std::swap(b[i], b[sizeof v - 1 - i]);
  }
  return v;
}

}  // namespace

std::string_view ros1_name(RosMessageType type) noexcept {
  for (const KnownType& k : known_types)
    if (k.type == type) return k.ros1;
  return "unknown";
}

bool is_event_type(RosMessageType type) noexcept {
  return type == RosMessageType::dvs_event_array || type == RosMessageType::prophesee_event_array ||
         type == RosMessageType::event_packet;
}

bool is_pose_type(RosMessageType type) noexcept {
  return type == RosMessageType::pose_stamped || type == RosMessageType::transform_stamped ||
         type == RosMessageType::odometry;
}

RosTypeMatch match_message_type(const BagTopic& topic) {
  for (const KnownType& k : known_types) {
    if (topic.type == k.ros2) return {k.type, {}};
    if (topic.type != k.ros1) continue;
    if (!topic.md5sum.empty() && topic.md5sum != k.md5 && topic.md5sum != "*")
      return {RosMessageType::unknown, std::string(k.ros1) + " of md5sum " + topic.md5sum +
                                           " is not the definition read (md5sum " + std::string(k.md5) +
                                           "): its definition was changed"};
    return {k.type, {}};
  }
  return {};
}

MessageCursor::MessageCursor(std::span<const std::uint8_t> payload, BagSerialization serialization,
                             const std::string& source, std::int64_t offset)
    : payload_(payload), source_(&source), offset_(offset) {
  if (serialization == BagSerialization::cdr) {
    cdr_ = true;
    if (payload.size() < 4)
      fail("CDR payload of " + std::to_string(payload.size()) + " bytes has no encapsulation header");
    if (payload[0] != 0 || payload[1] > 1)
      fail("CDR encapsulation " + std::to_string(payload[0]) + "," + std::to_string(payload[1]) +
           " is not CDR_BE (0,0) or CDR_LE (0,1): XCDR2 and parameter lists are not read");
    big_endian_ = payload[1] == 0;
    pos_ = origin_ = 4;
  }
}

void MessageCursor::fail(const std::string& message) const { fail_at(pos_, message); }

void MessageCursor::fail_at(std::size_t payload_position, const std::string& message) const {
  const std::string what = "message payload byte " + std::to_string(payload_position) + ": " + message;
  // A message of a SQLite bag has no byte offset in the file, only its payload's.
  if (offset_ < 0) throw InputError(*source_, "a " + what);
  throw InputError(*source_, InputError::Unit::byte, offset_, what);
}

void MessageCursor::align(std::size_t n) {
  if (!cdr_) return;
  const std::size_t rel = pos_ - origin_;
  const std::size_t pad = (n - rel % n) % n;
  if (pad > remaining()) fail("message ends inside alignment padding");
  pos_ += pad;
}

const std::uint8_t* MessageCursor::take(std::size_t size, std::string_view what) {
  align(size);
  if (remaining() < size)
    fail("message ends inside " + std::string(what) + " (" + std::to_string(remaining()) + " bytes left, " +
         std::to_string(size) + " needed)");
  const std::uint8_t* p = data();
  pos_ += size;
  return p;
}

std::uint8_t MessageCursor::u8() { return *take(1, "a byte"); }
std::uint16_t MessageCursor::u16() { return load<std::uint16_t>(take(2, "a uint16"), big_endian_); }
std::uint32_t MessageCursor::u32() { return load<std::uint32_t>(take(4, "a uint32"), big_endian_); }
std::uint64_t MessageCursor::u64() { return load<std::uint64_t>(take(8, "a uint64"), big_endian_); }
float MessageCursor::f32() { return load<float>(take(4, "a float32"), big_endian_); }
double MessageCursor::f64() { return load<double>(take(8, "a float64"), big_endian_); }

void MessageCursor::skip_f64(std::size_t n) {
  if (n == 0) return;
  align(8);
  if (remaining() / 8 < n)
    fail("message ends inside " + std::to_string(n) + " float64 values (" + std::to_string(remaining()) +
         " bytes left)");
  pos_ += 8 * n;
}

std::string_view MessageCursor::string() {
  const std::uint32_t size = u32();
  if (size > remaining())
    fail_at(pos_ - 4, "string of " + std::to_string(size) + " bytes runs past the message (" +
                          std::to_string(remaining()) + " bytes left)");
  std::string_view s(reinterpret_cast<const char*>(data()), size);
  pos_ += size;
  // CDR counts the closing NUL; ROS 1 does not write one.
  if (cdr_ && !s.empty() && s.back() == '\0') s.remove_suffix(1);
  return s;
}

std::uint32_t MessageCursor::count(std::size_t min_element_bytes) {
  const std::uint32_t n = u32();
  if (min_element_bytes > 0 && n > remaining() / min_element_bytes)
    fail_at(pos_ - 4, "sequence of " + std::to_string(n) + " elements of at least " +
                          std::to_string(min_element_bytes) + " bytes runs past the message (" +
                          std::to_string(remaining()) + " bytes left)");
  return n;
}

std::int64_t MessageCursor::time_us() {
  // ROS 1 seconds are unsigned, ROS 2's signed; nanoseconds are added whole before the floor
  // (both are exact in int64 for any 32-bit second count).
  const std::int64_t sec = cdr_ ? std::int64_t{i32()} : std::int64_t{u32()};
  const std::uint32_t nsec = u32();
  return sec * 1'000'000 + std::int64_t{nsec / 1000};
}

MessageCursor::Header MessageCursor::header() {
  Header h;
  if (!cdr_) (void)u32();  // seq
  const std::int64_t sec = cdr_ ? std::int64_t{i32()} : std::int64_t{u32()};
  const std::uint32_t nsec = u32();
  h.stamp_zero = sec == 0 && nsec == 0;
  h.stamp_us = sec * 1'000'000 + std::int64_t{nsec / 1000};
  h.frame_id = string();
  return h;
}

namespace {

std::int64_t stamp_or_record_time(const MessageCursor::Header& h, MessageTime& time) {
  time.fell_back = h.stamp_zero;
  return h.stamp_zero ? time.record_time_us : h.stamp_us;
}

void read_pose(MessageCursor& c, PoseSample& s) {
  s.px = c.f64(), s.py = c.f64(), s.pz = c.f64();
  s.qx = c.f64(), s.qy = c.f64(), s.qz = c.f64(), s.qw = c.f64();
}

}  // namespace

ImuSample decode_imu(MessageCursor& c, MessageTime& time) {
  ImuSample s;
  s.t = stamp_or_record_time(c.header(), time);
  c.skip_f64(4 + 9);  // orientation, its covariance
  s.gx = c.f64(), s.gy = c.f64(), s.gz = c.f64();
  c.skip_f64(9);
  s.ax = c.f64(), s.ay = c.f64(), s.az = c.f64();
  c.skip_f64(9);
  return s;
}

PoseSample decode_pose(RosMessageType type, MessageCursor& c, MessageTime& time) {
  PoseSample s;
  s.t = stamp_or_record_time(c.header(), time);
  switch (type) {
    case RosMessageType::pose_stamped:
      read_pose(c, s);
      break;
    case RosMessageType::transform_stamped:
      (void)c.string();  // child_frame_id
      read_pose(c, s);   // translation and rotation: the same seven float64
      break;
    case RosMessageType::odometry:
      (void)c.string();  // child_frame_id
      read_pose(c, s);
      c.skip_f64(36 + 6 + 36);  // pose covariance, twist, twist covariance
      break;
    default:
      c.fail(std::string(ros1_name(type)) + " is not a pose message");
  }
  return s;
}

RangeSample decode_range(MessageCursor& c, MessageTime& time) {
  RangeSample s;
  s.t = stamp_or_record_time(c.header(), time);
  (void)c.u8();                  // radiation_type
  (void)c.f32(), (void)c.f32();  // field_of_view, min_range
  (void)c.f32();                 // max_range
  s.range = static_cast<double>(c.f32());
  return s;
}

}  // namespace evalt
