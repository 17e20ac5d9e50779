#pragma once
/// @file
/// ROS 1 bags (format 2.0), as `rosbag record` and the Python `rosbag` package write them.
///
/// Layout (little-endian): the line `#ROSBAG V2.0\n`; then records, each a uint32 header length,
/// a header of fields (each a uint32 length and `name=value`, the value binary), a uint32 data
/// length and the data. The field `op` names the record: 0x03 the bag header (index_pos,
/// conn_count, chunk_count, padded to 4 KiB), 0x05 a chunk (its `compression` and uncompressed
/// `size`; its data, once decompressed, holds connection records 0x07 and message data records
/// 0x02), 0x04 the index data of one connection in the chunk before it, and at `index_pos` the
/// connection records and one chunk info record 0x06 per chunk (its position and message count
/// per connection).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "evalt/io/bags/bag_container.hpp"

namespace evalt {

/// Ros1Bag's parameters.
struct Ros1BagConfig {
  /// Read what is whole of a damaged or cut bag instead of failing on it: a damaged index gives
  /// way to a scan, and the scan stops at the first record that is cut or damaged (every whole
  /// chunk before it is read). `salvage_summary()` says what was left out.
  bool salvage = false;
  /// The largest chunk accepted, compressed or not: 64 MiB. Recorders write chunks of 768 KiB
  /// (`rosbag record --chunksize` defaults to 768 KiB); one chunk at a time is held in memory.
  std::size_t max_chunk_bytes = std::size_t{64} << 20;
};

/// Reads a ROS 1 bag in constant memory: one decompressed chunk at a time.
///
/// The index (the connection and chunk info records at the bag header's index_pos) is used
/// when present: a selection reads only the chunks that hold messages of the selected
/// connections. A bag whose recording was cut off before the index was written (index_pos 0,
/// or past the end of the file) is indexed by one scan over its chunks at opening, and reports
/// `indexed() == false`. Chunks compressed with `none`, `bz2` and `lz4` (roslz4's LZ4 frames,
/// with their content checksum verified) are read; any other compression is refused by name.
///
/// Damage is an `InputError` naming the file and the byte offset of the record: a length that
/// runs past its record or the file, a missing or short field, a chunk that does not decompress
/// to its declared size, a message of an undeclared connection, an index that disagrees with
/// the chunks. Connections that share one topic and type are one `BagTopic`.
class Ros1Bag final : public BagContainer {
public:
  using Config = Ros1BagConfig;

  /// Opens the file, reads its bag header and index (or scans it). Throws `InputError`.
  explicit Ros1Bag(const std::filesystem::path& path, Config config = {});
  ~Ros1Bag() override;
  Ros1Bag(Ros1Bag&&) noexcept;
  Ros1Bag& operator=(Ros1Bag&&) noexcept;

  std::string_view format() const noexcept override { return "ROS 1 bag"; }
  BagSerialization serialization() const noexcept override { return BagSerialization::ros1; }
  std::string compression() const override;
  const std::vector<BagTopic>& topics() const noexcept override;
  bool indexed() const noexcept override;
  void select(std::span<const std::size_t> topics) override;
  bool next(BagMessage& message) override;

  /// The chunks the bag holds (from the index, or found by the scan).
  std::size_t chunk_count() const noexcept;
  /// With `salvage`: what was not read ("byte 5012: chunk runs past the end of the file ...");
  /// empty when the bag was whole.
  std::string salvage_summary() const override;

  /// True when `head` starts with the ROS 1 bag magic `#ROSBAG V2.0\n`.
  static bool recognises(std::span<const std::uint8_t> head) noexcept;

private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace evalt
