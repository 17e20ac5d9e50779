// The MAVLink library against the published protocol: the checksum's check value, frames worked
// out by hand from the frame layout (independently of this code), truncation, every message's
// round trip, and a parser fed garbage and pieces (the autopilot side: autopilot_side_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "evalt/core/error.hpp"
#include "evalt/mavlink/altitude_output.hpp"
#include "evalt/mavlink/autopilot_link.hpp"
#include "evalt/mavlink/checksum.hpp"
#include "evalt/mavlink/frame.hpp"
#include "evalt/mavlink/messages.hpp"
#include "evalt/mavlink/tlog.hpp"
#include "test_util.hpp"

namespace evalt::mavlink {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes bytes_of(std::span<const std::uint8_t> s) { return Bytes(s.begin(), s.end()); }

std::vector<Frame> parse_all(const Bytes& stream, FrameParser& parser, std::size_t piece = 1 << 20) {
  std::vector<Frame> frames;
  for (std::size_t i = 0; i < stream.size(); i += piece) {
    parser.push(std::span(stream).subspan(i, std::min(piece, stream.size() - i)),
                [&](const Frame& f) { frames.push_back(f); });
  }
  return frames;
}

TEST(MavlinkChecksum, IsCrc16Mcrf4xx) {
  Checksum crc;
  for (const char c : std::string("123456789")) crc.add(static_cast<std::uint8_t>(c));
  EXPECT_EQ(crc.value(), 0x6F91);
}

// A message's definition as common.xml declares it: its base fields (those before
// <extensions/>) in declaration order, and how long its extensions are.
struct Field {
  std::string type, name;
  int array = 0;
};
int type_size(const std::string& type) {
  if (type == "uint64_t" || type == "int64_t" || type == "double") return 8;
  if (type == "uint32_t" || type == "int32_t" || type == "float") return 4;
  if (type == "uint16_t" || type == "int16_t") return 2;
  return 1;
}
// The published rule: the base fields sorted by their type's size, largest first (stable); the
// CRC over the name, then each field's type, name and array length; its two bytes XORed.
std::pair<int, int> crc_extra_and_length(const std::string& message, std::vector<Field> fields) {
  std::stable_sort(fields.begin(), fields.end(),
                   [](const Field& a, const Field& b) { return type_size(a.type) > type_size(b.type); });
  Checksum crc;
  const auto add = [&](const std::string& text) {
    for (const char c : text) crc.add(static_cast<std::uint8_t>(c));
    crc.add(static_cast<std::uint8_t>(' '));
  };
  add(message);
  int length = 0;
  for (const Field& f : fields) {
    add(f.type);
    add(f.name);
    if (f.array > 0) crc.add(static_cast<std::uint8_t>(f.array));
    length += type_size(f.type) * std::max(f.array, 1);
  }
  return {(crc.value() & 0xFF) ^ (crc.value() >> 8), length};
}

template <class M>
void expect_definition(const std::string& name, const std::vector<Field>& base, int extension_bytes) {
  const auto [crc_extra, length] = crc_extra_and_length(name, base);
  EXPECT_EQ(M::crc_extra, crc_extra) << name;
  EXPECT_EQ(M::base_length, static_cast<std::size_t>(length)) << name;
  EXPECT_EQ(M::length, static_cast<std::size_t>(length + extension_bytes)) << name;
  EXPECT_EQ(crc_extra_of(M::id), M::crc_extra) << name;
  // pack writes exactly the message's length.
  PayloadWriter w;
  M{}.pack(w);
  EXPECT_EQ(w.length(), M::length) << name;
}

TEST(MavlinkMessages, LayoutsFollowTheirDefinitions) {
  const std::string u8 = "uint8_t", u16 = "uint16_t", u32 = "uint32_t", u64 = "uint64_t", f = "float";
  // HEARTBEAT's mavlink_version is uint8_t_mavlink_version, which the rule counts as uint8_t.
  expect_definition<Heartbeat>("HEARTBEAT",
                               {{u8, "type"},
                                {u8, "autopilot"},
                                {u8, "base_mode"},
                                {u32, "custom_mode"},
                                {u8, "system_status"},
                                {u8, "mavlink_version"}},
                               0);
  expect_definition<SystemTime>("SYSTEM_TIME", {{u64, "time_unix_usec"}, {u32, "time_boot_ms"}}, 0);
  expect_definition<Attitude>("ATTITUDE",
                              {{u32, "time_boot_ms"},
                               {f, "roll"},
                               {f, "pitch"},
                               {f, "yaw"},
                               {f, "rollspeed"},
                               {f, "pitchspeed"},
                               {f, "yawspeed"}},
                              0);
  expect_definition<LocalPositionNed>(
      "LOCAL_POSITION_NED", {{u32, "time_boot_ms"}, {f, "x"}, {f, "y"}, {f, "z"}, {f, "vx"}, {f, "vy"}, {f, "vz"}}, 0);
  expect_definition<AttitudeQuaternion>("ATTITUDE_QUATERNION",
                                        {{u32, "time_boot_ms"},
                                         {f, "q1"},
                                         {f, "q2"},
                                         {f, "q3"},
                                         {f, "q4"},
                                         {f, "rollspeed"},
                                         {f, "pitchspeed"},
                                         {f, "yawspeed"}},
                                        16);
  expect_definition<VfrHud>(
      "VFR_HUD",
      {{f, "airspeed"}, {f, "groundspeed"}, {"int16_t", "heading"}, {u16, "throttle"}, {f, "alt"}, {f, "climb"}}, 0);
  expect_definition<VisionPositionEstimate>(
      "VISION_POSITION_ESTIMATE", {{u64, "usec"}, {f, "x"}, {f, "y"}, {f, "z"}, {f, "roll"}, {f, "pitch"}, {f, "yaw"}},
      85);
  expect_definition<HighresImu>("HIGHRES_IMU",
                                {{u64, "time_usec"},
                                 {f, "xacc"},
                                 {f, "yacc"},
                                 {f, "zacc"},
                                 {f, "xgyro"},
                                 {f, "ygyro"},
                                 {f, "zgyro"},
                                 {f, "xmag"},
                                 {f, "ymag"},
                                 {f, "zmag"},
                                 {f, "abs_pressure"},
                                 {f, "diff_pressure"},
                                 {f, "pressure_alt"},
                                 {f, "temperature"},
                                 {u16, "fields_updated"}},
                                1);
  expect_definition<Timesync>("TIMESYNC", {{"int64_t", "tc1"}, {"int64_t", "ts1"}}, 2);
  expect_definition<DistanceSensor>("DISTANCE_SENSOR",
                                    {{u32, "time_boot_ms"},
                                     {u16, "min_distance"},
                                     {u16, "max_distance"},
                                     {u16, "current_distance"},
                                     {u8, "type"},
                                     {u8, "id"},
                                     {u8, "orientation"},
                                     {u8, "covariance"}},
                                    25);
  expect_definition<Odometry>("ODOMETRY",
                              {{u64, "time_usec"},
                               {u8, "frame_id"},
                               {u8, "child_frame_id"},
                               {f, "x"},
                               {f, "y"},
                               {f, "z"},
                               {f, "q", 4},
                               {f, "vx"},
                               {f, "vy"},
                               {f, "vz"},
                               {f, "rollspeed"},
                               {f, "pitchspeed"},
                               {f, "yawspeed"},
                               {f, "pose_covariance", 21},
                               {f, "velocity_covariance", 21}},
                              3);
  EXPECT_FALSE(crc_extra_of(253).has_value());
}

TEST(MavlinkFrame, MatchesFramesWorkedOutFromTheProtocol) {
  // An onboard controller's heartbeat from system 1, component 191; and a downward range of
  // 123 cm. Worked out from the frame layout and the checksum rule, not by this code.
  FrameWriter v2(1, 191, 2), v1(1, 191, 1);
  const Heartbeat h{.custom_mode = 0, .type = 18, .autopilot = 8, .base_mode = 0, .system_status = 4};
  EXPECT_EQ(bytes_of(v2.encode(h)), (Bytes{0xfd, 0x09, 0x00, 0x00, 0x00, 0x01, 0xbf, 0x00, 0x00, 0x00, 0x00,
                                           0x00, 0x00, 0x00, 0x12, 0x08, 0x00, 0x04, 0x03, 0xae, 0xc6}));
  EXPECT_EQ(bytes_of(v1.encode(h)), (Bytes{0xfe, 0x09, 0x00, 0x01, 0xbf, 0x00, 0x00, 0x00, 0x00, 0x00, 0x12, 0x08, 0x00,
                                           0x04, 0x03, 0x05, 0x8c}));
  FrameWriter w(1, 191);
  DistanceSensor d;
  d.time_boot_ms = 1000;
  d.min_distance = 10;
  d.max_distance = 400;
  d.current_distance = 123;
  d.orientation = 25;
  d.covariance = 255;
  // The extensions are zero: the payload goes out cut from 39 to 14 bytes.
  EXPECT_EQ(bytes_of(w.encode(d)),
            (Bytes{0xfd, 0x0e, 0x00, 0x00, 0x00, 0x01, 0xbf, 0x84, 0x00, 0x00, 0xe8, 0x03, 0x00,
                   0x00, 0x0a, 0x00, 0x90, 0x01, 0x7b, 0x00, 0x00, 0x00, 0x19, 0xff, 0xa1, 0xd4}));
  // Zeros inside a payload stay; only the trailing ones go.
  FrameWriter t(1, 191);
  const Timesync request{.tc1 = 0, .ts1 = 123456789000};
  EXPECT_EQ(bytes_of(t.encode(request)),
            (Bytes{0xfd, 0x0d, 0x00, 0x00, 0x00, 0x01, 0xbf, 0x6f, 0x00, 0x00, 0x00, 0x00, 0x00,
                   0x00, 0x00, 0x00, 0x00, 0x00, 0x08, 0x1a, 0x99, 0xbe, 0x1c, 0xc9, 0x1b}));
}

TEST(MavlinkFrame, AnAllZeroPayloadKeepsItsFirstByte) {
  FrameWriter w(1, 1);
  const auto f = w.encode(SystemTime{});
  EXPECT_EQ(f[1], 1);
  EXPECT_EQ(f.size(), 12u + 1);
}

TEST(MavlinkFrame, SequenceNumbersWrapAt256) {
  FrameWriter w(3, 4);
  for (int i = 0; i < 300; ++i) EXPECT_EQ(w.encode(Heartbeat{})[4], static_cast<std::uint8_t>(i));
}

template <class M>
M round_trip(const M& m, int version) {
  FrameWriter w(42, 197, version);
  FrameParser parser(crc_extra_of);
  std::vector<Frame> frames = parse_all(bytes_of(w.encode(m)), parser);
  EXPECT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames.at(0).header.version, version);
  EXPECT_EQ(frames.at(0).header.system_id, 42);
  EXPECT_EQ(frames.at(0).header.component_id, 197);
  const std::optional<M> back = decode<M>(frames.at(0));
  EXPECT_TRUE(back.has_value());
  EXPECT_FALSE(decode<Heartbeat>(frames.at(0)).has_value() && M::id != Heartbeat::id);
  return *back;
}

TEST(MavlinkMessages, EveryFieldRoundTrips) {
  const Attitude a{.time_boot_ms = 123456,
                   .roll = -0.5f,
                   .pitch = 0.25f,
                   .yaw = 3.1f,
                   .rollspeed = -1e-3f,
                   .pitchspeed = 2.5f,
                   .yawspeed = -7.75f};
  const Attitude a2 = round_trip(a, 2);
  EXPECT_EQ(a2.time_boot_ms, a.time_boot_ms);
  EXPECT_EQ(a2.roll, a.roll);
  EXPECT_EQ(a2.yawspeed, a.yawspeed);
  EXPECT_EQ(round_trip(a, 1).pitchspeed, a.pitchspeed);

  Odometry o;
  o.time_usec = (1ULL << 60) + 12345;
  o.x = unknown;
  o.z = -19.25f;
  o.q = {0.5f, -0.5f, 0.5f, -0.5f};
  for (std::size_t i = 0; i < 21; ++i) o.pose_covariance[i] = static_cast<float>(i) + 0.5f;
  for (std::size_t i = 0; i < 21; ++i) o.velocity_covariance[i] = -static_cast<float>(i);
  o.frame_id = 20;
  o.child_frame_id = 12;
  o.reset_counter = 7;
  o.estimator_type = 2;
  o.quality = -1;
  const Odometry o2 = round_trip(o, 2);
  EXPECT_EQ(o2.time_usec, o.time_usec);
  EXPECT_TRUE(std::isnan(o2.x));
  EXPECT_EQ(o2.z, o.z);
  EXPECT_EQ(o2.q, o.q);
  EXPECT_EQ(o2.pose_covariance, o.pose_covariance);
  EXPECT_EQ(o2.velocity_covariance, o.velocity_covariance);
  EXPECT_EQ(o2.frame_id, 20);
  EXPECT_EQ(o2.child_frame_id, 12);
  EXPECT_EQ(o2.reset_counter, 7);
  EXPECT_EQ(o2.quality, -1);

  HighresImu imu;
  imu.time_usec = 99;
  imu.zgyro = 0.125f;
  imu.temperature = 31.5f;
  imu.fields_updated = 0x1FFF;
  imu.id_ = 2;
  const HighresImu imu2 = round_trip(imu, 2);
  EXPECT_EQ(imu2.zgyro, imu.zgyro);
  EXPECT_EQ(imu2.fields_updated, imu.fields_updated);
  EXPECT_EQ(imu2.id_, 2);
  EXPECT_EQ(round_trip(imu, 1).id_, 0);  // MAVLink 1 carries no extensions

  const VfrHud v{
      .airspeed = 15.5f, .groundspeed = 17.25f, .alt = 123.5f, .climb = -1.5f, .heading = 359, .throttle = 55};
  const VfrHud v2 = round_trip(v, 2);
  EXPECT_EQ(v2.heading, 359);
  EXPECT_EQ(v2.throttle, 55);
  EXPECT_EQ(v2.groundspeed, v.groundspeed);

  const Timesync ts{.tc1 = -5, .ts1 = INT64_MAX, .target_system = 1, .target_component = 1};
  const Timesync ts2 = round_trip(ts, 2);
  EXPECT_EQ(ts2.tc1, -5);
  EXPECT_EQ(ts2.ts1, INT64_MAX);
  EXPECT_EQ(ts2.target_component, 1);

  AttitudeQuaternion q;
  q.q2 = 0.5f;
  q.repr_offset_q = {1, 2, 3, 4};
  EXPECT_EQ(round_trip(q, 2).repr_offset_q, q.repr_offset_q);
  VisionPositionEstimate vpe;
  vpe.usec = 5;
  vpe.z = -3;
  vpe.covariance[20] = 9;
  vpe.reset_counter = 3;
  const VisionPositionEstimate vpe2 = round_trip(vpe, 2);
  EXPECT_EQ(vpe2.covariance, vpe.covariance);
  EXPECT_EQ(vpe2.reset_counter, 3);
  const SystemTime st{.time_unix_usec = 1'700'000'000'000'000ULL, .time_boot_ms = 77};
  EXPECT_EQ(round_trip(st, 2).time_unix_usec, st.time_unix_usec);
  EXPECT_THROW(FrameWriter(1, 1, 1).encode(o), std::invalid_argument);  // id 331 needs MAVLink 2
}

TEST(MavlinkParser, FindsEveryFrameThroughGarbageFalseStartsAndPieces) {
  FrameWriter w(1, 197);
  Bytes stream = {0x00, 0xFD, 0x05, 0xFE, 0x11};  // garbage with false starts
  std::vector<std::uint16_t> sent;
  for (int i = 0; i < 50; ++i) {
    DistanceSensor d;
    d.current_distance = static_cast<std::uint16_t>(100 + i);
    const auto f = w.encode(d);
    stream.insert(stream.end(), f.begin(), f.end());
    sent.push_back(d.current_distance);
    if (i % 7 == 3) stream.insert(stream.end(), {0xFD, 0xFF, 0x00, 0x13});  // a start byte in the noise
  }
  for (const std::size_t piece : {std::size_t{1}, std::size_t{3}, std::size_t{64}, stream.size()}) {
    FrameParser parser(crc_extra_of);
    const std::vector<Frame> frames = parse_all(stream, parser, piece);
    ASSERT_EQ(frames.size(), sent.size()) << piece;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      EXPECT_EQ(decode<DistanceSensor>(frames[i])->current_distance, sent[i]);
      EXPECT_EQ(frames[i].header.sequence, static_cast<std::uint8_t>(i));
    }
    EXPECT_EQ(parser.stats().frames, sent.size());
    EXPECT_LT(parser.pending_bytes(), max_frame_bytes);
  }
}

TEST(MavlinkParser, CountsBadChecksumsAndUnknownMessagesAndResynchronises) {
  FrameWriter w(1, 1);
  Bytes stream = bytes_of(w.encode(Heartbeat{}));
  Bytes bad = bytes_of(w.encode(Attitude{.time_boot_ms = 5}));
  bad[12] ^= 0x40;  // one flipped payload bit
  stream.insert(stream.end(), bad.begin(), bad.end());
  // A message the parser has no layout for (id 253, STATUSTEXT), checksum whatever.
  const Bytes other = {0xFD, 0x02, 0x00, 0x00, 0x09, 0x01, 0x01, 0xFD, 0x00, 0x00, 0x06, 0x41, 0x12, 0x34};
  stream.insert(stream.end(), other.begin(), other.end());
  const Bytes last = bytes_of(w.encode(Heartbeat{.custom_mode = 77}));
  stream.insert(stream.end(), last.begin(), last.end());
  FrameParser parser(crc_extra_of);
  const std::vector<Frame> frames = parse_all(stream, parser);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(decode<Heartbeat>(frames[1])->custom_mode, 77u);
  EXPECT_EQ(parser.stats().bad_checksums, 1u);
  EXPECT_EQ(parser.stats().unknown, 1u);
  EXPECT_GE(parser.stats().skipped_bytes, bad.size() + other.size());
}

TEST(MavlinkParser, AtTheEndAFalseStartNoLongerHoldsBackTheFrameBehindIt) {
  // 0xFE 0xF0 ...: a MAVLink 1 start claiming 240 bytes of payload of message 0 (known), then
  // a whole heartbeat. The parser waits for the 240 bytes; at the end it looks again.
  FrameWriter w(1, 1);
  Bytes stream = {0xFE, 0xF0, 0x00, 0x01, 0x01, 0x00};
  const auto beat = w.encode(Heartbeat{.custom_mode = 5});
  stream.insert(stream.end(), beat.begin(), beat.end());
  FrameParser parser(crc_extra_of);
  std::vector<Frame> frames = parse_all(stream, parser);
  EXPECT_TRUE(frames.empty());
  EXPECT_EQ(parser.pending_bytes(), stream.size());
  parser.finish([&](const Frame& f) { frames.push_back(f); });
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(decode<Heartbeat>(frames[0])->custom_mode, 5u);
  EXPECT_EQ(parser.pending_bytes(), 0u);
}

TEST(MavlinkParser, AcceptsLongerAndShorterPayloadsThanItsOwn) {
  // A MAVLink 1 sender that includes the extensions, and a MAVLink 2 sender that knows fewer
  // fields: the reader zero-fills what is missing and ignores what it does not know.
  DistanceSensor d;
  d.current_distance = 555;
  d.signal_quality = 90;
  PayloadWriter p;
  d.pack(p);
  std::array<std::uint8_t, max_frame_bytes> buffer{};
  const std::size_t n =
      encode_frame({.version = 1, .sequence = 9, .system_id = 1, .component_id = 2, .message_id = 132},
                   std::span(p.bytes()).first(DistanceSensor::length), DistanceSensor::crc_extra, buffer);
  FrameParser parser(crc_extra_of);
  const auto frames = parse_all(Bytes(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(n)), parser);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(decode<DistanceSensor>(frames[0])->signal_quality, 90);
  const std::size_t m =
      encode_frame({.version = 2, .message_id = 132}, std::span(p.bytes()).first(9), DistanceSensor::crc_extra, buffer);
  const auto short_frames = parse_all(Bytes(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(m)), parser);
  ASSERT_EQ(short_frames.size(), 1u);
  EXPECT_EQ(decode<DistanceSensor>(short_frames[0])->current_distance, 555 & 0xFF);  // its high byte was cut
  EXPECT_EQ(decode<DistanceSensor>(short_frames[0])->signal_quality, 0);
}

TEST(MavlinkMessages, FieldsSitAtTheirPublishedOffsets) {
  // Offsets from the published wire order (base fields by type size, then extensions).
  const auto bytes_at = [](const auto& m, std::size_t offset, std::size_t n) {
    PayloadWriter w;
    m.pack(w);
    return Bytes(w.bytes().begin() + static_cast<std::ptrdiff_t>(offset),
                 w.bytes().begin() + static_cast<std::ptrdiff_t>(offset + n));
  };
  const auto float_bytes = [](float f) {
    const auto u = std::bit_cast<std::uint32_t>(f);
    return Bytes{static_cast<std::uint8_t>(u), static_cast<std::uint8_t>(u >> 8), static_cast<std::uint8_t>(u >> 16),
                 static_cast<std::uint8_t>(u >> 24)};
  };
  Odometry o;
  o.x = 1.5f;
  o.q = {0.25f, 0, 0, 0};
  o.pose_covariance[0] = 7.0f;
  o.velocity_covariance[0] = -2.0f;
  o.frame_id = 20;
  o.child_frame_id = 12;
  o.reset_counter = 3;
  o.estimator_type = 2;
  o.quality = -1;
  EXPECT_EQ(bytes_at(o, 8, 4), float_bytes(1.5f));
  EXPECT_EQ(bytes_at(o, 20, 4), float_bytes(0.25f));
  EXPECT_EQ(bytes_at(o, 60, 4), float_bytes(7.0f));
  EXPECT_EQ(bytes_at(o, 144, 4), float_bytes(-2.0f));
  EXPECT_EQ(bytes_at(o, 228, 5), (Bytes{20, 12, 3, 2, 0xFF}));
  HighresImu imu;
  imu.xgyro = 0.5f;
  imu.temperature = 21.0f;
  imu.fields_updated = 0x0102;
  imu.id_ = 9;
  EXPECT_EQ(bytes_at(imu, 20, 4), float_bytes(0.5f));
  EXPECT_EQ(bytes_at(imu, 56, 4), float_bytes(21.0f));
  EXPECT_EQ(bytes_at(imu, 60, 3), (Bytes{0x02, 0x01, 9}));
  const VfrHud hud{.airspeed = 0, .groundspeed = 0, .alt = 3.0f, .climb = 0, .heading = -2, .throttle = 0x0304};
  EXPECT_EQ(bytes_at(hud, 8, 4), float_bytes(3.0f));
  EXPECT_EQ(bytes_at(hud, 16, 4), (Bytes{0xFE, 0xFF, 0x04, 0x03}));
  VisionPositionEstimate v;
  v.usec = 0x0102030405060708ULL;
  v.yaw = 2.0f;
  v.covariance[20] = 5.0f;
  v.reset_counter = 4;
  EXPECT_EQ(bytes_at(v, 0, 8), (Bytes{8, 7, 6, 5, 4, 3, 2, 1}));
  EXPECT_EQ(bytes_at(v, 28, 4), float_bytes(2.0f));
  EXPECT_EQ(bytes_at(v, 32 + 80, 5), (Bytes{0, 0, 0xA0, 0x40, 4}));
  DistanceSensor d;
  d.horizontal_fov = 1.0f;
  d.quaternion = {0, 0, 0, 2.0f};
  d.signal_quality = 77;
  EXPECT_EQ(bytes_at(d, 14, 4), float_bytes(1.0f));
  EXPECT_EQ(bytes_at(d, 34, 4), float_bytes(2.0f));
  EXPECT_EQ(bytes_at(d, 38, 1), (Bytes{77}));
  const Timesync t{.tc1 = 1, .ts1 = 2, .target_system = 5, .target_component = 6};
  EXPECT_EQ(bytes_at(t, 16, 2), (Bytes{5, 6}));
  const AttitudeQuaternion q{.repr_offset_q = {0, 0, 0, 2.0f}};
  EXPECT_EQ(bytes_at(q, 44, 4), float_bytes(2.0f));
}

}  // namespace
}  // namespace evalt::mavlink
