#pragma once
// MCAP's primitive fields, read from a record's content held in memory: little-endian
// integers, strings and byte arrays with a u32 (or u64) length prefix, and maps and arrays
// with a u32 byte length. Every length is checked against what remains of the record.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "evalt/core/error.hpp"

namespace evalt::mcap_detail {

/// The record opcodes of the specification.
enum Opcode : std::uint8_t {
  header = 0x01,
  footer = 0x02,
  schema = 0x03,
  channel = 0x04,
  message = 0x05,
  chunk = 0x06,
  message_index = 0x07,
  chunk_index = 0x08,
  attachment = 0x09,
  attachment_index = 0x0A,
  statistics = 0x0B,
  metadata = 0x0C,
  metadata_index = 0x0D,
  summary_offset = 0x0E,
  data_end = 0x0F,
};

inline constexpr std::uint8_t magic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
/// opcode (1) + content length (8)
inline constexpr std::int64_t record_prefix = 9;
/// The Footer's content: summary_start u64, summary_offset_start u64, summary_crc u32.
inline constexpr std::int64_t footer_content = 20;

inline std::uint16_t load_u16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
inline std::uint32_t load_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
inline std::uint64_t load_u64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

/// The CRC-32 of zlib and PNG (reflected polynomial 0xEDB88320), which MCAP uses for chunks,
/// the data section and the summary; `crc` carries a running value across calls (start at 0).
std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc = 0) noexcept;

/// Decompresses one chunk's records: `compression` "zstd" (a zstd frame) or "lz4" (an LZ4
/// frame) into exactly `out.size()` bytes; returns an empty string on success, else the reason.
std::string decompress_chunk(std::string_view compression, std::span<const std::uint8_t> in,
                             std::span<std::uint8_t> out);

/// Reads fields from a record's content; `base` is the content's offset in the file, so that
/// errors name the byte of the field at fault.
class FieldReader {
public:
  FieldReader(std::span<const std::uint8_t> content, std::int64_t base, const std::string& source)
      : data_(content), base_(base), source_(source) {}
  /// A record inside a chunk: its bytes have no file offset, so errors name the chunk's
  /// record offset `chunk` and say where in the uncompressed chunk (`base`) the field is.
  FieldReader(std::span<const std::uint8_t> content, std::int64_t base, const std::string& source, std::int64_t chunk)
      : data_(content), base_(base), source_(source), chunk_(chunk) {}

  std::uint8_t u8() { return *take(1); }
  std::uint16_t u16() { return load_u16(take(2)); }
  std::uint32_t u32() { return load_u32(take(4)); }
  std::uint64_t u64() { return load_u64(take(8)); }
  /// A time or offset field: a u64 that must fit int64.
  std::int64_t i64(const char* what) {
    const std::int64_t at = offset();
    const std::uint64_t v = u64();
    if (v > static_cast<std::uint64_t>(INT64_MAX)) fail(at, std::string(what) + " is past 2^63");
    return static_cast<std::int64_t>(v);
  }
  std::string_view string() {
    const std::span<const std::uint8_t> bytes = bytes32();
    return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
  }
  std::span<const std::uint8_t> bytes32() { return sized(u32()); }
  std::span<const std::uint8_t> bytes64() { return sized(u64()); }
  /// A map or array: its u32 byte length, then the entries, returned as a reader of their own.
  FieldReader group() {
    const std::int64_t at = offset() + 4;
    const std::span<const std::uint8_t> inside = bytes32();
    return FieldReader(inside, at, source_, chunk_);
  }
  std::span<const std::uint8_t> rest() { return take_span(data_.size() - position_); }

  bool done() const noexcept { return position_ == data_.size(); }
  std::int64_t offset() const noexcept { return base_ + static_cast<std::int64_t>(position_); }
  std::size_t remaining() const noexcept { return data_.size() - position_; }
  [[noreturn]] void fail(std::int64_t at, const std::string& message) const {
    if (chunk_ >= 0) {
      throw InputError(source_, InputError::Unit::byte, chunk_,
                       "chunk, at uncompressed byte " + std::to_string(at) + ": " + message);
    }
    throw InputError(source_, InputError::Unit::byte, at, message);
  }

private:
  std::span<const std::uint8_t> sized(std::uint64_t length) {
    if (length > remaining()) {
      fail(offset(), "a field of " + std::to_string(length) + " bytes runs past its record (" +
                         std::to_string(remaining()) + " bytes left)");
    }
    return take_span(static_cast<std::size_t>(length));
  }
  const std::uint8_t* take(std::size_t n) { return take_span(n).data(); }
  std::span<const std::uint8_t> take_span(std::size_t n) {
    if (n > remaining()) fail(offset(), "record ends inside a field");
    const std::span<const std::uint8_t> s = data_.subspan(position_, n);
    position_ += n;
    return s;
  }

  std::span<const std::uint8_t> data_;
  std::size_t position_ = 0;
  std::int64_t base_ = 0;
  const std::string& source_;
  std::int64_t chunk_ = -1;
};

}  // namespace evalt::mcap_detail
