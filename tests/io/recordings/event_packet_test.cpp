// event_camera_msgs/EventPacket through EventFileReader and BagReader: EVT3 payloads made by the
// Prophesee test writer, split across packets at odd byte offsets (inside 16-bit words), in a
// ROS 1 bag and in an MCAP file (CDR); and mono packets. The EVT3 events must come back exactly,
// shifted onto the bag's clock by (first packet's stamp - first event's sensor time), as
// evt3_packets.hpp documents, the same on every pass (rewind, summarize).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "evalt/io/bags/bag_reader.hpp"
#include "evalt/io/events/event_file.hpp"
#include "evalt/io/events/event_file_info.hpp"
#include "io/bags/bag_test_writer.hpp"
#include "io/bags/mcap_test_writer.hpp"
#include "io/events/prophesee_test_writer.hpp"
#include "io/recordings/recording_expectations.hpp"

namespace evalt {
namespace {

namespace fs = std::filesystem;
using test::Bytes;
using test::PayloadWriter;

constexpr const char* packet_md5 = "8a6101b351a64529ac77bd8b71074e52";
constexpr std::uint64_t stamp0_ns = 1'700'000'000'250'000'123;  // the first packet's stamp
constexpr std::uint64_t packet_gap_ns = 1'000'333;

Bytes packet(PayloadWriter w, std::uint64_t stamp_ns, const std::string& encoding, std::uint64_t time_base,
             const std::string& payload, std::uint64_t seq) {
  w.header(static_cast<std::uint32_t>(stamp_ns / 1'000'000'000), static_cast<std::uint32_t>(stamp_ns % 1'000'000'000),
           "event_cam");
  w.u32(480).u32(640).u64(seq).u64(time_base).string(encoding).u8(0);
  w.u32(static_cast<std::uint32_t>(payload.size()));
  w.bytes.insert(w.bytes.end(), payload.begin(), payload.end());
  return w.bytes;
}

struct Split {
  EventBuffer events;                // as encoded, sensor time
  std::vector<std::string> pieces;   // the EVT3 stream, cut at odd offsets
};

Split evt3_split() {
  Split s;
  s.events = test::prophesee::random_events(4000, 640, 480, 3'000'000, 4, 11);
  const std::string words = test::prophesee::encode_evt3(s.events, 5);
  // Odd sizes: every cut but the last falls inside a 16-bit word. The first piece holds events.
  std::size_t at = 0;
  for (std::size_t k = 0; at < words.size(); ++k) {
    const std::size_t size = std::min<std::size_t>(words.size() - at, 101 + 2 * ((k * 389) % 700));
    s.pieces.push_back(words.substr(at, size));
    at += size;
  }
  return s;
}

EventBuffer on_bag_clock(const EventBuffer& sensor) {
  EventBuffer out = sensor;
  const std::int64_t offset = static_cast<std::int64_t>(stamp0_ns / 1000) - sensor.front().t;
  for (Event& e : out) e.t += offset;
  return out;
}

fs::path evt3_ros1_bag(const fs::path& dir, const Split& s) {
  test::Ros1BagWriter w;
  w.compression = "lz4";
  w.connections = {{0, "/event_camera/events", "event_camera_msgs/EventPacket", packet_md5, ""}};
  for (std::size_t k = 0; k < s.pieces.size(); ++k) {
    if (k % 4 == 0) w.chunks.emplace_back();
    const std::uint64_t stamp = stamp0_ns + k * packet_gap_ns;
    // time_base is undefined for evt3: a value that would move the events if it were used.
    w.chunks.back().push_back({0, stamp + 500, packet(PayloadWriter::ros1(), stamp, "evt3", 987'654'321, s.pieces[k], k)});
  }
  const fs::path path = dir / "evt3.bag";
  test::write_file(path, w.bytes());
  return path;
}

fs::path evt3_mcap(const fs::path& dir, const Split& s) {
  test_mcap::FileBuilder f;
  f.append(test_mcap::schema(1, "event_camera_msgs/msg/EventPacket", "# EventPacket"));
  f.append(test_mcap::channel(1, 1, "/event_camera/events"));
  for (std::size_t k = 0; k < s.pieces.size(); ++k) {
    const std::uint64_t stamp = stamp0_ns + k * packet_gap_ns;
    f.append(test_mcap::message(1, static_cast<std::uint32_t>(k), stamp + 500,
                                packet(PayloadWriter::cdr_le(), stamp, "evt3", 0, s.pieces[k], k)));
  }
  return test_mcap::write_file(dir / "evt3.mcap", f.finish(false));
}

TEST(EventPackets, Evt3SplitInsideWordsReadsBackExactlyOnTheBagClock) {
  const fs::path dir = test::scratch_dir("evalt-evt3-packets");
  const Split s = evt3_split();
  ASSERT_GT(s.pieces.size(), 8u);
  const EventBuffer want = on_bag_clock(s.events);
  for (const fs::path& path : {evt3_ros1_bag(dir, s), evt3_mcap(dir, s)}) {
    SCOPED_TRACE(path.filename().string());
    EventFileReader reader(path);
    EXPECT_EQ(reader.resolution(), cv::Size(640, 480));
    test::expect_same_events(read_all(reader), want, path.filename().string());

    BagReader bag(path);
    test::expect_same_events(read_all(bag), want, "first pass");
    bag.rewind();
    test::expect_same_events(read_all(bag), want, "after rewind");
    const BagSummary summary = bag.summarize();
    EXPECT_EQ(summary.events, static_cast<std::int64_t>(want.size()));
    EXPECT_EQ(summary.first_t, want.front().t);
    EXPECT_EQ(summary.last_t, want.back().t);
    bag.rewind();
    test::expect_same_events(read_all(bag), want, "after summarize");

    const EventFileInfo info = describe_event_file(path);
    EXPECT_EQ(info.event_count, static_cast<std::int64_t>(want.size()));
    EXPECT_EQ(info.first_t, want.front().t);
    EXPECT_EQ(info.last_t, want.back().t);
  }
  fs::remove_all(dir);
}

// event_camera_codecs' mono: one little-endian uint64 an event (bits 0-31 ns after time_base,
// 32-47 x, 48-62 y, 63 polarity).
std::string mono(const EventBuffer& events, std::uint64_t time_base_ns) {
  std::string out;
  for (const Event& e : events) {
    const std::uint64_t rel = static_cast<std::uint64_t>(e.t) * 1000 + 999 - time_base_ns;  // floors back to e.t
    const std::uint64_t word = (rel & 0xFFFFFFFFu) | (std::uint64_t{e.x} << 32) | (std::uint64_t{e.y} << 48) |
                               (std::uint64_t{e.polarity} << 63);
    test::prophesee::put32(out, static_cast<std::uint32_t>(word));
    test::prophesee::put32(out, static_cast<std::uint32_t>(word >> 32));
  }
  return out;
}

TEST(EventPackets, MonoPacketsReadThroughEventFileReader) {
  const fs::path dir = test::scratch_dir("evalt-mono-packets");
  const EventBuffer events = test::prophesee::random_events(900, 640, 480, 1'700'000'000'000'000, 3, 5);
  test::Ros1BagWriter w;
  w.connections = {{0, "/events", "event_camera_msgs/EventPacket", packet_md5, ""}};
  test_mcap::FileBuilder f;
  f.append(test_mcap::schema(1, "event_camera_msgs/msg/EventPacket", "# EventPacket"));
  f.append(test_mcap::channel(1, 1, "/events"));
  w.chunks.emplace_back();
  for (std::size_t at = 0, k = 0; at < events.size(); at += 200, ++k) {
    const EventBuffer part(events.begin() + static_cast<std::ptrdiff_t>(at),
                           events.begin() + static_cast<std::ptrdiff_t>(std::min(at + 200, events.size())));
    const std::uint64_t base = static_cast<std::uint64_t>(part.front().t) * 1000 - 777;  // ns, not whole us
    const std::string payload = mono(part, base);
    w.chunks.back().push_back({0, base, packet(PayloadWriter::ros1(), base, "mono", base, payload, k)});
    f.append(test_mcap::message(1, static_cast<std::uint32_t>(k), base,
                                packet(PayloadWriter::cdr_le(), base, "mono", base, payload, k)));
  }
  test::write_file(dir / "mono.bag", w.bytes());
  test_mcap::write_file(dir / "mono.mcap", f.finish(false));
  for (const char* name : {"mono.bag", "mono.mcap"}) {
    EventFileReader reader(dir / name);
    test::expect_same_events(read_all(reader), events, name);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace evalt
