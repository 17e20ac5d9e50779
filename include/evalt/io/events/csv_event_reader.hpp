#pragma once
/// @file
/// Streaming reader for text event files (the contract's two layouts).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include <opencv2/core/types.hpp>

#include "evalt/core/event.hpp"
#include "evalt/core/event_source.hpp"

namespace evalt {

/// CsvEventReader's parameters.
struct CsvEventReaderConfig {
  /// Declared sensor size (width, height), pixels. An event with x >= width or y >= height
  /// is an error. {0, 0} checks only that x, y fit 16 bits.
  cv::Size resolution{0, 0};
  /// Readout jitter tolerated, microseconds, >= 0. An event up to this much older than the
  /// newest event so far is clamped to the newest timestamp (so the stream stays
  /// non-decreasing); older than that is an error.
  std::int64_t reorder_tolerance_us = 1000;
  /// Events per batch handed out by `read`, >= 1.
  std::size_t batch_size = 1 << 16;
  /// Threads that parse a file, the calling one included, 1..64. 1 parses on the calling
  /// thread as it reads, and so does text in memory. N takes N - 1 of the process's decoding
  /// threads at the first read (see `Aedat4ReaderConfig::io_threads`), which parse pieces of
  /// 512 KiB of whole lines ahead, with the calling thread helping while
  /// it waits (2 pieces per thread held). The batches are the same, and so are the errors, at
  /// the same lines.
  int io_threads = 1;
};

/// Reads events from text in constant memory, in batches.
///
/// Two layouts, told apart by the first line that is neither blank nor a `#` comment:
/// - **CSV**: a header whose first four columns are `t,x,y,p` (`timestamp,x,y,polarity` is
///   accepted too; further columns are ignored), then rows with t in integer microseconds and
///   p in {0, 1} or {-1, 1};
/// - **TXT** (the common dataset layout): no header, `t x y p` separated by blanks, t in
///   seconds (decimal, converted exactly to microseconds), p in {0, 1} (or -1).
///
/// Every row is validated once, here, so downstream stages need not: coordinates must be
/// non-negative and inside `Config::resolution` when one is declared, and time must not run
/// backwards by more than `Config::reorder_tolerance_us`. Errors throw `InputError` naming
/// the file, the line and what was expected.
class CsvEventReader final : public EventSource {
public:
  enum class Layout { csv_microseconds, txt_seconds };

  using Config = CsvEventReaderConfig;

  /// Opens `path` and reads its first line to find the layout. Throws `InputError` for a
  /// missing file or an unrecognisable first line, `ConfigError` for a bad config.
  explicit CsvEventReader(const std::filesystem::path& path, Config config = Config());
  /// Same, over text in memory; `name` stands for the file in error messages.
  static CsvEventReader from_text(std::string name, std::string contents, Config config = Config());
  ~CsvEventReader() override;
  CsvEventReader(CsvEventReader&&) noexcept;
  CsvEventReader& operator=(CsvEventReader&&) noexcept;

  /// Replaces `batch`'s contents (its capacity is kept) with the next events, at most
  /// `batch_size` of them. Returns false, with `batch` empty, once the input is exhausted.
  bool read(EventBuffer& batch) override;

  Layout layout() const noexcept;
  /// Events handed out so far.
  std::int64_t events_read() const noexcept;
  /// Events whose timestamp was clamped within the reorder tolerance.
  std::int64_t events_reordered() const noexcept;

private:
  struct State;
  explicit CsvEventReader(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace evalt
