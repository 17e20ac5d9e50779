#pragma once
/// @file
/// ROS 2 bags in rosbag2's SQLite 3 storage (the default before Iron): a folder holding a
/// `metadata.yaml` (`rosbag2_bagfile_information`: the storage, the `.db3` files in recording
/// order, each topic with its message count) and the `.db3` files; or one `.db3` on its own.
/// Each `.db3` holds the tables `topics(id, name, type, serialization_format,
/// offered_qos_profiles)` and `messages(id, topic_id, timestamp, data)`.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "evalt/io/bags/bag_container.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace evalt {

/// Ros2SqliteBag's parameters.
struct Ros2SqliteBagConfig {
  /// Messages by `timestamp` (then `id`) within each file, as rosbag2 plays them back; false:
  /// by `id`, the order they were written in. rosbag2 indexes `timestamp`, so both stream; a
  /// file without that index is sorted by SQLite, in its temporary files.
  bool order_by_timestamp = true;
};

/// Reads a rosbag2 SQLite bag's messages, one row at a time, through SQLite opened read-only
/// and immutable: nothing is written beside the bag (no lock, journal or `-shm` file). A
/// `.db3-wal` file left by a recorder that did not close is therefore not read.
///
/// `InputError` names the file (the `.db3` or `metadata.yaml`, with its line and column) for:
/// a storage other than `sqlite3`, compressed bags (`compression_format`), a missing `.db3`, a
/// file that is not SQLite or lacks the tables, a topic whose `serialization_format` is not
/// `cdr` (named), and a message row (named by its id) whose topic is not in `topics` or whose
/// timestamp is not an integer or data not a blob. Messages carry `offset == -1`: rows have no
/// byte offset.
class Ros2SqliteBag final : public BagContainer {
public:
  using Config = Ros2SqliteBagConfig;

  /// Opens a bag folder (with `metadata.yaml`) or a single `.db3`. Throws `InputError`.
  explicit Ros2SqliteBag(const std::filesystem::path& path, Config config = {});
  ~Ros2SqliteBag() override;
  Ros2SqliteBag(const Ros2SqliteBag&) = delete;
  Ros2SqliteBag& operator=(const Ros2SqliteBag&) = delete;

  std::string_view format() const noexcept override { return "ROS 2 SQLite"; }
  BagSerialization serialization() const noexcept override { return BagSerialization::cdr; }
  std::string compression() const override { return "none"; }
  const std::vector<BagTopic>& topics() const noexcept override { return topics_; }
  /// Always true: the counts come from `metadata.yaml` or from the database itself.
  bool indexed() const noexcept override { return true; }
  void select(std::span<const std::size_t> topics) override;
  bool next(BagMessage& message) override;

  /// The `.db3` files, in the order they are read.
  const std::vector<std::filesystem::path>& files() const noexcept { return files_; }
  /// Messages in the bag, and their earliest and latest timestamps (ns; 0 when empty), from
  /// the databases.
  std::int64_t message_count() const noexcept { return message_count_; }
  std::int64_t start_time_ns() const noexcept { return start_ns_; }
  std::int64_t end_time_ns() const noexcept { return end_ns_; }

private:
  void read_metadata(const std::filesystem::path& folder);
  /// Opens `files_[index]` and maps its topic ids to `topics_`; `count` also counts its messages.
  void open_file(std::size_t index, bool count);
  void close_file();
  std::size_t add_topic(const std::string& name, const std::string& type, const std::string& serialization,
                        const std::string& source);
  [[noreturn]] void fail_sqlite(const std::string& what) const;

  Config config_;
  std::vector<std::filesystem::path> files_;
  std::vector<BagTopic> topics_;
  std::int64_t message_count_ = 0, start_ns_ = 0, end_ns_ = 0;
  bool counts_from_metadata_ = false;

  // Reading state: the open file, its topic ids, the statement stepping through its messages.
  sqlite3* db_ = nullptr;
  sqlite3_stmt* statement_ = nullptr;
  std::string db_name_;
  std::string location_;  // the current message's file and row, for BagMessage::location
  std::size_t file_ = 0;
  std::vector<std::pair<std::int64_t, std::size_t>> topic_by_id_;  // sorted by id
  std::vector<bool> selected_;
};

}  // namespace evalt
