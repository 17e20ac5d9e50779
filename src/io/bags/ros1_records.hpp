#pragma once
// The records of a ROS 1 bag: a header of `name=value` fields, then data. One parser serves
// the records of the file and those inside a decompressed chunk.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace evalt::ros1 {

/// The `op` values of format 2.0.
enum class Op : std::uint8_t {
  message_data = 0x02,
  bag_header = 0x03,
  index_data = 0x04,
  chunk = 0x05,
  chunk_info = 0x06,
  connection = 0x07,
};

/// Little-endian loads from bytes the caller has checked.
inline std::uint32_t load_u32(const std::uint8_t* p) noexcept {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 | std::uint32_t{p[3]} << 24;
}
inline std::uint64_t load_u64(const std::uint8_t* p) noexcept {
  return std::uint64_t{load_u32(p)} | std::uint64_t{load_u32(p + 4)} << 32;
}
/// A ROS time (uint32 seconds, uint32 nanoseconds) in nanoseconds.
inline std::int64_t load_time_ns(const std::uint8_t* p) noexcept {
  return std::int64_t{load_u32(p)} * 1'000'000'000 + std::int64_t{load_u32(p + 4)};
}

/// The fields of one record header (or of a connection record's data, which has the same
/// layout). Views into the parsed bytes: valid while they are.
class RecordFields {
public:
  /// Parses `bytes`; throws `InputError(source, byte, offset)` for a field whose length runs
  /// past the header or that has no `=`. `offset` is the record's, for the message.
  void parse(std::span<const std::uint8_t> bytes, const std::string& source, std::int64_t offset);

  /// The value of `name`; nullptr-data span when absent.
  std::span<const std::uint8_t> find(std::string_view name) const noexcept;
  /// The value of `name`, which must be there and exactly `size` bytes, else `InputError`.
  std::span<const std::uint8_t> fixed(std::string_view name, std::size_t size) const;
  std::uint8_t op() const { return fixed("op", 1)[0]; }
  std::uint32_t u32(std::string_view name) const { return load_u32(fixed(name, 4).data()); }
  std::uint64_t u64(std::string_view name) const { return load_u64(fixed(name, 8).data()); }
  std::int64_t time_ns(std::string_view name) const { return load_time_ns(fixed(name, 8).data()); }
  /// A text field; `InputError` when absent.
  std::string_view text(std::string_view name) const;

private:
  struct Field {
    std::string_view name;
    std::span<const std::uint8_t> value;
  };
  std::vector<Field> fields_;
  const std::string* source_ = nullptr;
  std::int64_t offset_ = 0;
};

/// One record inside a span of bytes.
struct RecordSpan {
  std::span<const std::uint8_t> header, data;
  std::size_t size = 0;  ///< of the whole record: both lengths, header and data
};

/// The record at `bytes[pos]`. Returns false when `bytes` ends before the record does (`cut`
/// then says how), true otherwise.
bool split_record(std::span<const std::uint8_t> bytes, std::size_t pos, RecordSpan& record, std::string& cut);

}  // namespace evalt::ros1
