#pragma once
/// @file
/// Streaming writer for the contract's text event files: CSV (`t,x,y,p` with a header, t in
/// microseconds) or TXT (`t x y p` without a header, t in seconds with six decimals, exact).

#include <filesystem>
#include <string>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/event.hpp"

namespace evalt {

/// The two text layouts of the file contract.
enum class EventTextLayout { csv_microseconds, txt_seconds };

/// Writes events as they come, in constant memory. The file appears under its final name
/// only on `close()`; destroyed before that, it leaves nothing behind.
class CsvEventWriter final {
public:
  /// Creates the output; throws `InputError` when the path cannot be written.
  explicit CsvEventWriter(const std::filesystem::path& path,
                          EventTextLayout layout = EventTextLayout::csv_microseconds);

  /// Appends events (any batch size).
  void write(EventView events);
  /// Flushes and moves the file into place.
  void close();

private:
  void flush();

  AtomicOutputFile file_;
  EventTextLayout layout_;
  std::string buffer_;
};

}  // namespace evalt
