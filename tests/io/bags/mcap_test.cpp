#include "evalt/io/bags/mcap.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "evalt/core/error.hpp"
#include "io/bags/mcap_test_writer.hpp"

namespace evalt {
namespace {

using test_mcap::Bytes;
namespace fs = std::filesystem;

fs::path temp_dir() {
  const fs::path dir = fs::temp_directory_path() / ("evalt-mcap-test-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

struct Read {
  std::size_t topic;
  std::int64_t t;
  Bytes payload;
};

std::vector<Read> read_all(McapFile& file) {
  std::vector<Read> out;
  BagMessage m;
  while (file.next(m)) out.push_back({m.topic, m.record_time_ns, Bytes(m.payload.begin(), m.payload.end())});
  return out;
}

// The smallest useful file, byte by byte from the specification: no chunk, no summary.
TEST(McapFile, ReadsAHandBuiltFileByScanning) {
  const Bytes bytes = {
      0x89, 'M',  'C',  'A',  'P',  '0', '\r', '\n',                       // magic
      0x01, 12,   0,    0,    0,    0,   0,    0,    0,                    // Header, 12 bytes:
      4,    0,    0,    0,    'r',  'o', 's',  '2',                        //   profile "ros2"
      0,    0,    0,    0,                                                 //   library ""
      0x03, 27,   0,    0,    0,    0,   0,    0,    0,                    // Schema, 27 bytes:
      1,    0,                                                             //   id 1
      5,    0,    0,    0,    'a',  '/', 'm',  '/',  'B',                  //   name "a/m/B"
      7,    0,    0,    0,    'r',  'o', 's',  '2',  'm', 's', 'g',        // encoding "ros2msg"
      1,    0,    0,    0,    'x',                                         //   data (u32 length) "x"
      0x04, 21,   0,    0,    0,    0,   0,    0,    0,                    // Channel, 21 bytes:
      7,    0,                                                             //   id 7
      1,    0,                                                             //   schema_id 1
      2,    0,    0,    0,    '/',  'b',                                   //   topic "/b"
      3,    0,    0,    0,    'c',  'd', 'r',                              //   message_encoding "cdr"
      0,    0,    0,    0,                                                 //   metadata: empty map
      0x05, 27,   0,    0,    0,    0,   0,    0,    0,                    // Message, 27 bytes:
      7,    0,                                                             //   channel_id 7
      9,    0,    0,    0,                                                 //   sequence 9
      0x2A, 0,    0,    0,    0,    0,   0,    0,                          //   log_time 42 ns
      0x2B, 0,    0,    0,    0,    0,   0,    0,                          //   publish_time 43 ns
      0x00, 0x01, 0x00, 0x00, 0xEE,                                        //   data: CDR little-endian header, one byte
      0x0F, 4,    0,    0,    0,    0,   0,    0,    0,   0,   0,   0, 0,  // DataEnd, data_section_crc 0
      0x02, 20,   0,    0,    0,    0,   0,    0,    0,                    // Footer, 20 bytes:
      0,    0,    0,    0,    0,    0,   0,    0,                          //   summary_start 0: no summary
      0,    0,    0,    0,    0,    0,   0,    0,                          //   summary_offset_start 0
      0,    0,    0,    0,                                                 //   summary_crc 0
      0x89, 'M',  'C',  'A',  'P',  '0', '\r', '\n',                       // magic
  };
  McapFile file(test_mcap::write_file(temp_dir() / "hand.mcap", bytes));
  EXPECT_EQ(file.profile(), "ros2");
  EXPECT_FALSE(file.indexed());
  EXPECT_EQ(file.compression(), "none");
  ASSERT_EQ(file.topics().size(), 1u);
  EXPECT_EQ(file.topics()[0].name, "/b");
  EXPECT_EQ(file.topics()[0].type, "a/m/B");
  EXPECT_EQ(file.topics()[0].definition, "x");
  EXPECT_EQ(file.topics()[0].messages, 1);
  BagMessage m;
  ASSERT_TRUE(file.next(m));
  EXPECT_EQ(m.topic, 0u);
  EXPECT_EQ(m.record_time_ns, 42);
  EXPECT_EQ(m.offset, 95);  // 8 + 21 + 36 + 30: where the Message record starts
  EXPECT_EQ(Bytes(m.payload.begin(), m.payload.end()), (Bytes{0x00, 0x01, 0x00, 0x00, 0xEE}));
  EXPECT_FALSE(file.next(m));
}

// Two topics in three chunks (none, zstd, lz4), a message outside any chunk, and a summary.
Bytes indexed_file(bool damage_first_chunk = false) {
  test_mcap::FileBuilder f;
  const Bytes s1 = test_mcap::schema(1, "dvs_msgs/msg/EventArray", "def1");
  const Bytes s2 = test_mcap::schema(2, "sensor_msgs/msg/Imu", "def2");
  const Bytes c1 = test_mcap::channel(1, 1, "/dvs/events");
  const Bytes c2 = test_mcap::channel(2, 2, "/dvs/imu");
  f.append(s1);
  f.append(s2);
  f.append(c1);
  f.append(c2);
  for (const Bytes* r : {&s1, &s2, &c1, &c2}) f.summary.insert(f.summary.end(), r->begin(), r->end());
  Bytes a = test_mcap::message(1, 0, 100, {0, 1, 0, 0, 1});
  const Bytes a2 = test_mcap::message(1, 1, 110, {0, 1, 0, 0, 2, 2});
  a.insert(a.end(), a2.begin(), a2.end());
  Bytes chunk_a = test_mcap::chunk(a, "");
  if (damage_first_chunk) chunk_a.back() ^= 0xFF;  // the CRC no longer matches
  f.append_chunk(chunk_a, {1}, "");
  f.append_chunk(test_mcap::chunk(test_mcap::message(2, 0, 120, {0, 1, 0, 0, 3}), "zstd"), {2}, "zstd");
  f.append(test_mcap::message(2, 1, 130, {0, 1, 0, 0, 4}));
  f.append_chunk(test_mcap::chunk(test_mcap::message(1, 2, 140, {0, 1, 0, 0, 5}), "lz4"), {1}, "lz4");
  f.counts = {{1, 3}, {2, 2}};
  f.messages = 5;
  return f.finish(true, 100, 140);
}

TEST(McapFile, ReadsTheSummaryAndEveryChunkCompression) {
  McapFile file(test_mcap::write_file(temp_dir() / "indexed.mcap", indexed_file()));
  EXPECT_TRUE(file.indexed());
  EXPECT_EQ(file.compression(), "lz4,none,zstd");
  ASSERT_EQ(file.topics().size(), 2u);
  EXPECT_EQ(file.topics()[0].name, "/dvs/events");
  EXPECT_EQ(file.topics()[0].type, "dvs_msgs/msg/EventArray");
  EXPECT_EQ(file.topics()[0].messages, 3);
  EXPECT_EQ(file.topics()[1].type, "sensor_msgs/msg/Imu");
  EXPECT_EQ(file.topics()[1].messages, 2);
  EXPECT_EQ(file.message_count(), 5);
  EXPECT_EQ(file.start_time_ns(), 100);
  EXPECT_EQ(file.end_time_ns(), 140);
  const std::vector<Read> all = read_all(file);
  ASSERT_EQ(all.size(), 5u);
  const std::int64_t times[] = {100, 110, 120, 130, 140};
  const std::size_t topics[] = {0, 0, 1, 1, 0};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(all[i].t, times[i]);
    EXPECT_EQ(all[i].topic, topics[i]);
    EXPECT_EQ(all[i].payload.at(4), i + 1);
  }
  EXPECT_EQ(all[1].payload, (Bytes{0, 1, 0, 0, 2, 2}));
  const std::size_t imu[] = {1};
  file.select(imu);
  const std::vector<Read> some = read_all(file);
  ASSERT_EQ(some.size(), 2u);
  EXPECT_EQ(some[0].t, 120);
  EXPECT_EQ(some[1].t, 130);
}

TEST(McapFile, SkipsTheChunksTheIndexSaysHoldNoSelectedTopic) {
  // The first chunk's CRC is wrong: reading it fails, but selecting /dvs/imu never reads it.
  McapFile file(test_mcap::write_file(temp_dir() / "damaged.mcap", indexed_file(true)));
  const std::size_t imu[] = {1};
  file.select(imu);
  EXPECT_EQ(read_all(file).size(), 2u);
  const std::size_t events[] = {0};
  file.select(events);
  BagMessage m;
  EXPECT_THROW(file.next(m), InputError);
}

// Strict, a cut inside a record is an error naming it; with salvage, the whole records before it.
TEST(McapFile, EveryTruncationIsAnErrorOrWithSalvageAWholePrefix) {
  const Bytes full = indexed_file();
  McapFile whole(test_mcap::write_file(temp_dir() / "whole.mcap", full));
  const std::vector<Read> expected = read_all(whole);
  std::size_t longest = 0;
  for (std::size_t cut = 0; cut < full.size(); ++cut) {
    const fs::path path = test_mcap::write_file(temp_dir() / "cut.mcap", Bytes(full.begin(), full.begin() + cut));
    std::string strict_error;
    try {
      McapFile strict(path);
      read_all(strict);
    } catch (const InputError& e) {
      strict_error = e.what();
    }
    try {
      McapFile file(path, {.salvage = true});
      if (strict_error.empty()) {
        EXPECT_EQ(file.salvage_summary(), "") << cut;
      } else {
        EXPECT_NE(strict_error.find("truncated file"), std::string::npos) << cut << ": " << strict_error;
        EXPECT_NE(file.salvage_summary().find("truncated file"), std::string::npos) << cut;
      }
      EXPECT_FALSE(file.indexed()) << cut;
      const std::vector<Read> got = read_all(file);
      ASSERT_LE(got.size(), expected.size()) << cut;
      for (std::size_t i = 0; i < got.size(); ++i) {
        EXPECT_EQ(got[i].t, expected[i].t) << cut;
        EXPECT_EQ(got[i].payload, expected[i].payload) << cut;
      }
      EXPECT_GE(got.size(), longest) << cut;  // a longer file never loses a message
      longest = got.size();
      std::int64_t counted = 0;
      for (const BagTopic& t : file.topics()) counted += t.messages;
      EXPECT_EQ(counted, static_cast<std::int64_t>(got.size())) << cut;
    } catch (const InputError& e) {
      EXPECT_LT(cut, 39u) << "only a file cut inside its magic and Header (8 + 9 + 22 bytes) is refused: " << e.what();
      EXPECT_FALSE(strict_error.empty()) << cut;
    }
  }
  EXPECT_EQ(longest, expected.size());
}

void expect_error(const Bytes& bytes, const std::string& needle, McapFile::Config config = {}) {
  const fs::path path = test_mcap::write_file(temp_dir() / "bad.mcap", bytes);
  try {
    McapFile file(path, config);
    BagMessage m;
    while (file.next(m)) {}
    ADD_FAILURE() << "no error, expected: " << needle;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_EQ(e.source(), path.string());
  }
}

Bytes one_message_file(const Bytes& chunk_or_message, const std::string& encoding = "cdr") {
  test_mcap::FileBuilder f;
  f.append(test_mcap::schema(1, "a/msg/B", ""));
  f.append(test_mcap::channel(1, 1, "/t", encoding));
  f.append(chunk_or_message);
  return f.finish(false);
}

TEST(McapFile, RefusesBadFields) {
  const Bytes message = test_mcap::message(1, 0, 5, {0, 1, 0, 0});
  expect_error({'n', 'o', 't', ' ', 'm', 'c', 'a', 'p', 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, "magic");
  // Only the magic, or a magic and part of the Header's prefix: cut, not another kind of file.
  expect_error({0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'}, "truncated file: it ends inside the Header");
  expect_error({0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n', 0x01, 0}, "truncated file: it ends inside the Header");
  expect_error(one_message_file(message, "json"), "topic '/t') has message encoding 'json'");
  expect_error(one_message_file(test_mcap::message(3, 0, 5, {})), "channel 3, which no Channel record declares");
  expect_error(one_message_file(test_mcap::chunk(message, "bz2")), "compressed with 'bz2'");
  Bytes crc = test_mcap::chunk(message, "zstd");
  crc[9 + 24] ^= 1;  // the uncompressed_crc field
  expect_error(one_message_file(crc), "CRC does not match");
  Bytes size = test_mcap::chunk(message, "lz4");
  size[9 + 16] += 1;  // uncompressed_size one more than the frame holds
  expect_error(one_message_file(size), "does not decompress");
  expect_error(one_message_file(test_mcap::chunk(message, "")), "over the bound", {.max_chunk_bytes = 16});
  Bytes long_string = test_mcap::channel(1, 1, "/t");
  long_string[9 + 4] = 200;  // the topic's length, past the record
  expect_error(one_message_file(long_string), "runs past its record");
  Bytes footer = one_message_file(message);
  footer[footer.size() - 8 - 20] = 0xFF;  // summary_start far past the end
  expect_error(footer, "summary start");
  // The Footer promises a summary CRC that its bytes do not have.
  Bytes summary_crc = indexed_file();
  summary_crc[summary_crc.size() - 8 - 4] = 1;
  expect_error(summary_crc, "summary's CRC");
}

TEST(McapFile, SkipsUnknownOpcodes) {
  test_mcap::FileBuilder f;
  f.append(test_mcap::channel(1, 0, "/raw"));
  f.append(test_mcap::record(0x80, Bytes{1, 2, 3}));  // a private record: skipped
  f.append(test_mcap::message(1, 0, 7, {0, 1, 0, 0}));
  McapFile file(test_mcap::write_file(temp_dir() / "unknown.mcap", f.finish(false)));
  EXPECT_EQ(file.topics().at(0).type, "");  // schema 0: none
  EXPECT_EQ(read_all(file).size(), 1u);
}

}  // namespace
}  // namespace evalt
