// rosbag2 SQLite bags written by tests/io/bags/write_db3_bag.py with Python's own sqlite3:
// every topic, count, payload byte and timestamp must read back. Skipped, visibly, without
// python3.
#include "evalt/io/bags/ros2_sqlite.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "evalt/core/error.hpp"
#include "evalt/io/bags/bag_reader.hpp"

namespace evalt {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

constexpr int messages = 60;
const char* const topic_names[] = {"/dvs/events", "/dvs/imu", "/range"};
const char* const topic_types[] = {"dvs_msgs/msg/EventArray", "sensor_msgs/msg/Imu", "sensor_msgs/msg/Range"};

// The formula of write_db3_bag.py.
Bytes expected_payload(int i, int t) {
  Bytes data = {0, 1, 0, 0};
  for (int j = 0; j < (i * 17) % 90 + 1; ++j) data.push_back(static_cast<std::uint8_t>((i * 29 + j * 3 + t) & 0xFF));
  return data;
}
std::int64_t expected_timestamp(int i) { return 1700000000000000000 + std::int64_t{i ^ 1} * 1000000; }

class Ros2Sqlite : public testing::Test {
protected:
  static void SetUpTestSuite() {
    if (std::string(EVALT_PYTHON).empty()) return;
    dir_ = fs::temp_directory_path() / ("evalt-db3-" + std::to_string(::getpid()));
    const std::string command =
        std::string("\"") + EVALT_PYTHON + "\" \"" + EVALT_DB3_WRITER + "\" \"" + dir_.string() + "\"";
    if (std::system(command.c_str()) != 0) failed_ = "the Python writer failed: " + command;
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }
  void SetUp() override {
    if (std::string(EVALT_PYTHON).empty()) GTEST_SKIP() << "SKIPPED: no python3 to write the .db3 bags";
    ASSERT_TRUE(failed_.empty()) << failed_;
  }

  /// Every message, in timestamp order (`by_id`: in row order), of the topics `wanted`.
  static void expect_messages(Ros2SqliteBag& bag, const std::vector<int>& wanted, bool by_id = false) {
    std::vector<int> order(messages);
    for (int i = 0; i < messages; ++i) order[static_cast<std::size_t>(i)] = i;
    if (!by_id) {
      std::stable_sort(order.begin(), order.end(),
                       [](int a, int b) { return expected_timestamp(a) < expected_timestamp(b); });
    }
    BagMessage m;
    for (const int i : order) {
      if (std::find(wanted.begin(), wanted.end(), i % 3) == wanted.end()) continue;
      ASSERT_TRUE(bag.next(m)) << i;
      EXPECT_EQ(m.topic, static_cast<std::size_t>(i % 3)) << i;
      EXPECT_EQ(m.record_time_ns, expected_timestamp(i)) << i;
      EXPECT_EQ(Bytes(m.payload.begin(), m.payload.end()), expected_payload(i, i % 3)) << i;
      EXPECT_EQ(m.offset, -1);
    }
    EXPECT_FALSE(bag.next(m));
  }

  static void expect_topics(const Ros2SqliteBag& bag) {
    ASSERT_EQ(bag.topics().size(), 3u);
    for (std::size_t t = 0; t < 3; ++t) {
      EXPECT_EQ(bag.topics()[t].name, topic_names[t]);
      EXPECT_EQ(bag.topics()[t].type, topic_types[t]);
      EXPECT_EQ(bag.topics()[t].messages, 20);
    }
    EXPECT_EQ(bag.message_count(), messages);
    EXPECT_EQ(bag.start_time_ns(), 1700000000000000000);
    EXPECT_EQ(bag.end_time_ns(), 1700000000000000000 + std::int64_t{59} * 1000000);
  }

  static void expect_error(const fs::path& path, const std::string& needle) {
    try {
      Ros2SqliteBag bag(path);
      BagMessage m;
      while (bag.next(m)) {}
      ADD_FAILURE() << "no error, expected: " << needle;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  }

  static inline fs::path dir_;
  static inline std::string failed_;
};

TEST_F(Ros2Sqlite, ReadsASplitBagFolder) {
  Ros2SqliteBag bag(dir_ / "bag");
  EXPECT_EQ(bag.format(), "ROS 2 SQLite");
  EXPECT_EQ(bag.serialization(), BagSerialization::cdr);
  ASSERT_EQ(bag.files().size(), 2u);
  EXPECT_EQ(bag.files()[1], dir_ / "bag" / "bag_1.db3");
  expect_topics(bag);
  expect_messages(bag, {0, 1, 2});
  const std::size_t some[] = {0, 2};
  bag.select(some);
  expect_messages(bag, {0, 2});
}

// A message of a SQLite bag has no byte offset: its errors name its file and row instead. The
// test bag's payloads are bytes of a formula, no EventArray.
TEST_F(Ros2Sqlite, AMessagesErrorNamesItsFileAndRow) {
  try {
    BagReader reader(dir_ / "bag");
    read_all(reader);
    ADD_FAILURE() << "the formula's bytes read as events";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((dir_ / "bag" / "bag_").string()), std::string::npos) << what;
    EXPECT_NE(what.find(".db3 row "), std::string::npos) << what;
    EXPECT_EQ(what.find("byte -1"), std::string::npos) << what;
  }
}

TEST_F(Ros2Sqlite, ReadsOneDb3WithoutTheTimestampIndex) {
  Ros2SqliteBag bag(dir_ / "single.db3");
  expect_topics(bag);
  expect_messages(bag, {0, 1, 2});
  Ros2SqliteBag by_id(dir_ / "single.db3", {.order_by_timestamp = false});
  expect_messages(by_id, {0, 1, 2}, true);
}

TEST_F(Ros2Sqlite, WritesNothingBesideTheBag) {
  const auto before = std::distance(fs::directory_iterator(dir_ / "bag"), fs::directory_iterator());
  {
    Ros2SqliteBag bag(dir_ / "bag");
    BagMessage m;
    ASSERT_TRUE(bag.next(m));
    EXPECT_EQ(std::distance(fs::directory_iterator(dir_ / "bag"), fs::directory_iterator()), before);
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_ / "bag"), fs::directory_iterator()), before);
}

TEST_F(Ros2Sqlite, RefusesWhatItCannotRead) {
  expect_error(dir_ / "json.db3", "topic '/dvs/events' has serialization format 'json'");
  expect_error(dir_ / "bad_topic.db3", "messages row id 3: topic_id 99");
  expect_error(dir_ / "bad_topic.db3", (dir_ / "bad_topic.db3").string());
  expect_error(dir_ / "not_sqlite.db3", "not_sqlite.db3");
  expect_error(dir_ / "mcap_bag", "storage 'mcap'");
  expect_error(dir_ / "missing.db3", "no such file");
  expect_error(dir_, "without metadata.yaml");
  // metadata.yaml may name files of the bag's folder only.
  for (const std::string& name : {(dir_ / "single.db3").string(), std::string("../single.db3"),
                                 std::string("x/../../single.db3")}) {
    const fs::path bag = dir_ / "escaping";
    fs::create_directories(bag);
    std::ofstream(bag / "metadata.yaml") << "rosbag2_bagfile_information:\n  storage_identifier: sqlite3\n"
                                            "  relative_file_paths:\n    - " << name << "\n";
    expect_error(bag, "is not a file in the bag's folder");
    expect_error(bag, "metadata.yaml:4:");
  }
}

}  // namespace
}  // namespace evalt
