#pragma once
// The ASCII header that Prophesee's RAW and DAT files share: lines of "% keyword value", ended
// by "% end" or by the first line that does not start with "% ".

#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/types.hpp>

namespace evalt::prophesee {

/// The longest header read: Metavision writes well under 1 KiB.
constexpr std::size_t max_header_bytes = 64 * 1024;

struct PercentHeader {
  struct Field {
    std::string key, value;   ///< "geometry", "640x480"; "Data", "file containing CD events"
    std::int64_t offset = 0;  ///< of the line in the file
  };
  std::vector<Field> fields;
  std::int64_t size = 0;  ///< bytes of header: the offset of the first data byte

  /// The first field of `key` (compared without case), or nullptr.
  const Field* find(std::string_view key) const noexcept;
};

/// Parses the header at the start of `bytes`. `whole_file`: `bytes` is all the file, so that a
/// header line cut by its end is a truncated header. Returns an empty string, or the reason it
/// is not a header, with `error_offset`.
std::string parse_percent_header(std::span<const std::uint8_t> bytes, bool whole_file, PercentHeader& header,
                                 std::int64_t& error_offset);

/// Reads and parses the header of `file` (`file_size` bytes); throws `InputError` naming `name`.
PercentHeader read_percent_header(std::FILE* file, std::int64_t file_size, const std::string& name);

/// Parses a decimal pixel count 1 .. 65535; -1 when `text` is not one.
int parse_pixels(std::string_view text) noexcept;

/// Reads up to `size` bytes at `offset` of `file` into `buffer`; throws `InputError` on a read
/// error.
void read_at(std::FILE* file, std::int64_t offset, std::uint8_t* buffer, std::size_t size, const std::string& name);

/// The checks both readers make of their configs; throws `ConfigError` naming `reader`.
void check_reader_config(const char* reader, std::size_t batch_size, std::int64_t reorder_tolerance_us,
                         cv::Size resolution);

}  // namespace evalt::prophesee
