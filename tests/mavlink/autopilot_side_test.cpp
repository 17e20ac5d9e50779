// The autopilot side of the MAVLink library: the altitude as the autopilot takes it (range along
// the body's down axis, its variance, the 60-degree rule, heartbeats), the clock sync, the
// autopilot's messages as samples, and the .tlog layout.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include "evalt/core/error.hpp"
#include "evalt/mavlink/altitude_output.hpp"
#include "evalt/mavlink/autopilot_link.hpp"
#include "evalt/mavlink/frame.hpp"
#include "evalt/mavlink/messages.hpp"
#include "evalt/mavlink/tlog.hpp"
#include "evalt/mavlink/udp_link.hpp"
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

TEST(AltitudeOutput, CountsTheEstimatesThatSentNoRangeAndTheFramesByMessage) {
  AltitudeOutput out({.distance_sensor = true, .odometry = false});
  SentMessages sent;
  const auto count = [&](std::int64_t, std::span<const std::uint8_t> frame) { sent.add(frame); };
  for (int k = 0; k < 5; ++k) {
    // Three of them at 69 degrees of roll: the 60-degree rule sends nothing for those.
    out.publish({.t_us = k * 20'000,
                 .ready_us = k * 20'000 + 10'000,
                 .altitude_m = 20,
                 .sigma_m = 0.3,
                 .roll_rad = k < 3 ? 1.2 : 0.1,
                 .pitch_rad = 0,
                 .synced_t_us = {}},
                count);
  }
  EXPECT_EQ(out.estimates(), 5);
  EXPECT_EQ(out.tilted(), 3);
  EXPECT_EQ(sent.distance_sensor, 2);
  EXPECT_EQ(sent.heartbeat, 1);
  EXPECT_EQ(sent.odometry, 0);
  EXPECT_EQ(sent.frames(), 3);
  EXPECT_EQ(sent_messages_text(sent), "2 DISTANCE_SENSOR, 0 ODOMETRY, 1 HEARTBEAT");
  EXPECT_NE(tilt_warning(3, 5).find("3 of 5 estimates sent no DISTANCE_SENSOR: the tilt was beyond 60 degrees"),
            std::string::npos);
  EXPECT_EQ(tilt_warning(0, 5), "");
  FrameWriter w(1, 1);
  sent.add(w.encode(Timesync{}));
  sent.add(Bytes{1, 2, 3});
  EXPECT_EQ(sent.other, 2);
}

TEST(AutopilotInput, DropsAndCountsSamplesBeyondThePhysicalLimits) {
  AutopilotInput input(1);
  const auto frame_of = [](const auto& message) {
    FrameWriter w(1, 1);
    FrameParser parser(crc_extra_of);
    Frame out;
    parser.push(w.encode(message), [&](const Frame& f) { out = f; });
    return out;
  };
  input.on_frame(frame_of(VfrHud{.airspeed = 15, .groundspeed = 17}));
  EXPECT_FALSE(input.on_frame(frame_of(Attitude{.time_boot_ms = 10, .roll = 1e30f})).telemetry);
  EXPECT_FALSE(input.on_frame(frame_of(Attitude{.time_boot_ms = 20, .pitch = -2.0f})).telemetry);
  EXPECT_FALSE(input.on_frame(frame_of(HighresImu{.time_usec = 30, .xacc = 1e6f})).imu);
  EXPECT_FALSE(input.on_frame(frame_of(HighresImu{.time_usec = 40, .ygyro = 500})).imu);
  EXPECT_EQ(input.implausible(), 4);
  EXPECT_NE(input.first_implausible().find("roll"), std::string::npos) << input.first_implausible();
  // An airspeed past the limits, taken from VFR_HUD, spoils the samples it goes into.
  input.on_frame(frame_of(VfrHud{.airspeed = 1e9f}));
  EXPECT_FALSE(input.on_frame(frame_of(Attitude{.time_boot_ms = 50, .roll = 0.1f})).telemetry);
  EXPECT_EQ(input.implausible(), 5);
  input.on_frame(frame_of(VfrHud{.airspeed = 15}));
  EXPECT_TRUE(input.on_frame(frame_of(Attitude{.time_boot_ms = 60, .roll = 3.0f, .pitch = 1.5f})).telemetry);
  EXPECT_TRUE(input.on_frame(frame_of(HighresImu{.time_usec = 70, .zacc = -9.8f, .zgyro = 60})).imu);
  EXPECT_EQ(input.implausible(), 5);
}

/// A UDP socket on 127.0.0.1 at an ephemeral port, to play the autopilot or a stranger.
class Sender {
public:
  Sender() : fd_(::socket(AF_INET, SOCK_DGRAM, 0)) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
  }
  ~Sender() { ::close(fd_); }
  void send_to(int port, std::span<const std::uint8_t> bytes) const {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to.sin_port = htons(static_cast<std::uint16_t>(port));
    ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  }
  /// What arrived within 200 ms; empty when nothing.
  Bytes received() const {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 200) <= 0) return {};
    Bytes b(2048);
    const ssize_t n = ::recv(fd_, b.data(), b.size(), 0);
    b.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
    return b;
  }

private:
  int fd_;
};

/// A free UDP port on this machine (bound and released: another process could take it, but
/// the test's link binds it at once).
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  socklen_t length = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &length);
  ::close(fd);
  return ntohs(a.sin_port);
}

TEST(UdpLink, ListeningAdoptsOnlyTheAutopilotAndNeverSwitchesPeers) {
  const int port = free_port();
  UdpLink link("udpin:" + std::to_string(port), 7);
  Sender stranger, gcs, autopilot, second;
  std::array<std::uint8_t, 2048> buffer{};
  const auto receive = [&] { return link.receive(buffer, std::chrono::milliseconds(200)); };
  const Bytes hello{'h', 'e', 'l', 'l', 'o'};
  stranger.send_to(port, hello);
  EXPECT_EQ(receive(), 0u);
  FrameWriter ground(255, 190), autopilot_of_1(1, 1), autopilot_of_7(7, 1), camera_of_7(7, 100);
  gcs.send_to(port, ground.encode(Heartbeat{}));  // a ground station: another system
  EXPECT_EQ(receive(), 0u);
  gcs.send_to(port, autopilot_of_1.encode(Heartbeat{}));  // the autopilot of another vehicle
  EXPECT_EQ(receive(), 0u);
  gcs.send_to(port, camera_of_7.encode(Heartbeat{}));  // the vehicle, but not its autopilot
  EXPECT_EQ(receive(), 0u);
  Bytes damaged = bytes_of(autopilot_of_7.encode(Heartbeat{}));
  damaged.back() ^= 0xFF;
  gcs.send_to(port, damaged);
  EXPECT_EQ(receive(), 0u);
  EXPECT_FALSE(link.has_peer());
  EXPECT_FALSE(link.send(hello));  // no peer yet: nothing goes out
  const Bytes heartbeat = bytes_of(autopilot_of_7.encode(Heartbeat{}));
  autopilot.send_to(port, heartbeat);
  EXPECT_EQ(receive(), heartbeat.size());
  EXPECT_TRUE(link.has_peer());
  // Once adopted, the peer stays: a valid autopilot frame from elsewhere is ignored and counted.
  second.send_to(port, autopilot_of_7.encode(Heartbeat{}));
  EXPECT_EQ(receive(), 0u);
  stranger.send_to(port, hello);
  EXPECT_EQ(receive(), 0u);
  autopilot.send_to(port, hello);  // the peer's own bytes go to the caller's parser, frames or not
  EXPECT_EQ(receive(), hello.size());
  EXPECT_EQ(link.ignored_datagrams(), 7u);
  EXPECT_EQ(link.ignored_frames(), 4u);
  const Bytes estimate = bytes_of(FrameWriter(7, 197).encode(DistanceSensor{.current_distance = 2200}));
  EXPECT_TRUE(link.send(estimate));
  EXPECT_EQ(autopilot.received(), estimate);
  EXPECT_TRUE(second.received().empty());
  EXPECT_TRUE(stranger.received().empty());
}

TEST(Tlog, DescribedByMessageWithItsTimeSpanAndBadChecksums) {
  test::TempDir dir;
  const auto path = dir / "run.tlog";
  FrameWriter w(1, 197);
  {
    TlogWriter tlog(path);
    tlog.write(1'000'000, w.encode(Heartbeat{}));
    for (int k = 0; k < 3; ++k) tlog.write(1'100'000 + k * 20'000, w.encode(DistanceSensor{.current_distance = 7}));
    tlog.write(2'000'000, w.encode(Heartbeat{}));
    tlog.commit();
  }
  EXPECT_TRUE(looks_like_tlog(path));
  // A bad checksum in the middle is counted and skipped by its length; a cut record ends it.
  Bytes extra(8, 0);
  extra[7] = 0x10;
  Bytes bad = bytes_of(w.encode(Attitude{.roll = 1}));
  bad[12] ^= 1;
  extra.insert(extra.end(), bad.begin(), bad.end());
  extra.insert(extra.end(), {0, 0, 0});
  std::ofstream(path, std::ios::binary | std::ios::app)
      .write(reinterpret_cast<const char*>(extra.data()), static_cast<std::streamsize>(extra.size()));
  const TlogInfo info = describe_tlog(path);
  EXPECT_EQ(info.records, 6);
  EXPECT_EQ(info.bad_checksums, 1);
  EXPECT_EQ(info.messages.at(Heartbeat::id), 2);
  EXPECT_EQ(info.messages.at(DistanceSensor::id), 3);
  EXPECT_EQ(info.first_us, 16);
  EXPECT_EQ(info.last_us, 2'000'000);
  EXPECT_EQ(info.backwards, 1);
  EXPECT_EQ(info.damaged_at, static_cast<std::int64_t>(std::filesystem::file_size(path) - 3));
  const std::string text = tlog_info_text("run.tlog", info);
  EXPECT_NE(text.find("message:     DISTANCE_SENSOR (132): 3"), std::string::npos) << text;
  EXPECT_NE(text.find("1 bad checksums"), std::string::npos) << text;
  EXPECT_NE(tlog_info_json("run.tlog", info).find("\"name\": \"HEARTBEAT\""), std::string::npos);
  // Named otherwise, a .tlog is still known by its first record; a CSV is not one.
  const auto renamed = dir / "estimates.bin";
  std::filesystem::copy_file(path, renamed);
  EXPECT_TRUE(looks_like_tlog(renamed));
  const auto csv = dir / "events.csv";
  std::ofstream(csv) << "t,x,y,p\n1000000,3,4,1\n";
  EXPECT_FALSE(looks_like_tlog(csv));
}

}  // namespace
}  // namespace evalt::mavlink
