#pragma once
/// @file
/// The event model shared by every stage.
///
/// Time convention, stated once for the whole library: every timestamp is an `int64_t` count of
/// microseconds on the event camera's clock; a time interval is half-open, `[t_begin, t_end)`;
/// a slice is stamped with its mid-time `t_begin + (t_end - t_begin) / 2`.

#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

namespace evalt {

/// One change-detection event of a DVS pixel.
///
/// A 16-byte trivially copyable struct (array of structures). The layout was chosen by
/// measurement: in `bench/accumulation/edge_accumulator_bench.cpp` the edge accumulator reads
/// this struct as fast as a structure-of-arrays layout (x, y in separate arrays), because it
/// only touches x and y and the hardware prefetcher streams both equally well; so the simpler
/// layout, the one dv-processing and OpenEB use and the AEDAT4 files store, wins.
struct Event {
  std::int64_t t = 0;         ///< timestamp, microseconds
  std::uint16_t x = 0;        ///< column, pixels, 0 .. width - 1
  std::uint16_t y = 0;        ///< row, pixels, 0 .. height - 1
  std::uint8_t polarity = 0;  ///< 1 = ON (brightness increased), 0 = OFF

  friend bool operator==(const Event&, const Event&) = default;
};
static_assert(sizeof(Event) == 16, "Event must stay 16 bytes: buffers and benchmarks assume it");
static_assert(std::is_trivially_copyable_v<Event>);

/// Owning, contiguous event storage. Readers fill one and callers reuse it between batches
/// (`clear()` keeps its capacity).
using EventBuffer = std::vector<Event>;

/// Read-only view of contiguous events: what every stage takes. Never owns, never copies.
/// @warning Streams must be ordered by non-decreasing `t`. Readers enforce this at input (see
/// `CsvEventReader::Config::reorder_tolerance_us`); the Slicer checks it across batches and
/// throws `evalt::InputError` on a violation.
using EventView = std::span<const Event>;

/// How far `t` lies before `latest`, exactly over all of int64 (a hostile timestamp can be
/// anything); 0 when it does not.
constexpr std::uint64_t time_behind(std::int64_t latest, std::int64_t t) noexcept {
  return t < latest ? static_cast<std::uint64_t>(latest) - static_cast<std::uint64_t>(t) : 0;
}

}  // namespace evalt
