#pragma once
/// @file
/// The library's error policy, stated once:
/// - bad configuration or API misuse throws `ConfigError`, carrying the bad value;
/// - bad input data (a file, or events handed in by a caller) throws `InputError`, carrying the
///   source name and the line or byte offset;
/// - a legitimate algorithmic failure (too few corners, a lost track) is a return value, never
///   an exception.
/// The CLI maps `InputError` and `ConfigError` to exit code 2 and prints `what()` as one line.

#include <cstdint>
#include <stdexcept>
#include <string>

namespace evalt {

/// Base of every exception the library throws on purpose.
class Error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// A configuration value out of its documented range, or an API called out of order.
class ConfigError : public Error {
public:
  using Error::Error;
};

/// Malformed, truncated or inconsistent input. `what()` reads `"<source>:<line>: <message>"`,
/// `"<source>:<line>:<column>: <message>"` or `"<source>: byte <offset>: <message>"`.
class InputError : public Error {
public:
  /// Where in the source the problem is.
  enum class Unit { none, line, byte };

  InputError(std::string source, std::string message);
  InputError(std::string source, Unit unit, std::int64_t position, std::string message);
  /// At a 1-based line and column of a text file.
  InputError(std::string source, std::int64_t line, std::int64_t column, std::string message);

  const std::string& source() const noexcept { return source_; }
  Unit unit() const noexcept { return unit_; }
  /// 1-based line number, or 0-based byte offset, depending on `unit()`; -1 when none.
  std::int64_t position() const noexcept { return position_; }
  /// 1-based column within `position()`'s line; -1 when none.
  std::int64_t column() const noexcept { return column_; }
  const std::string& message() const noexcept { return message_; }

private:
  std::string source_;
  Unit unit_ = Unit::none;
  std::int64_t position_ = -1;
  std::int64_t column_ = -1;
  std::string message_;
};

/// A number as messages show it: six significant digits (`%g`), so that 1e300 reads `1e+300`
/// and not as the 301 digits `std::to_string` writes; NaN and infinities by name.
std::string number_text(double value);

}  // namespace evalt
