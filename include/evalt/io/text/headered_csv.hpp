#pragma once
/// @file
/// The reader under every CSV file whose header names its columns (IMU, telemetry, ground
/// truth, traces): columns are found by name, so their order is free and unknown columns are
/// ignored; blank lines and `#` comments are skipped, and a UTF-8 byte-order mark is allowed.
/// Reads one row at a time in constant memory. Every problem throws `InputError` naming the
/// file, the line and what was expected.

#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace evalt {
namespace io_detail {
class LineSource;
}

class HeaderedCsvReader final {
public:
  static constexpr std::size_t absent = std::numeric_limits<std::size_t>::max();

  /// Opens `path` and reads its header. Every name in `required` must be a column (else an
  /// error at the header line listing them); those in `optional` may be missing.
  HeaderedCsvReader(const std::filesystem::path& path, std::span<const std::string_view> required,
                    std::span<const std::string_view> optional = {});
  ~HeaderedCsvReader();
  HeaderedCsvReader(HeaderedCsvReader&&) noexcept;
  HeaderedCsvReader& operator=(HeaderedCsvReader&&) noexcept;

  /// Moves to the next data row; false at the end of the file. A row with fewer fields than
  /// the header is an error.
  bool next();

  /// Required column `i` of the row as integer microseconds; must not be earlier than the
  /// previous row's value read by this call.
  std::int64_t time_us(std::size_t i);
  /// Required column `i` as a finite number; an empty field is an error.
  double number(std::size_t i);
  /// Required column `i` as a finite number, or nothing when the field is empty.
  std::optional<double> number_or_empty(std::size_t i);
  /// Optional column `i` as a finite number, or nothing when the column is absent or the
  /// field empty.
  std::optional<double> optional_number(std::size_t i);
  /// Optional column `i` as text; empty when the column is absent.
  std::string_view optional_text(std::size_t i) const;

  /// Throws `InputError` at the current line.
  [[noreturn]] void fail(const std::string& message) const;
  /// The file's name as messages give it.
  const std::string& name() const noexcept;

private:
  std::optional<double> parse_number(std::string_view field, std::string_view column) const;

  std::unique_ptr<io_detail::LineSource> lines_;
  std::vector<std::string> required_names_, optional_names_;
  std::vector<std::size_t> required_, optional_;
  std::vector<std::string_view> fields_;
  std::size_t header_width_ = 0;
  std::int64_t last_t_ = std::numeric_limits<std::int64_t>::min();
};

}  // namespace evalt
