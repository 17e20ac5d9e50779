#pragma once
/// @file
/// MCAP files (ROS 2's default bag storage since Iron), read from the published MCAP format
/// specification, major version 0.
///
/// Layout (little-endian): the magic `\x89MCAP0\r\n`; records, each an opcode (u8), a content
/// length (u64) and the content: a Header, the data section (Schemas, Channels, Messages,
/// Chunks that hold compressed Schemas, Channels and Messages, their MessageIndexes,
/// Attachments, Metadata, a DataEnd), an optional summary section (copies of the Schemas and
/// Channels, Statistics, ChunkIndexes, ...), an optional summary-offset section, the Footer
/// (where the summary starts), and the magic again.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "evalt/io/bags/bag_container.hpp"

namespace evalt {
namespace mcap_detail {
class FieldReader;
}

/// McapFile's parameters.
struct McapFileConfig {
  /// The largest chunk accepted, uncompressed (and compressed). A chunk is held whole while its
  /// messages are read; recorders write about 1 MiB (ROS 2's rosbag2 default: 768 KiB), so
  /// 256 MiB leaves room for one large message per chunk while a damaged size cannot exhaust
  /// memory.
  std::int64_t max_chunk_bytes = std::int64_t{256} << 20;
  /// The largest record outside a chunk (a Message, the summary section) accepted whole.
  std::int64_t max_record_bytes = std::int64_t{256} << 20;
  /// Read the whole records of a file cut inside a record (a recorder that was killed) instead
  /// of failing; `salvage_summary()` says where it was cut. A file that ends between records,
  /// without its summary, reads either way.
  bool salvage = false;
};

/// Reads an MCAP file's ROS 2 (CDR) messages in file order, one chunk in memory at a time.
///
/// With a summary section (the Footer names its start) the topics, their message counts
/// (Statistics) and the chunks' channels (ChunkIndex, so that chunks holding no selected
/// channel are skipped unread) come from it. Without one (a recording cut off before its end,
/// or written without a summary) the constructor scans every record and chunk, and `indexed()`
/// is false. A record or chunk cut by the end of the file is an `InputError`, or with
/// `Config::salvage` the end of the recording.
///
/// An `InputError` names the byte offset for: a bad magic or first record, a Footer whose
/// summary lies outside the file, a summary CRC or a chunk's uncompressed CRC that does not
/// match (each checked when non-zero), a chunk that does not decompress to its declared size,
/// a record running past its section or chunk, a string or map running past its record, a
/// Message on an undeclared channel, a channel whose message encoding is not "cdr" (named), or
/// a chunk compression other than "", "zstd" and "lz4".
class McapFile final : public BagContainer {
public:
  using Config = McapFileConfig;

  /// Opens the file and reads its summary (or scans it). Throws `InputError`.
  explicit McapFile(const std::filesystem::path& path, Config config = {});
  ~McapFile() override;
  McapFile(const McapFile&) = delete;
  McapFile& operator=(const McapFile&) = delete;

  std::string_view format() const noexcept override { return "MCAP"; }
  BagSerialization serialization() const noexcept override { return BagSerialization::cdr; }
  std::string compression() const override;
  const std::vector<BagTopic>& topics() const noexcept override { return topics_; }
  bool indexed() const noexcept override { return indexed_; }
  void select(std::span<const std::size_t> topics) override;
  bool next(BagMessage& message) override;
  std::string salvage_summary() const override { return salvaged_; }

  /// The Header's profile: "ros2" for rosbag2's files.
  const std::string& profile() const noexcept { return profile_; }
  /// Messages in the file (Statistics, or counted by the scan).
  std::int64_t message_count() const noexcept { return message_count_; }
  /// The earliest and latest message log times (ns); both 0 without messages.
  std::int64_t start_time_ns() const noexcept { return start_ns_; }
  std::int64_t end_time_ns() const noexcept { return end_ns_; }
  /// Where the data section's records end: the summary's start, or the end of the last whole
  /// record a scan found.
  std::int64_t data_end() const noexcept { return data_end_; }

private:
  /// A ChunkIndex: where a chunk's record starts and the channels its messages are on.
  struct ChunkChannels {
    std::int64_t offset = 0;
    std::vector<std::uint16_t> channels;
    bool channels_known = false;  ///< false when the writer wrote no MessageIndex for it
  };
  void read_footer_and_summary();
  void parse_summary(std::span<const std::uint8_t> summary, std::int64_t base);
  void scan();
  void order_topics_by_channel();
  void add_schema(mcap_detail::FieldReader& fields);
  void add_channel(mcap_detail::FieldReader& fields);
  void count_message(mcap_detail::FieldReader& fields, std::int64_t offset);
  /// Reads the Chunk record at `record` (content `length` bytes) and inflates its records into
  /// chunk_.
  void load_chunk(std::int64_t record, std::uint64_t length);
  bool read_at(std::int64_t offset, void* out, std::size_t size);
  [[noreturn]] void fail(std::int64_t offset, const std::string& message) const;
  /// The topic index of a channel id; throws at `offset` when no Channel record declared it.
  std::size_t topic_of(std::uint16_t channel, std::int64_t offset) const;
  /// False when the ChunkIndex says the chunk at `record` holds no selected channel.
  bool chunk_wanted(std::int64_t record) const;

  std::string name_;
  Config config_;
  std::FILE* file_ = nullptr;
  std::int64_t size_ = 0;
  std::int64_t file_at_ = -1;  // where the stream stands, to spare a seek per record
  bool cut_ = false;           // no Footer and trailing magic: the recording was cut off
  std::string salvaged_;       // with salvage: where a cut record ended the recording
  std::string profile_;
  std::vector<BagTopic> topics_;
  std::vector<std::int32_t> topic_by_channel_;  // channel id -> topic index, -1 when undeclared
  std::vector<std::string> schema_names_;       // schema id -> name
  std::vector<std::string> schema_texts_;       // schema id -> definition text
  std::vector<ChunkChannels> chunk_index_;
  std::vector<std::string> compressions_;
  bool indexed_ = false;
  std::int64_t message_count_ = 0;
  std::int64_t start_ns_ = 0, end_ns_ = 0;
  std::int64_t data_start_ = 0, data_end_ = 0;

  // Reading state: the position in the data section, and the chunk being read.
  std::vector<bool> selected_;  // by topic index
  std::int64_t position_ = 0;
  std::vector<std::uint8_t> record_;      // a record outside chunks, reused
  std::vector<std::uint8_t> compressed_;  // a chunk's compressed records, reused
  std::vector<std::uint8_t> chunk_;       // the inflated chunk being read, reused
  std::size_t chunk_position_ = 0, chunk_size_ = 0;
  std::int64_t chunk_offset_ = -1;  // the record offset of the chunk in chunk_; -1: none
};

}  // namespace evalt
