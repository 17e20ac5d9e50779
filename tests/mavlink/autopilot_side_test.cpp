// The autopilot side of the MAVLink library: the altitude as the autopilot takes it (range along
// the body's down axis, its variance, the 60-degree rule, heartbeats), the clock sync, the
// autopilot's messages as samples, and the .tlog layout.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "evalt/core/error.hpp"
#include "evalt/mavlink/altitude_output.hpp"
#include "evalt/mavlink/autopilot_link.hpp"
#include "evalt/mavlink/frame.hpp"
#include "evalt/mavlink/messages.hpp"
#include "evalt/mavlink/tlog.hpp"
#include "test_util.hpp"

namespace evalt::mavlink {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes bytes_of(std::span<const std::uint8_t> s) { return Bytes(s.begin(), s.end()); }

TEST(AltitudeOutput, SendsTheRangeAlongTheBodysDownAxisWithItsVariance) {
  AltitudeOutput out({.distance_sensor = true, .odometry = true});
  std::vector<std::pair<std::int64_t, Frame>> sent;
  FrameParser parser(crc_extra_of);
  const auto collect = [&](std::int64_t t, std::span<const std::uint8_t> frame) {
    parser.push(frame, [&](const Frame& f) { sent.emplace_back(t, f); });
  };
  const double roll = 0.3, pitch = -0.1;
  out.publish({.t_us = 5'000'000,
               .ready_us = 5'010'000,
               .altitude_m = 20,
               .sigma_m = 0.1,
               .roll_rad = roll,
               .pitch_rad = pitch,
               .synced_t_us = {}},
              collect);
  ASSERT_EQ(sent.size(), 3u);  // a heartbeat, then the estimate twice
  EXPECT_TRUE(decode<Heartbeat>(sent[0].second).has_value());
  const DistanceSensor d = *decode<DistanceSensor>(sent[1].second);
  const double range = 20 / (std::cos(roll) * std::cos(pitch));
  EXPECT_EQ(d.current_distance, static_cast<std::uint16_t>(std::lround(100 * range)));
  EXPECT_EQ(d.orientation, 25);
  EXPECT_EQ(d.covariance, static_cast<std::uint8_t>(std::lround(std::pow(10 / (std::cos(roll) * std::cos(pitch)), 2))));
  EXPECT_EQ(sent[1].first, 5'010'000);
  const Odometry o = *decode<Odometry>(sent[2].second);
  EXPECT_EQ(o.time_usec, 5'000'000u);
  EXPECT_EQ(o.z, -20.0f);
  EXPECT_FLOAT_EQ(o.pose_covariance[11], 0.01f);
  // PX4 fuses a vision position only when x, y and z are all finite.
  EXPECT_TRUE(std::isfinite(o.x) && std::isfinite(o.y) && std::isfinite(o.z));
  EXPECT_EQ(o.pose_covariance[0], unknown_position_variance);
  EXPECT_EQ(o.pose_covariance[6], unknown_position_variance);
  EXPECT_TRUE(std::isnan(o.q[0]) && std::isnan(o.vz) && std::isnan(o.velocity_covariance[0]));
  EXPECT_FALSE(std::isnan(o.pose_covariance[0]));  // a NaN there would say "no covariance"
  EXPECT_EQ(o.frame_id, values::mav_frame_local_frd);

  // A large sigma saturates the byte (255 means unknown); heartbeats come once a second.
  sent.clear();
  out.publish({.t_us = 7'500'000,
               .ready_us = 7'510'000,
               .altitude_m = 50,
               .sigma_m = 2,
               .roll_rad = {},
               .pitch_rad = {},
               .synced_t_us = {}},
              collect);
  std::vector<std::int64_t> beats;
  for (const auto& [t, f] : sent) {
    if (decode<Heartbeat>(f)) beats.push_back(t);
  }
  EXPECT_EQ(beats, (std::vector<std::int64_t>{6'010'000, 7'010'000}));
  EXPECT_EQ(decode<DistanceSensor>(sent[beats.size()].second)->covariance, 254);
  EXPECT_EQ(decode<DistanceSensor>(sent[beats.size()].second)->current_distance, 5000);  // no attitude: the height
  EXPECT_EQ(decode<DistanceSensor>(sent[beats.size()].second)->time_boot_ms, 2490u);     // from the first frame
}

TEST(AltitudeOutput, SendsNoRangePastSixtyDegreesAndOneHeartbeatAfterAGap) {
  AltitudeOutput out({.distance_sensor = true, .odometry = true});
  std::vector<Frame> sent;
  FrameParser parser(crc_extra_of);
  const auto collect = [&](std::int64_t, std::span<const std::uint8_t> frame) {
    parser.push(frame, [&](const Frame& f) { sent.push_back(f); });
  };
  out.publish({.t_us = 0,
               .ready_us = 10'000,
               .altitude_m = 20,
               .sigma_m = 0.3,
               .roll_rad = 1.2,
               .pitch_rad = 0,
               .synced_t_us = {}},
              collect);
  ASSERT_EQ(sent.size(), 2u);  // the heartbeat and ODOMETRY: at 69 degrees of roll no range
  EXPECT_TRUE(decode<Heartbeat>(sent[0]));
  EXPECT_TRUE(decode<Odometry>(sent[1]));
  sent.clear();
  // Eleven days later (a clock jump): one heartbeat, not a million.
  out.publish({.t_us = 1'000'000'000'000,
               .ready_us = 1'000'000'010'000,
               .altitude_m = 20,
               .sigma_m = 0.3,
               .roll_rad = {},
               .pitch_rad = {},
               .synced_t_us = {}},
              collect);
  EXPECT_EQ(sent.size(), 3u);
  sent.clear();
  out.publish({.t_us = INT64_MAX - 5,
               .ready_us = INT64_MAX,
               .altitude_m = 20,
               .sigma_m = 0.3,
               .roll_rad = {},
               .pitch_rad = {},
               .synced_t_us = {}},
              collect);  // the end of the clock: no endless loop, no overflow
  EXPECT_EQ(sent.size(), 3u);
}

TEST(AltitudeOutput, RejectsConfigsThatCannotWork) {
  EXPECT_THROW(AltitudeOutput({.distance_sensor = false, .odometry = false}), ConfigError);
  EXPECT_THROW(AltitudeOutput({.system_id = 0}), ConfigError);
  EXPECT_THROW(AltitudeOutput({.min_distance_m = 5, .max_distance_m = 2}), ConfigError);
  EXPECT_THROW(AltitudeOutput({.max_distance_m = 700}), ConfigError);
  EXPECT_THROW(AltitudeOutput({.odometry = true, .version = 1}), ConfigError);
  EXPECT_THROW(AltitudeOutput({.heartbeat_period_us = 0}), ConfigError);
}

TEST(ClockSync, AnswersRequestsAndEstimatesTheAutopilotsClock) {
  ClockSync sync(1, 197);
  const FrameHeader autopilot{.system_id = 1, .component_id = 1};
  // Its request: answered with our clock, echoing its time, addressed to it.
  const std::optional<Timesync> answer = sync.on_timesync({.tc1 = 0, .ts1 = 777}, autopilot, 5'000);
  ASSERT_TRUE(answer);
  EXPECT_EQ(answer->tc1, 5'000);
  EXPECT_EQ(answer->ts1, 777);
  EXPECT_EQ(answer->target_system, 1);
  EXPECT_EQ(answer->target_component, 1);
  EXPECT_FALSE(sync.synced());
  // Answers to ours: its clock runs 5 s ahead; round trips of 3 ms, then 1 ms (the better one).
  const std::int64_t ahead = 5'000'000'000;
  for (const auto& [sent, trip] : {std::pair<std::int64_t, std::int64_t>{1'000'000'000, 3'000'000},
                                   {2'000'000'000, 1'000'000},
                                   {3'000'000'000, 2'000'000}}) {
    const Timesync ours = sync.request(sent);
    EXPECT_EQ(ours.tc1, 0);
    EXPECT_FALSE(
        sync.on_timesync({.tc1 = sent + trip / 2 + ahead, .ts1 = ours.ts1, .target_system = 1, .target_component = 197},
                         autopilot, sent + trip));
  }
  ASSERT_TRUE(sync.synced());
  EXPECT_EQ(sync.offset_ns(), ahead);
  EXPECT_EQ(sync.round_trip_ns(), 1'000'000);
  // Not for us, from the future, or absurd: ignored, without overflow.
  EXPECT_FALSE(sync.on_timesync({.tc1 = 1, .ts1 = 4'000'000'000, .target_system = 9, .target_component = 9}, autopilot,
                                4'001'000'000));
  EXPECT_FALSE(sync.on_timesync({.tc1 = INT64_MAX, .ts1 = INT64_MIN}, autopilot, 4'000'000'000));
  EXPECT_FALSE(sync.on_timesync({.tc1 = INT64_MAX, .ts1 = 3'999'000'000}, autopilot, 4'000'000'000));
  EXPECT_FALSE(sync.on_timesync({.tc1 = 5, .ts1 = 9'000'000'000}, autopilot, 4'000'000'000));
  EXPECT_EQ(sync.offset_ns(), ahead);
  EXPECT_EQ(sync.answers(), 3);
  // The autopilot reboots: its clock starts again, and the old answers go.
  sync.on_timesync({.tc1 = 1'000'000 + 2'500'000, .ts1 = 5'000'000'000}, autopilot, 5'005'000'000);
  EXPECT_EQ(sync.resets(), 1);
  EXPECT_EQ(sync.offset_ns(), 3'500'000 - 5'002'500'000);
}

TEST(AutopilotInput, TurnsItsMessagesIntoSamples) {
  AutopilotInput input(1);
  const auto frame_of = [](const auto& message, std::uint8_t component = 1) {
    FrameWriter w(1, component);
    FrameParser parser(crc_extra_of);
    Frame out;
    parser.push(w.encode(message), [&](const Frame& f) { out = f; });
    return out;
  };
  // No airspeed yet: no telemetry.
  EXPECT_FALSE(input.on_frame(frame_of(Attitude{.time_boot_ms = 10, .roll = 0.1f})).telemetry);
  EXPECT_EQ(input.without_airspeed(), 1);
  EXPECT_FALSE(input.on_frame(frame_of(VfrHud{.airspeed = 15, .groundspeed = 17})).telemetry);
  input.on_frame(frame_of(LocalPositionNed{.time_boot_ms = 20, .vx = 14, .vy = -3, .vz = 1}));
  const auto t = input.on_frame(frame_of(Attitude{.time_boot_ms = 400, .roll = 0.25f, .pitch = -0.5f, .yaw = 1.5f}));
  ASSERT_TRUE(t.telemetry);
  EXPECT_EQ(t.telemetry->t, 400'000);
  EXPECT_EQ(t.telemetry->airspeed, 15);
  EXPECT_EQ(t.telemetry->roll, 0.25);
  EXPECT_EQ(*t.telemetry->yaw, 1.5);
  EXPECT_EQ(*t.telemetry->groundspeed, 17);
  EXPECT_EQ(*t.telemetry->vn, 14);
  EXPECT_TRUE(t.telemetry->has_ground_velocity());
  // The velocity is over 0.5 s old by now.
  EXPECT_FALSE(input.on_frame(frame_of(Attitude{.time_boot_ms = 600})).telemetry->vn);
  const auto i = input.on_frame(frame_of(HighresImu{.time_usec = 1234, .xacc = 1, .zgyro = 0.5f}));
  ASSERT_TRUE(i.imu);
  EXPECT_EQ(i.imu->t, 1234);
  EXPECT_EQ(i.imu->gz, 0.5);
  EXPECT_EQ(i.imu->ax, 1);
  EXPECT_FALSE(input.on_frame(frame_of(HighresImu{.time_usec = 5, .xgyro = std::nanf("")})).imu);
  // Another component's messages (a second autopilot, a camera) are not the autopilot's.
  EXPECT_FALSE(input.on_frame(frame_of(HighresImu{.time_usec = 9}, 100)).imu);
}

TEST(Tlog, IsBigEndianMicrosecondsThenTheFrame) {
  test::TempDir dir;
  const auto path = dir / "out.tlog";
  FrameWriter w(1, 197);
  const Bytes a = bytes_of(w.encode(Heartbeat{})), b = bytes_of(w.encode(DistanceSensor{.current_distance = 7}));
  {
    TlogWriter tlog(path);
    tlog.write(0x0102030405060708, a);
    tlog.write(1'700'000'000'123'456, b);
    tlog.commit();
  }
  std::ifstream in(path, std::ios::binary);
  const Bytes file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(file.size(), 16 + a.size() + b.size());
  EXPECT_EQ(Bytes(file.begin(), file.begin() + 8), (Bytes{1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_EQ(Bytes(file.begin() + 8, file.begin() + 8 + static_cast<std::ptrdiff_t>(a.size())), a);
  TlogReader reader(path, crc_extra_of);
  TlogRecord r;
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(r.t_us, 0x0102030405060708);
  ASSERT_TRUE(reader.next(r));
  EXPECT_EQ(r.t_us, 1'700'000'000'123'456);
  EXPECT_EQ(r.offset, static_cast<std::int64_t>(8 + a.size()));
  EXPECT_EQ(decode<DistanceSensor>(r.frame)->current_distance, 7);
  EXPECT_FALSE(reader.next(r));
}

TEST(Tlog, RefusesTimesBeforeZero) {
  test::TempDir dir;
  TlogWriter tlog(dir / "neg.tlog");
  FrameWriter w(1, 1);
  EXPECT_THROW(tlog.write(-1, w.encode(Heartbeat{})), InputError);
}

TEST(Tlog, ADamagedOrCutFileNamesTheRecordsOffset) {
  test::TempDir dir;
  FrameWriter w(1, 197);
  const Bytes a = bytes_of(w.encode(Heartbeat{})), b = bytes_of(w.encode(Attitude{.roll = 1}));
  Bytes file(8, 0);
  file.insert(file.end(), a.begin(), a.end());
  const std::size_t second = file.size();
  file.insert(file.end(), 8, 0);
  file.insert(file.end(), b.begin(), b.end());
  const auto expect_error_at = [&](const Bytes& content, std::size_t offset, const std::string& words) {
    const auto path = dir / "bad.tlog";
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(content.data()), static_cast<std::streamsize>(content.size()));
    TlogReader reader(path, crc_extra_of);
    TlogRecord r;
    try {
      while (reader.next(r)) {}
      ADD_FAILURE() << "no error for " << words;
    } catch (const InputError& e) {
      EXPECT_EQ(e.unit(), InputError::Unit::byte);
      EXPECT_EQ(e.position(), static_cast<std::int64_t>(offset)) << e.what();
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  expect_error_at(Bytes(file.begin(), file.end() - 3), second, "ends inside a frame");
  expect_error_at(Bytes(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(second) + 5), second, "time stamp");
  Bytes flipped = file;
  flipped[second + 8 + 12] ^= 1;
  expect_error_at(flipped, second, "bad checksum");
  Bytes no_start = file;
  no_start[second + 8] = 0x55;
  expect_error_at(no_start, second, "start byte");
  // A damaged frame that happens to hold a good one inside is still a damaged record.
  Bytes nested(8, 0);
  const Bytes inner = bytes_of(w.encode(Heartbeat{}));
  nested.insert(nested.end(), {0xFD, static_cast<std::uint8_t>(inner.size() + 4), 0, 0, 0, 1, 1, 30, 0, 0, 1, 2});
  nested.insert(nested.end(), inner.begin(), inner.end());
  nested.insert(nested.end(), {3, 4, 0x12, 0x34});
  expect_error_at(nested, 0, "bad checksum");
}

}  // namespace
}  // namespace evalt::mavlink
