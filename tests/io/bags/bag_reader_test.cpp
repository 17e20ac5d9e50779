#include "evalt/io/bags/bag_reader.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <limits>
#include <string>

#include "evalt/core/error.hpp"
#include "io/bags/bag_test_writer.hpp"

namespace evalt {
namespace {

using test::Bytes;
using test::PayloadWriter;
namespace fs = std::filesystem;

constexpr const char* dvs_md5 = "5e8beee5a6c107e504c2e78903c224b8";

fs::path temp_path(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "evalt_bag_reader_test";
  fs::create_directories(dir);
  return dir / name;
}

// A dvs_msgs/EventArray of events at the given microseconds, at (t % 7, t % 5).
Bytes events_at(std::initializer_list<std::uint32_t> us, std::uint32_t width = 8, std::uint32_t height = 6) {
  PayloadWriter w = PayloadWriter::ros1();
  w.header(100, 0, "cam").u32(height).u32(width).u32(static_cast<std::uint32_t>(us.size()));
  for (const std::uint32_t t : us)
    w.u16(static_cast<std::uint16_t>(t % 7)).u16(static_cast<std::uint16_t>(t % 5)).time(100, t * 1000).u8(t & 1);
  return w.bytes;
}

Bytes imu_at(std::uint32_t sec, std::uint32_t nsec, double gx) {
  PayloadWriter w = PayloadWriter::ros1();
  w.header(sec, nsec, "imu");
  for (int i = 0; i < 13; ++i) w.f64(0);
  w.f64(gx).f64(0).f64(0);
  for (int i = 0; i < 9; ++i) w.f64(0);
  w.f64(0).f64(0).f64(9.81);
  for (int i = 0; i < 9; ++i) w.f64(0);
  return w.bytes;
}

Bytes range_at(std::uint32_t sec, float r) {
  PayloadWriter w = PayloadWriter::ros1();
  w.header(sec, 0, "lidar").u8(1).f32(0.1f).f32(0.1f).f32(40).f32(r);
  return w.bytes;
}

test::Ros1BagWriter flight() {
  test::Ros1BagWriter w;
  w.connections = {{0, "/dvs/events", "dvs_msgs/EventArray", dvs_md5, ""},
                   {1, "/imu", "sensor_msgs/Imu", "6a62c6daae103f4ff57a132d6f95cec2", ""},
                   {2, "/lidar", "sensor_msgs/Range", "c005c34273dc426c67a020a87bc24148", ""},
                   {3, "/camera/image", "sensor_msgs/Image", "060021388200f6f0f447d0fcd9c64743", ""}};
  w.chunks = {{{0, 1, events_at({1, 2, 3})}, {1, 2, imu_at(100, 2'500, 0.5)}, {3, 3, {1, 2, 3}}},
              {{0, 4, events_at({3, 5})}, {2, 5, range_at(100, 7.5f)}, {1, 6, imu_at(0, 0, 0.25)}},
              {{0, 7, events_at({9})}, {1, 8, imu_at(100, 9'000, -1)}}};
  return w;
}

BagReader open(const test::Ros1BagWriter& w, const std::string& name, BagReaderConfig config = {}) {
  const fs::path path = temp_path(name);
  test::write_file(path, w.bytes());
  return BagReader(path, std::move(config));
}

TEST(BagReader, FindsEachStreamByTypeAndReadsItInTimeOrder) {
  BagReader reader = open(flight(), "flight.bag");
  ASSERT_TRUE(reader.events_topic());
  EXPECT_EQ(reader.topics()[*reader.events_topic()].name, "/dvs/events");
  EXPECT_EQ(reader.topics()[*reader.imu_topic()].name, "/imu");
  EXPECT_EQ(reader.topics()[*reader.range_topic()].name, "/lidar");
  EXPECT_FALSE(reader.pose_topic());
  EXPECT_EQ(reader.resolution(), cv::Size(8, 6));
  const EventBuffer events = read_all(reader);
  std::vector<std::int64_t> times;
  for (const Event& e : events) times.push_back(e.t - 100'000'000);
  EXPECT_EQ(times, (std::vector<std::int64_t>{1, 2, 3, 3, 5, 9}));
  EXPECT_EQ(events[4], (Event{100'000'005, 5, 0, 1}));
  const auto imu = reader.imu();
  ASSERT_EQ(imu.size(), 3u);
  // The zero stamp takes its record time (6 ns: 0 us) and sorts first.
  EXPECT_EQ(imu[0].t, 0);
  EXPECT_EQ(imu[0].gx, 0.25);
  EXPECT_EQ(imu[1].t, 100'000'002);
  EXPECT_EQ(imu[2].gx, -1);
  EXPECT_EQ(imu[2].az, 9.81);
  EXPECT_EQ(reader.time_source(), "header stamp (record time for 1 messages whose stamp is zero)");
  const auto ranges = reader.ranges();
  ASSERT_EQ(ranges.size(), 1u);
  EXPECT_EQ(ranges[0].range, 7.5);
  // Rewound after the sample passes: the events read again.
  EXPECT_EQ(read_all(reader).size(), 6u);
  const BagSummary s = reader.summarize();
  EXPECT_EQ(s.format, "ROS 1 bag");
  EXPECT_EQ(s.events, 6);
  EXPECT_EQ(s.first_t, 100'000'001);
  EXPECT_EQ(s.last_t, 100'000'009);
  EXPECT_EQ(s.imu_samples, 3);
  EXPECT_EQ(s.ranges, 1);
  EXPECT_TRUE(s.indexed);
  const std::string text = bag_summary_text(s);
  EXPECT_NE(text.find("  /dvs/events (dvs_msgs/EventArray): 3 messages\n"), std::string::npos) << text;
  EXPECT_NE(text.find("events: /dvs/events, 6\nresolution: 8x6\nevents span: 100000001 .. 100000009 us\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("poses: none\n"), std::string::npos) << text;
}

TEST(BagReader, MergesMessagesOutOfOrderByOneAndRefusesMore) {
  auto w = flight();
  w.chunks = {{{0, 1, events_at({10, 20})}, {0, 2, events_at({15, 30})}, {0, 3, events_at({25, 40})}}};
  BagReader reader = open(w, "overlap.bag");
  std::vector<std::int64_t> times;
  for (const Event& e : read_all(reader)) times.push_back(e.t - 100'000'000);
  EXPECT_EQ(times, (std::vector<std::int64_t>{10, 15, 20, 25, 30, 40}));

  w.chunks = {{{0, 1, events_at({10, 20})}, {0, 2, events_at({30})}, {0, 3, events_at({40})}, {0, 4, events_at({25})}}};
  BagReader late = open(w, "late.bag");
  try {
    read_all(late);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("more than one message"), std::string::npos) << e.what();
    EXPECT_GT(e.position(), 4109);
  }
}

TEST(BagReader, RefusesAChangingSensorSizeAndEventsOutsideIt) {
  auto w = flight();
  w.chunks = {{{0, 1, events_at({1})}, {0, 2, events_at({2}, 9, 6)}}};
  BagReader reader = open(w, "resize.bag");
  EXPECT_THROW(read_all(reader), InputError);
  w.chunks = {{{0, 1, events_at({6}, 6, 6)}}};  // x = 6 % 7 = 6 on a 6-wide sensor
  // The first message is read at opening, for the sensor size.
  EXPECT_THROW(open(w, "outside.bag"), InputError);
}

TEST(BagReader, ChoosesAmongCandidatesOnlyByName) {
  auto w = flight();
  w.connections.push_back({4, "/right/events", "dvs_msgs/EventArray", dvs_md5, ""});
  w.chunks[0].push_back({4, 9, events_at({50})});
  try {
    open(w, "two.bag");
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("/dvs/events (dvs_msgs/EventArray), /right/events"), std::string::npos) << what;
    EXPECT_NE(what.find("--events-topic"), std::string::npos) << what;
  }
  BagReader right = open(w, "two.bag", {.events_topic = "/right/events"});
  EXPECT_EQ(read_all(right).size(), 1u);
  EXPECT_THROW(open(w, "two.bag", {.events_topic = "/nope"}), ConfigError);
  EXPECT_THROW(open(w, "two.bag", {.events_topic = "/events", .imu_topic = "/lidar"}), ConfigError);
  w.connections.back().md5sum = "0123456789abcdef0123456789abcdef";  // a changed definition
  EXPECT_THROW(open(w, "changed.bag", {.events_topic = "/right/events"}), InputError);
  // Found by type, the changed one is no candidate.
  BagReader one = open(w, "changed.bag");
  EXPECT_EQ(one.topics()[*one.events_topic()].name, "/dvs/events");
}

TEST(BagReader, RefusesWhatItCannotOpen) {
  const fs::path mcap = temp_path("x.mcap");
  test::write_file(mcap, test::text_bytes("\x89MCAP0\r\n and more"));  // an MCAP cut in its Header
  EXPECT_THROW(open_bag_container(mcap), InputError);
  EXPECT_THROW(open_bag_container(temp_path("missing.bag")), InputError);
}

Bytes pose_at(std::uint32_t sec, double px, double qw) {
  PayloadWriter w = PayloadWriter::ros1();
  w.header(sec, 0, "world").f64(px).f64(2).f64(3).f64(0).f64(0).f64(0).f64(qw);
  return w.bytes;
}

TEST(BagReader, APoseMustBeAPlaceAndARotation) {
  test::Ros1BagWriter w;
  w.connections = {{0, "/pose", "geometry_msgs/PoseStamped", "d3812c3cbc69362b77dc0b19b345f8f5", ""}};
  w.chunks = {{{0, 1, pose_at(100, 1, 1)}, {0, 2, pose_at(101, -4, -1)}}};
  const std::vector<PoseSample> poses = open(w, "poses.bag").poses();
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_EQ(poses[1].t, 101'000'000);
  EXPECT_EQ(poses[1].px, -4);
  EXPECT_EQ(poses[1].qw, -1);
  // The zeros of an unset message, and NaN, are errors naming the message.
  w.chunks = {{{0, 1, pose_at(100, 1, 1)}, {0, 2, pose_at(101, 1, 0)}}};
  try {
    open(w, "unset.bag").poses();
    ADD_FAILURE() << "a zero quaternion was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("quaternion has length 0, not 1"), std::string::npos) << e.what();
  }
  w.chunks = {{{0, 1, pose_at(100, std::numeric_limits<double>::quiet_NaN(), 1)}}};
  EXPECT_THROW(open(w, "nan.bag").poses(), InputError);
}

TEST(BagReader, TheSensorIsTheFirstEventMessageThatDeclaresOne) {
  test::Ros1BagWriter w = flight();
  PayloadWriter empty = PayloadWriter::ros1();
  empty.header(99, 0, "cam").u32(0).u32(0).u32(0);  // a driver's message before the camera is up
  w.chunks.insert(w.chunks.begin(), {{0, 0, empty.bytes}});
  BagReader reader = open(w, "empty_first.bag");
  EXPECT_EQ(reader.resolution(), cv::Size(8, 6));
  EXPECT_EQ(read_all(reader).size(), 6u);
}

}  // namespace
}  // namespace evalt
