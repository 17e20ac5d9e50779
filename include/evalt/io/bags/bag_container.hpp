#pragma once
/// @file
/// A robotics recording's container: the serialized messages of named, typed topics. ROS 1
/// bags, ROS 2 MCAP files and ROS 2 SQLite (`.db3`) bags are each one; the message decoders
/// (`ros_messages.hpp`) and `BagReader` are written once against this interface.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace evalt {

/// How a container's payloads are serialized: ROS 1's packed little-endian layout, or the
/// OMG CDR that ROS 2 uses (a 4-byte encapsulation header, then aligned fields).
enum class BagSerialization { ros1, cdr };

/// One topic (a ROS 1 connection, an MCAP channel, a db3 topic row).
struct BagTopic {
  std::string name;        ///< "/dvs/events"
  std::string type;        ///< as the file names it: "dvs_msgs/EventArray" or "dvs_msgs/msg/EventArray"
  std::string definition;  ///< the message definition text, when the file stores one
  std::string md5sum;      ///< ROS 1 only: the definition's md5sum
  std::int64_t messages = -1;  ///< from the index or summary; -1 when the file does not say
};

/// One serialized message, as the container stores it.
struct BagMessage {
  std::size_t topic = 0;            ///< index into `BagContainer::topics()`
  std::int64_t record_time_ns = 0;  ///< when the recorder received it (ROS time, nanoseconds)
  /// Valid until the next `next()` or `select()`.
  std::span<const std::uint8_t> payload;
  std::int64_t offset = -1;  ///< byte offset in the file of the record (or its chunk), for errors
  /// Where the message is when it has no byte offset (a SQLite bag's file and row: "bag_0.db3
  /// row 17"), for errors; valid as `payload` is.
  std::string_view location;
};

/// The messages of a recording, topic by topic, read in the order the file stores them (which
/// recorders write in record time), streaming: memory does not grow with the file.
class BagContainer {
public:
  virtual ~BagContainer() = default;
  /// "ROS 1 bag", "MCAP" or "ROS 2 SQLite", as `evalt info` prints it.
  virtual std::string_view format() const noexcept = 0;
  virtual BagSerialization serialization() const noexcept = 0;
  /// The compression of its chunks ("none", "bz2", "lz4", "zstd", or a list "lz4,zstd").
  virtual std::string compression() const = 0;
  /// Every topic the file declares.
  virtual const std::vector<BagTopic>& topics() const noexcept = 0;
  /// True when the topics' message counts came from an index or summary the file holds, false
  /// when they had to be found by a scan (a recording cut off before its index was written).
  virtual bool indexed() const noexcept = 0;
  /// Restarts at the first message, reading only the given topics (indices into `topics()`).
  virtual void select(std::span<const std::size_t> topics) = 0;
  /// The next message of the selected topics; false at the end. Throws `InputError` naming the
  /// file and the byte offset of what is malformed.
  virtual bool next(BagMessage& message) = 0;
  /// Read with salvage: what was not whole and was left out ("byte 5012: ..."); empty when
  /// the file was whole.
  virtual std::string salvage_summary() const { return {}; }
};

}  // namespace evalt
