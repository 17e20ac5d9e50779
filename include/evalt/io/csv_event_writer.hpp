#pragma once
/// @file
/// Streaming writer for the contract's events CSV (`t,x,y,p`, t in microseconds, p 0/1).

#include <filesystem>
#include <string>

#include "evalt/core/atomic_file.hpp"
#include "evalt/core/event.hpp"

namespace evalt {

/// Writes events as they come, in constant memory. The file appears under its final name
/// only on `close()`; destroyed before that, it leaves nothing behind.
class CsvEventWriter final {
public:
  /// Creates the output; throws `InputError` when the path cannot be written.
  explicit CsvEventWriter(const std::filesystem::path& path);

  /// Appends events (any batch size).
  void write(EventView events);
  /// Flushes and moves the file into place.
  void close();

private:
  void flush();

  AtomicOutputFile file_;
  std::string buffer_;
};

}  // namespace evalt
