#pragma once
/// @file
/// Prophesee RAW files (Metavision, OpenEB; EVK cameras): an ASCII header of "% keyword value"
/// lines, then the camera's event words as they came off the sensor, in EVT 2.0, EVT 2.1 or
/// EVT 3.0 (see evt3_decoder.hpp).
///
/// The header names the encoding (`% evt 3.0`, or `% format EVT3;height=720;width=1280`) and
/// the sensor size (`% geometry 1280x720`, or the `format` line's height and width).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <opencv2/core/types.hpp>

#include "evalt/core/event.hpp"
#include "evalt/core/event_source.hpp"
#include "evalt/io/events/evt3_decoder.hpp"

namespace evalt {

/// The event encodings of RAW files that this library reads.
enum class PropheseeEncoding { evt2, evt21, evt3 };

/// "EVT 2.0", "EVT 2.1", "EVT 3.0".
std::string_view to_string(PropheseeEncoding e) noexcept;

/// What a Prophesee file held, for `evalt info`: complete once the reader has read to the end.
struct PropheseeSummary {
  std::string encoding;       ///< "EVT 3.0", ..., or "DAT (CD events)"
  cv::Size resolution{0, 0};  ///< the sensor size the events were checked against
  EvtDecoderCounts counts;    ///< events, triggers, skipped words, time span
  std::int64_t bytes = 0;     ///< the file's size
};

/// PropheseeRawReader's parameters.
struct PropheseeRawReaderConfig {
  /// Sensor size (width, height), pixels. {0, 0}: the header's. Given, it overrides the header,
  /// and it makes a file without geometry readable.
  cv::Size resolution{0, 0};
  /// Read what is whole of a truncated file instead of failing on it: a last word cut short is
  /// left out. `salvage_summary()` says what was. A damaged header is still an error.
  bool salvage = false;
  /// See `EvtDecoderConfig::reorder_tolerance_us`; microseconds, >= 0.
  std::int64_t reorder_tolerance_us = 1000;
  /// Events per batch handed out by `read`, >= 1: at most this, or one word's events (32 at
  /// most, EVT 2.1's) when that is more.
  std::size_t batch_size = 1 << 16;
};

/// Reads a RAW file in constant memory (1 MiB blocks), as an `EventSource`.
///
/// Errors are `InputError`s at the byte offset of the cause: a header without an encoding or a
/// geometry (and no `Config::resolution`), an encoding other than these three (refused by
/// name), disagreeing header lines, a data size that is not whole words (a cut file), an event
/// outside the sensor, or time going back beyond the tolerance. External triggers are counted
/// and skipped, as are the words this library has no use for.
class PropheseeRawReader final : public EventSource {
public:
  using Config = PropheseeRawReaderConfig;

  /// Opens the file and reads its header. Throws `InputError`, or `ConfigError` for a bad config.
  explicit PropheseeRawReader(const std::filesystem::path& path, Config config = {});
  ~PropheseeRawReader() override;
  PropheseeRawReader(PropheseeRawReader&&) noexcept;
  PropheseeRawReader& operator=(PropheseeRawReader&&) noexcept;

  /// Replaces `batch` with the next events, in time order; false, with `batch` empty, at the end.
  bool read(EventBuffer& batch) override;

  PropheseeEncoding encoding() const noexcept;
  /// "EVT 3.0", ...
  std::string_view encoding_name() const noexcept;
  cv::Size resolution() const noexcept;
  /// The header's lines, in order, as keyword and value ("serial_number", "00ca0009").
  const std::vector<std::pair<std::string, std::string>>& header() const noexcept;
  /// Offset of the first event word: the header's size.
  std::int64_t data_offset() const noexcept;
  /// Counts so far: events, triggers, skipped words, clamped events, time wraps, time span.
  const EvtDecoderCounts& counts() const noexcept;
  /// Everything `evalt info` shows; complete after the last `read`.
  PropheseeSummary summary() const;
  /// With `salvage`: what was left out ("byte 1234: truncated file: ..."); empty when whole.
  std::string salvage_summary() const;

private:
  struct State;
  std::unique_ptr<State> state_;
};

/// True when `first_bytes` (the file's first bytes: 4 KiB is plenty) start a RAW file: a header
/// of "% " lines with an `evt` or `format` line. Cheap; reads nothing else.
bool is_prophesee_raw(std::span<const std::uint8_t> first_bytes) noexcept;

}  // namespace evalt
