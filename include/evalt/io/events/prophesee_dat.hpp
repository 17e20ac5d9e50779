#pragma once
/// @file
/// Prophesee DAT files (Metavision's decoded events; the GEN1 and N-CARS datasets): an ASCII
/// header of "% keyword value" lines, a byte naming the event type and a byte giving its size,
/// then 8-byte little-endian records: 32-bit microseconds, then x (bits 0-13), y (bits 14-27)
/// and polarity (bits 28-31).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core/types.hpp>

#include "evalt/core/event.hpp"
#include "evalt/core/event_source.hpp"
#include "evalt/io/events/prophesee_raw.hpp"

namespace evalt {

/// PropheseeDatReader's parameters.
struct PropheseeDatReaderConfig {
  /// Sensor size (width, height), pixels. {0, 0}: the header's `% Width` and `% Height`.
  /// Given, it overrides them, and it makes a file without them readable.
  cv::Size resolution{0, 0};
  /// Read what is whole of a truncated file: a last record cut short is left out.
  bool salvage = false;
  /// Microseconds, >= 0: an event up to this much older than the newest is clamped to it;
  /// older is an `InputError`.
  std::int64_t reorder_tolerance_us = 1000;
  /// Events per batch handed out by `read`, >= 1.
  std::size_t batch_size = 1 << 16;
};

/// Reads a DAT file of CD events (types Event2d, 0, and EventCD, 12, of 8 bytes) in constant
/// memory, as an `EventSource`. The 32-bit time wraps every 71.6 minutes: a fall by more than
/// half its range is a wrap, and is unwrapped. Other event types are refused by name, as are
/// other versions than 2 and headers naming other events than CD. Errors are `InputError`s at
/// the byte offset of the cause.
class PropheseeDatReader final : public EventSource {
public:
  using Config = PropheseeDatReaderConfig;

  explicit PropheseeDatReader(const std::filesystem::path& path, Config config = {});
  ~PropheseeDatReader() override;
  PropheseeDatReader(PropheseeDatReader&&) noexcept;
  PropheseeDatReader& operator=(PropheseeDatReader&&) noexcept;

  /// Replaces `batch` with the next events, in time order; false, with `batch` empty, at the end.
  bool read(EventBuffer& batch) override;

  cv::Size resolution() const noexcept;
  /// "EventCD" or "Event2d": the type byte's name.
  std::string_view event_type_name() const noexcept;
  /// The header's lines, in order, as keyword and value ("Date", "2020-09-14 14:18:29").
  const std::vector<std::pair<std::string, std::string>>& header() const noexcept;
  /// Offset of the first record.
  std::int64_t data_offset() const noexcept;
  /// Events so far, clamped events, time wraps, time span.
  const EvtDecoderCounts& counts() const noexcept;
  PropheseeSummary summary() const;
  /// With `salvage`: what was left out; empty when the file was whole.
  std::string salvage_summary() const;

private:
  struct State;
  std::unique_ptr<State> state_;
};

/// True when `first_bytes` (4 KiB is plenty) start a DAT file: "% " header lines, one of them
/// "% Data file containing ...".
bool is_prophesee_dat(std::span<const std::uint8_t> first_bytes) noexcept;

}  // namespace evalt
