#include "evalt/io/bags/ros_messages.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "evalt/core/error.hpp"
#include "io/bags/bag_test_writer.hpp"

namespace evalt {
namespace {

using test::Bytes;
using test::PayloadWriter;
const std::string source = "test.bag";

MessageCursor cursor(const Bytes& b, bool cdr) {
  return MessageCursor(b, cdr ? BagSerialization::cdr : BagSerialization::ros1, source, 1234);
}

TEST(RosMessages, DecodesAHandBuiltCdrLittleEndianEventArray) {
  // Offsets count from the byte after the 4-byte encapsulation header.
  const Bytes b = {
      0x00, 0x01, 0x00, 0x00,  // encapsulation: CDR_LE, options 0
      0x0A, 0x00, 0x00, 0x00,  // 0: header.stamp.sec = 10
      0xD0, 0x07, 0x00, 0x00,  // 4: header.stamp.nanosec = 2000
      0x04, 0x00, 0x00, 0x00,  // 8: frame_id length 4, counting the NUL
      'c',  'a',  'm',  0x00,  // 12: "cam\0"
      0x04, 0x01, 0x00, 0x00,  // 16: height = 260
      0x5A, 0x01, 0x00, 0x00,  // 20: width = 346
      0x02, 0x00, 0x00, 0x00,  // 24: 2 events
      0x05, 0x00, 0x06, 0x00,  // 28: x = 5, 30: y = 6
      0x0B, 0x00, 0x00, 0x00,  // 32: ts.sec = 11
      0xE7, 0x03, 0x00, 0x00,  // 36: ts.nanosec = 999: floors to 11 s + 0 us
      0x01, 0x00,              // 40: polarity 1; 41: pad to x's 2-byte alignment
      0x59, 0x01, 0x03, 0x01,  // 42: x = 345, 44: y = 259
      0x00, 0x00,              // 46: pad to ts.sec's 4-byte alignment
      0x0B, 0x00, 0x00, 0x00,  // 48: ts.sec = 11
      0xE8, 0x03, 0x00, 0x00,  // 52: ts.nanosec = 1000: 1 us
      0x00,                    // 56: polarity 0
  };
  // The test writer makes the same bytes, so the other tests may use it.
  PayloadWriter w = PayloadWriter::cdr_le();
  w.header(10, 2000, "cam").u32(260).u32(346).u32(2);
  w.u16(5).u16(6).time(11, 999).u8(1).u16(345).u16(259).time(11, 1000).u8(0);
  EXPECT_EQ(w.bytes, b);

  auto c = cursor(b, true);
  EventBuffer out = {Event{1, 0, 0, 0}};  // appended to
  const EventMessageInfo info = decode_event_message(RosMessageType::dvs_event_array, c, out);
  EXPECT_EQ(info.width, 346u);
  EXPECT_EQ(info.height, 260u);
  EXPECT_EQ(info.stamp_us, 10'000'002);
  EXPECT_EQ(info.events, 2u);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[1], (Event{11'000'000, 5, 6, 1}));
  EXPECT_EQ(out[2], (Event{11'000'001, 345, 259, 0}));
  EXPECT_EQ(c.remaining(), 0u);
}

Bytes event_array(PayloadWriter w, std::uint32_t width = 346, std::uint32_t height = 260) {
  w.header(1'700'000'000, 5, "dvs").u32(height).u32(width).u32(3);
  w.u16(1).u16(2).time(1'700'000'000, 1'999).u8(1);  // 1 us after the second
  w.u16(3).u16(4).time(1'700'000'000, 2'000).u8(0);
  w.u16(345).u16(259).time(1'700'000'001, 999'999'999).u8(1);
  return w.bytes;
}

TEST(RosMessages, DecodesEventArraysInEverySerialization) {
  const EventBuffer expected = {
      {1'700'000'000'000'001, 1, 2, 1}, {1'700'000'000'000'002, 3, 4, 0}, {1'700'000'001'999'999, 345, 259, 1}};
  for (const auto& [w, cdr] :
       {std::pair{PayloadWriter::ros1(), false}, {PayloadWriter::cdr_le(), true}, {PayloadWriter::cdr_be(), true}}) {
    const Bytes b = event_array(w);
    // ROS 1 packs: 4 seq + 8 stamp + 4+3 frame + 4 + 4 + 4 count + 3 * 13.
    if (!cdr) {
      EXPECT_EQ(b.size(), 31u + 39u);
    }
    for (const RosMessageType type : {RosMessageType::dvs_event_array, RosMessageType::prophesee_event_array}) {
      auto c = cursor(b, cdr);
      EventBuffer out;
      decode_event_message(type, c, out);
      EXPECT_EQ(out, expected);
      EXPECT_EQ(c.remaining(), 0u);
    }
  }
}

Bytes imu(PayloadWriter w) {
  w.header(3, 4'000'999, "imu_link");
  for (int i = 0; i < 4 + 9; ++i) w.f64(100 + i);  // orientation, covariance: skipped
  w.f64(0.5).f64(-0.25).f64(3.0);
  for (int i = 0; i < 9; ++i) w.f64(200 + i);
  w.f64(9.81).f64(-1.5).f64(0.125);
  for (int i = 0; i < 9; ++i) w.f64(300 + i);
  return w.bytes;
}

TEST(RosMessages, DecodesImuWithItsAlignmentPadding) {
  const Bytes le = imu(PayloadWriter::cdr_le());
  // "imu_link\0" ends at 12 + 9 = 21: 3 bytes of padding put the float64s at 24.
  EXPECT_EQ(le.size(), 4u + 24u + 8u * 37u);
  EXPECT_EQ(le[4 + 21], 0);
  const Bytes ros1 = imu(PayloadWriter::ros1());
  EXPECT_EQ(ros1.size(), 4u + 8u + 4u + 8u + 8u * 37u);
  for (const auto& [b, cdr] : {std::pair{le, true}, {imu(PayloadWriter::cdr_be()), true}, {ros1, false}}) {
    auto c = cursor(b, cdr);
    MessageTime time{.record_time_us = 77};
    const ImuSample s = decode_imu(c, time);
    EXPECT_FALSE(time.fell_back);
    EXPECT_EQ(s.t, 3'004'000);  // 4,000,999 ns floors to 4,000 us
    EXPECT_EQ(s.gx, 0.5);
    EXPECT_EQ(s.gy, -0.25);
    EXPECT_EQ(s.gz, 3.0);
    EXPECT_EQ(s.ax, 9.81);
    EXPECT_EQ(s.ay, -1.5);
    EXPECT_EQ(s.az, 0.125);
    EXPECT_EQ(c.remaining(), 0u);
  }
}

Bytes pose(PayloadWriter w, RosMessageType type, std::uint32_t sec = 8) {
  w.header(sec, 0, "world");
  if (type != RosMessageType::pose_stamped) w.string("body");  // child_frame_id
  w.f64(1).f64(2).f64(3).f64(0.5).f64(0.5).f64(-0.5).f64(0.5);
  if (type == RosMessageType::odometry)
    for (int i = 0; i < 36 + 6 + 36; ++i) w.f64(i);
  return w.bytes;
}

TEST(RosMessages, DecodesEachPoseMessage) {
  // PoseStamped in CDR: "world\0" ends at 12 + 6 = 18, padded to 24 for the float64s.
  EXPECT_EQ(pose(PayloadWriter::cdr_le(), RosMessageType::pose_stamped).size(), 4u + 24u + 56u);
  // TransformStamped: child_frame_id's length aligned from 18 to 20, "body\0" at 24 ends at 29,
  // padded to 32 for the float64s.
  EXPECT_EQ(pose(PayloadWriter::cdr_le(), RosMessageType::transform_stamped).size(), 4u + 32u + 56u);
  for (const RosMessageType type :
       {RosMessageType::pose_stamped, RosMessageType::transform_stamped, RosMessageType::odometry}) {
    for (const auto& [w, cdr] :
         {std::pair{PayloadWriter::ros1(), false}, {PayloadWriter::cdr_le(), true}, {PayloadWriter::cdr_be(), true}}) {
      const Bytes b = pose(w, type);
      auto c = cursor(b, cdr);
      MessageTime time;
      const PoseSample s = decode_pose(type, c, time);
      EXPECT_EQ(s.t, 8'000'000);
      EXPECT_EQ(s.px, 1);
      EXPECT_EQ(s.py, 2);
      EXPECT_EQ(s.pz, 3);
      EXPECT_EQ(s.qx, 0.5);
      EXPECT_EQ(s.qz, -0.5);
      EXPECT_EQ(s.qw, 0.5);
      EXPECT_EQ(c.remaining(), 0u) << ros1_name(type);
    }
  }
}

Bytes range(PayloadWriter w, std::uint32_t sec = 2) {
  w.header(sec, 500'000, "lidar").u8(1).f32(0.05f).f32(0.1f).f32(40.f).f32(12.25f);
  return w.bytes;
}

TEST(RosMessages, DecodesRangeAndFallsBackToTheRecordTimeForAZeroStamp) {
  // "lidar\0" ends at 18, radiation_type at 18, then field_of_view aligned to 20.
  EXPECT_EQ(range(PayloadWriter::cdr_be()).size(), 4u + 20u + 16u);
  for (const auto& [w, cdr] : {std::pair{PayloadWriter::ros1(), false}, {PayloadWriter::cdr_be(), true}}) {
    const Bytes b = range(w);
    auto c = cursor(b, cdr);
    MessageTime time{.record_time_us = 99};
    const RangeSample s = decode_range(c, time);
    EXPECT_EQ(s.t, 2'000'500);
    EXPECT_EQ(s.range, 12.25);
    PayloadWriter unset = w;
    unset.header(0, 0, "lidar").u8(1).f32(0).f32(0).f32(0).f32(1);
    auto u = cursor(unset.bytes, cdr);
    EXPECT_EQ(decode_range(u, time).t, 99);
    EXPECT_TRUE(time.fell_back);
  }
}

Bytes packet(PayloadWriter w, const std::string& encoding, const Bytes& events, bool big_endian = false) {
  w.header(5, 0, "cam").u32(480).u32(640).u64(17).u64(5'000'000'000).string(encoding).u8(big_endian);
  w.u32(static_cast<std::uint32_t>(events.size()));
  w.bytes.insert(w.bytes.end(), events.begin(), events.end());
  return w.bytes;
}

TEST(RosMessages, DecodesMonoEventPackets) {
  // One uint64 (little-endian) an event: bits 0-31 ns after time_base, 32-47 x, 48-62 y, 63 polarity.
  const Bytes events = {
      0xE8, 0x03, 0x00, 0x00, 0x7F, 0x02, 0xDF, 0x81,  // 1000 ns, x 639, y 0x01DF = 479, ON
      0xD0, 0x07, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // 2000 ns, (0, 0), OFF
  };
  for (const auto& [w, cdr] : {std::pair{PayloadWriter::ros1(), false}, {PayloadWriter::cdr_le(), true}}) {
    const Bytes b = packet(w, "mono", events);
    auto c = cursor(b, cdr);
    EventBuffer out;
    const EventMessageInfo info = decode_event_message(RosMessageType::event_packet, c, out);
    EXPECT_EQ(info.width, 640u);
    ASSERT_EQ(out.size(), 2u);
    EXPECT_EQ(out[0], (Event{5'000'001, 639, 479, 1}));
    EXPECT_EQ(out[1], (Event{5'000'002, 0, 0, 0}));
  }
}

struct FakeEvt3 final : PacketEventDecoder {
  std::size_t bytes = 0;
  void decode(const EventPacketFields& packet, EventBuffer& out) override {
    bytes = packet.events.size();
    EXPECT_EQ(packet.time_base, 5'000'000'000u);
    EXPECT_EQ(packet.seq, 17u);
    out.push_back({static_cast<std::int64_t>(packet.events[0]), 1, 2, 1});
  }
};

TEST(RosMessages, HandsEvt3PayloadsToTheirDecoderAndRefusesOtherEncodings) {
  const Bytes b = packet(PayloadWriter::ros1(), "evt3", {42, 0, 0, 0});
  auto missing = cursor(b, false);
  EventBuffer out;
  try {
    decode_event_message(RosMessageType::event_packet, missing, out);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no EVT3 decoder"), std::string::npos);
  }
  auto evt3 = std::make_shared<FakeEvt3>();
  auto c = cursor(b, false);
  decode_event_message(RosMessageType::event_packet, c, out, {.evt3 = evt3});
  EXPECT_EQ(evt3->bytes, 4u);
  EXPECT_EQ(out, (EventBuffer{{42, 1, 2, 1}}));
  const Bytes other = packet(PayloadWriter::ros1(), "libcaer_cmp", {});
  auto o = cursor(other, false);
  EXPECT_THROW(decode_event_message(RosMessageType::event_packet, o, out), InputError);
  const Bytes big = packet(PayloadWriter::ros1(), "mono", Bytes(8, 0), true);
  auto be = cursor(big, false);
  EXPECT_THROW(decode_event_message(RosMessageType::event_packet, be, out), InputError);
}

TEST(RosMessages, RecognisesTypesByNameAndRefusesAChangedDefinition) {
  auto topic = [](std::string type, std::string md5) {
    BagTopic t;
    t.type = std::move(type);
    t.md5sum = std::move(md5);
    return t;
  };
  EXPECT_EQ(match_message_type(topic("dvs_msgs/EventArray", "5e8beee5a6c107e504c2e78903c224b8")).type,
            RosMessageType::dvs_event_array);
  const RosTypeMatch changed = match_message_type(topic("dvs_msgs/EventArray", "00000000000000000000000000000000"));
  EXPECT_EQ(changed.type, RosMessageType::unknown);
  EXPECT_NE(changed.refusal.find("dvs_msgs/EventArray"), std::string::npos);
  EXPECT_EQ(match_message_type(topic("dvs_msgs/msg/EventArray", "")).type, RosMessageType::dvs_event_array);
  EXPECT_EQ(match_message_type(topic("nav_msgs/msg/Odometry", "")).type, RosMessageType::odometry);
  EXPECT_EQ(match_message_type(topic("sensor_msgs/Image", "x")).type, RosMessageType::unknown);
  EXPECT_TRUE(match_message_type(topic("sensor_msgs/Image", "x")).refusal.empty());
}

void expect_error(const Bytes& b, bool cdr, const std::function<void(MessageCursor&)>& decode,
                  const std::string& words) {
  try {
    auto c = cursor(b, cdr);
    decode(c);
    ADD_FAILURE() << "no error for " << words;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    EXPECT_EQ(e.position(), 1234);  // the message's offset in the file
  }
}

TEST(RosMessages, EveryCutPayloadIsAnError) {
  EventBuffer out;
  MessageTime time;
  const std::vector<std::pair<RosMessageType, std::function<Bytes(PayloadWriter)>>> kinds = {
      {RosMessageType::dvs_event_array, [](PayloadWriter w) { return event_array(w); }},
      {RosMessageType::imu, imu},
      {RosMessageType::pose_stamped, [](PayloadWriter w) { return pose(w, RosMessageType::pose_stamped); }},
      {RosMessageType::transform_stamped, [](PayloadWriter w) { return pose(w, RosMessageType::transform_stamped); }},
      {RosMessageType::odometry, [](PayloadWriter w) { return pose(w, RosMessageType::odometry); }},
      {RosMessageType::range, [](PayloadWriter w) { return range(w); }},
      {RosMessageType::event_packet, [](PayloadWriter w) { return packet(w, "mono", Bytes(8, 0)); }},
  };
  for (const auto& [type, make] : kinds) {
    for (const auto& [w, cdr] :
         {std::pair{PayloadWriter::ros1(), false}, {PayloadWriter::cdr_le(), true}, {PayloadWriter::cdr_be(), true}}) {
      const Bytes whole = make(w);
      for (std::size_t n = 0; n < whole.size(); ++n) {
        const Bytes cut(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(n));
        auto decode = [&, type = type](MessageCursor& c) {
          if (is_event_type(type))
            decode_event_message(type, c, out);
          else if (type == RosMessageType::imu)
            decode_imu(c, time);
          else if (type == RosMessageType::range)
            decode_range(c, time);
          else
            decode_pose(type, c, time);
        };
        expect_error(cut, cdr, decode, "");
      }
    }
  }
}

TEST(RosMessages, RefusesBadFieldsByName) {
  EventBuffer out;
  auto events = [&](MessageCursor& c) { decode_event_message(RosMessageType::dvs_event_array, c, out); };
  expect_error(event_array(PayloadWriter::ros1(), 345), false, events, "outside the declared 345x260 sensor");
  expect_error(event_array(PayloadWriter::cdr_be(), 346, 259), true, events, "outside the declared 346x259 sensor");
  PayloadWriter back = PayloadWriter::ros1();
  back.header(1, 0, "").u32(2).u32(2).u32(2).u16(0).u16(0).time(2, 0).u8(0).u16(1).u16(1).time(1, 0).u8(0);
  expect_error(back.bytes, false, events, "earlier than the one before it");
  PayloadWriter many = PayloadWriter::ros1();
  many.header(1, 0, "").u32(2).u32(2).u32(1'000'000);
  expect_error(many.bytes, false, events, "sequence of 1000000 elements");
  PayloadWriter long_string = PayloadWriter::cdr_le();
  long_string.u32(1).u32(0).u32(0xFFFFFFFF);
  expect_error(long_string.bytes, true, events, "string of 4294967295 bytes");
  expect_error({0x00, 0x03, 0x00, 0x00, 1, 2, 3, 4}, true, events, "is not CDR_BE (0,0) or CDR_LE (0,1)");
  PayloadWriter no_size = PayloadWriter::ros1();
  no_size.header(1, 0, "").u32(0).u32(0).u32(1).u16(0).u16(0).time(1, 0).u8(0);
  expect_error(no_size.bytes, false, events, "declares no sensor size");
  auto packets = [&](MessageCursor& c) { decode_event_message(RosMessageType::event_packet, c, out); };
  expect_error(packet(PayloadWriter::ros1(), "mono", Bytes(9, 0)), false, packets, "not whole 8-byte events");
  expect_error(packet(PayloadWriter::ros1(), "mono", Bytes{0, 0, 0, 0, 0x80, 0x02, 0, 0}), false, packets,
               "(640, 0) is outside");
}

}  // namespace
}  // namespace evalt
