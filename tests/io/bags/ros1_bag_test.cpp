#include "evalt/io/bags/ros1_bag.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "evalt/core/error.hpp"
#include "io/bags/bag_test_writer.hpp"

namespace evalt {
namespace {

using test::Bytes;
namespace fs = std::filesystem;

fs::path temp_path(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "evalt_ros1_bag_test";
  fs::create_directories(dir);
  return dir / name;
}

struct Read {
  std::size_t topic;
  std::int64_t time_ns, offset;
  Bytes payload;
};

std::vector<Read> read_all(Ros1Bag& bag, std::vector<std::size_t> topics) {
  std::erase_if(topics, [&](std::size_t t) { return t >= bag.topics().size(); });
  bag.select(topics);
  std::vector<Read> out;
  BagMessage m;
  while (bag.next(m)) out.push_back({m.topic, m.record_time_ns, m.offset, Bytes(m.payload.begin(), m.payload.end())});
  return out;
}

// Three connections: 0 and 2 publish /a (one topic to the reader), 1 publishes /b; three chunks,
// the second of /b alone.
test::Ros1BagWriter three_chunks(const std::string& compression) {
  test::Ros1BagWriter w;
  w.compression = compression;
  w.connections = {{0, "/a", "std_msgs/String", "992ce8a1687cec8c8bd883ec73ca41d1", "string data\n"},
                   {1, "/b", "std_msgs/UInt8", "7c8164229e7d2c17eb95e9231617fdee", "uint8 data\n"},
                   {2, "/a", "std_msgs/String", "992ce8a1687cec8c8bd883ec73ca41d1", "string data\n"}};
  w.chunks = {{{0, 1'000'000'001, {1, 0, 0, 0, 'x'}}, {1, 1'000'000'002, {9}}},
              {{1, 2'000'000'000, {8}}, {1, 2'000'000'500, {7}}},
              {{2, 3'000'000'000, {1, 0, 0, 0, 'y'}}, {0, 3'500'000'000, {1, 0, 0, 0, 'z'}}}};
  return w;
}

TEST(Ros1Bag, ReadsAHandBuiltBagWordByWord) {
  Bytes b = test::text_bytes("#ROSBAG V2.0\n");  // 13 bytes of magic
  // Bag header record at 13: op=0x03, index_pos, conn_count=1, chunk_count=1, padded to 4096.
  test::Fields bag_header;
  bag_header.op(0x03).add("index_pos", test::u64_bytes(0)).add("conn_count", test::u32_bytes(1));
  bag_header.add("chunk_count", test::u32_bytes(1));
  test::put_record(b, bag_header, Bytes(4096 - 8 - bag_header.bytes.size(), ' '));
  ASSERT_EQ(b.size(), 13u + 4096u);
  // The chunk's contents: a connection record, then one message data record.
  Bytes inner;
  test::Fields conn_header;  // op=0x07, conn=5 (uint32), topic=/t
  conn_header.op(0x07).add("conn", test::u32_bytes(5)).add("topic", test::text_bytes("/t"));
  test::Fields conn_data;
  conn_data.add("topic", test::text_bytes("/t")).add("type", test::text_bytes("std_msgs/UInt8"));
  conn_data.add("md5sum", test::text_bytes("7c8164229e7d2c17eb95e9231617fdee"));
  conn_data.add("message_definition", test::text_bytes("uint8 data\n"));
  test::put_record(inner, conn_header, conn_data.bytes);
  const std::size_t message_in_chunk = inner.size();
  test::Fields msg_header;  // op=0x02, conn=5, time = 1 s 2 ns as uint32 sec, uint32 nsec
  msg_header.op(0x02).add("conn", test::u32_bytes(5)).add("time", test::time_bytes(1'000'000'002));
  test::put_record(inner, msg_header, Bytes{42});
  // The chunk record at 4109: compression=none, size = the contents' length.
  const std::size_t chunk_at = b.size();
  test::Fields chunk_header;
  chunk_header.op(0x05)
      .add("compression", test::text_bytes("none"))
      .add("size", test::u32_bytes(static_cast<std::uint32_t>(inner.size())));
  test::put_record(b, chunk_header, inner);
  const std::size_t chunk_data_at = chunk_at + 4 + chunk_header.bytes.size() + 4;
  // The index: the connection again, then one chunk info: ver=1, chunk_pos, times, count=1 and
  // its data (conn 5, 1 message).
  const std::size_t index_at = b.size();
  test::put_record(b, conn_header, conn_data.bytes);
  test::Fields info;
  info.op(0x06).add("ver", test::u32_bytes(1)).add("chunk_pos", test::u64_bytes(chunk_at));
  info.add("start_time", test::time_bytes(1'000'000'002)).add("end_time", test::time_bytes(1'000'000'002));
  info.add("count", test::u32_bytes(1));
  Bytes info_data = test::u32_bytes(5);
  test::put_u32(info_data, 1);
  test::put_record(b, info, info_data);
  // index_pos is the bag header's first field value: after 13 + 4 (header length) + 4 (field
  // length) + 3 ("op=") + 1 (0x03) + 4 (field length) + 10 ("index_pos=").
  const Bytes pos = test::u64_bytes(index_at);
  std::copy(pos.begin(), pos.end(), b.begin() + 13 + 4 + 4 + 4 + 4 + 10);
  const fs::path path = temp_path("hand.bag");
  test::write_file(path, b);

  Ros1Bag bag(path);
  EXPECT_TRUE(bag.indexed());
  EXPECT_EQ(bag.compression(), "none");
  ASSERT_EQ(bag.topics().size(), 1u);
  EXPECT_EQ(bag.topics()[0].name, "/t");
  EXPECT_EQ(bag.topics()[0].type, "std_msgs/UInt8");
  EXPECT_EQ(bag.topics()[0].definition, "uint8 data\n");
  EXPECT_EQ(bag.topics()[0].messages, 1);
  const auto all = read_all(bag, {0});
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].time_ns, 1'000'000'002);
  EXPECT_EQ(all[0].payload, Bytes{42});
  // An uncompressed chunk's message is found at its own byte.
  EXPECT_EQ(all[0].offset, static_cast<std::int64_t>(chunk_data_at + message_in_chunk));
}

class Ros1BagCompression : public testing::TestWithParam<std::string> {};

TEST_P(Ros1BagCompression, ReadsEveryChunkAndMergesConnectionsOfOneTopic) {
  const fs::path path = temp_path("three_" + GetParam() + ".bag");
  test::write_file(path, three_chunks(GetParam()).bytes());
  Ros1Bag bag(path);
  EXPECT_TRUE(bag.indexed());
  EXPECT_EQ(bag.compression(), GetParam());
  EXPECT_EQ(bag.chunk_count(), 3u);
  ASSERT_EQ(bag.topics().size(), 2u);
  EXPECT_EQ(bag.topics()[0].name, "/a");
  EXPECT_EQ(bag.topics()[0].messages, 3);
  EXPECT_EQ(bag.topics()[1].messages, 3);
  const auto a = read_all(bag, {0});
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a[0].payload.back(), 'x');
  EXPECT_EQ(a[1].payload.back(), 'y');
  EXPECT_EQ(a[2].payload.back(), 'z');
  EXPECT_EQ(a[2].time_ns, 3'500'000'000);
  const auto both = read_all(bag, {0, 1});
  ASSERT_EQ(both.size(), 6u);
  EXPECT_EQ(both[1].topic, 1u);
  EXPECT_EQ(both[3].payload, Bytes{7});
  EXPECT_TRUE(read_all(bag, {}).empty());
}

TEST_P(Ros1BagCompression, ScansABagWhoseIndexWasNeverWritten) {
  auto w = three_chunks(GetParam());
  w.write_index = false;  // index_pos 0: the recorder stopped before closing the bag
  const fs::path path = temp_path("unindexed_" + GetParam() + ".bag");
  test::write_file(path, w.bytes());
  Ros1Bag bag(path);
  EXPECT_FALSE(bag.indexed());
  ASSERT_EQ(bag.topics().size(), 2u);
  EXPECT_EQ(bag.topics()[0].messages, 3);
  EXPECT_EQ(bag.topics()[1].messages, 3);
  EXPECT_EQ(read_all(bag, {0, 1}).size(), 6u);
  EXPECT_TRUE(bag.salvage_summary().empty());
}

TEST_P(Ros1BagCompression, ScansABagCutWhereItsIndexBegins) {
  const Bytes whole = three_chunks(GetParam()).bytes();
  const fs::path whole_path = temp_path("whole_" + GetParam() + ".bag");
  test::write_file(whole_path, whole);
  Ros1Bag indexed(whole_path);
  const auto expected = read_all(indexed, {0, 1});
  // index_pos: the first field of the bag header (see the hand-built test).
  std::uint64_t index_pos = 0;
  for (int i = 7; i >= 0; --i) index_pos = index_pos << 8 | whole[13 + 16 + 10 + static_cast<std::size_t>(i)];
  const fs::path path = temp_path("cut_" + GetParam() + ".bag");
  test::write_file(path, Bytes(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(index_pos)));
  Ros1Bag bag(path);
  EXPECT_FALSE(bag.indexed());
  const auto got = read_all(bag, {0, 1});
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].payload, expected[i].payload);
    EXPECT_EQ(got[i].time_ns, expected[i].time_ns);
  }
}

INSTANTIATE_TEST_SUITE_P(Compressions, Ros1BagCompression, testing::Values("none", "bz2", "lz4"));

TEST(Ros1Bag, ReadsOnlyTheChunksThatHoldTheSelectedTopics) {
  const Bytes b = three_chunks("none").bytes();
  // Damage the second chunk (of /b alone): its message payload byte 8 becomes a bad record.
  Bytes damaged = b;
  const Bytes needle = test::text_bytes("compression=none");
  std::size_t second = 0;
  for (std::size_t i = 0, found = 0; i + needle.size() < damaged.size(); ++i)
    if (std::equal(needle.begin(), needle.end(), damaged.begin() + static_cast<std::ptrdiff_t>(i)) && ++found == 2) {
      second = i;
      break;
    }
  ASSERT_GT(second, 0u);
  // The chunk's data starts after `size=` and the data length: its first record's header length.
  const std::size_t data_at = second + needle.size() + 4 + 9 + 4;
  damaged[data_at + 3] = 0x7F;  // a record header length of about 2 GB
  const fs::path path = temp_path("damaged_b.bag");
  test::write_file(path, damaged);
  Ros1Bag bag(path);
  EXPECT_EQ(read_all(bag, {0}).size(), 3u);  // /a never reads the chunk of /b
  EXPECT_THROW(read_all(bag, {1}), InputError);
}

TEST(Ros1Bag, EveryCutIsAnErrorOrTheWholeChunksBeforeIt) {
  auto w = three_chunks("lz4");
  const Bytes whole = w.bytes();
  w.write_index = false;
  const Bytes chunks_only = w.bytes();
  const fs::path full_path = temp_path("full.bag");
  test::write_file(full_path, whole);
  Ros1Bag full(full_path);
  const auto expected = read_all(full, {0, 1});
  const fs::path path = temp_path("cut_at.bag");
  for (std::size_t n = 0; n < whole.size(); ++n) {
    // Inside the bag header's padding (spaces) every cut is the same cut.
    if (n > 13 + 80 && n < 13 + 4090) continue;
    test::write_file(path, Bytes(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(n)));
    for (const bool salvage : {false, true}) {
      try {
        Ros1Bag bag(path, {.salvage = salvage});
        const auto got = read_all(bag, {0, 1});
        ASSERT_LE(got.size(), expected.size()) << n;
        for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i].payload, expected[i].payload) << n;
        // Strictly, only a cut where the chunks end reads at all, and then reads everything.
        if (!salvage || n >= chunks_only.size()) {
          EXPECT_EQ(got.size(), expected.size()) << n;
        }
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos);
        EXPECT_EQ(e.unit(), InputError::Unit::byte) << n << ": " << e.what();
        // With salvage, only a cut bag header stops the reading.
        if (salvage) {
          EXPECT_LT(n, 13u + 4096u) << e.what();
        }
      }
    }
  }
}

void expect_error(const Bytes& b, const std::string& name, const std::string& words, Ros1BagConfig config = {}) {
  const fs::path path = temp_path(name);
  test::write_file(path, b);
  try {
    Ros1Bag bag(path, config);
    read_all(bag, {0});
    ADD_FAILURE() << name << ": no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

std::size_t find(const Bytes& b, const std::string& text) {
  const Bytes needle = test::text_bytes(text);
  return static_cast<std::size_t>(std::search(b.begin(), b.end(), needle.begin(), needle.end()) - b.begin());
}

TEST(Ros1Bag, RefusesDamageByName) {
  expect_error(test::text_bytes("#ROSBAG V1.2\n"), "v12.bag", "version '1.2");
  expect_error(test::text_bytes("PK\3\4 not a bag at all"), "zip.bag", "not a ROS 1 bag");
  auto w = three_chunks("none");
  w.compression = "zstd";
  // The writer stores the chunk as is, under a name no ROS 1 recorder uses.
  expect_error(w.bytes(), "zstd.bag", "'zstd' is not one of none, bz2, lz4");
  Bytes b = three_chunks("none").bytes();
  Bytes size_wrong = b;
  size_wrong[find(b, "size=") + 5] ^= 1;
  expect_error(size_wrong, "size.bag", "declares size");
  Bytes no_equals = b;
  no_equals[find(b, "compression=") + 11] = '_';
  expect_error(no_equals, "noeq.bag", "without '='");
  auto unindexed = three_chunks("none");
  unindexed.write_index = false;
  Bytes undeclared = unindexed.bytes();
  undeclared[find(undeclared, "conn=\1") + 5] = 9;  // connection 1's record declares 9 instead
  expect_error(undeclared, "undeclared.bag", "connection");
  expect_error(three_chunks("none").bytes(), "big.bag", "accepted", {.max_chunk_bytes = 16});
  Bytes lz4 = three_chunks("lz4").bytes();
  lz4[find(lz4, "compression=lz4") + 15 + 9 + 4 + 20] ^= 0x55;  // inside the first frame
  expect_error(lz4, "lz4.bag", "lz4 chunk");
}

TEST(Ros1Bag, NamesAChunkThatWasNeverFinished) {
  // A recorder killed inside a chunk leaves its header's sizes 0 and the messages loose after it.
  test::Ros1BagWriter w = three_chunks("none");
  w.write_index = false;
  w.chunks.resize(1);
  Bytes b = w.bytes();
  const std::size_t size_at = find(b, "size=") + 5;
  const std::size_t data_length_at = size_at + 4;
  for (std::size_t i = 0; i < 4; ++i) b[size_at + i] = 0, b[data_length_at + i] = 0;
  const fs::path path = temp_path("unfinished.bag");
  test::write_file(path, b);
  try {
    Ros1Bag bag(path);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("never finished"), std::string::npos) << e.what();
  }
  Ros1Bag salvaged(path, {.salvage = true});
  EXPECT_TRUE(read_all(salvaged, {0, 1}).empty());
  EXPECT_NE(salvaged.salvage_summary().find("never finished"), std::string::npos);
}

TEST(Ros1Bag, SalvageRebuildsADamagedIndexByAScan) {
  Bytes b = three_chunks("none").bytes();
  // The last chunk info's chunk_pos points outside the chunks.
  const std::size_t last_info = b.size() - 100;
  const std::size_t at =
      find(Bytes(b.begin() + static_cast<std::ptrdiff_t>(last_info), b.end()), "chunk_pos=") + last_info + 10;
  b[at + 6] = 0x7F;
  const fs::path path = temp_path("bad_index.bag");
  test::write_file(path, b);
  EXPECT_THROW(Ros1Bag{path}, InputError);
  Ros1Bag bag(path, {.salvage = true});
  EXPECT_FALSE(bag.indexed());
  EXPECT_NE(bag.salvage_summary().find("rebuilt by a scan"), std::string::npos);
  EXPECT_EQ(read_all(bag, {0, 1}).size(), 6u);
}

}  // namespace
}  // namespace evalt
