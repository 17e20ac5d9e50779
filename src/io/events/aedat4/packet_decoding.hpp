#pragma once
// What the AEDAT4 file reader and the network stream decoder share: flatbuffer verification
// and the checks on a packet's events.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include <flatbuffers/flatbuffers.h>
#include <opencv2/core/types.hpp>

#include "aedat4_schema_generated.h"
#include "evalt/core/event.hpp"

namespace evalt::aedat4 {

/// Verifies a size-prefixed flatbuffer with `identifier` of root type T; null when invalid.
template <class T>
const T* verified_root(std::string_view bytes, const char* identifier) {
  if (bytes.size() < 12) return nullptr;
  std::uint32_t prefix = 0;
  std::memcpy(&prefix, bytes.data(), 4);
  if (prefix > bytes.size() - 4) return nullptr;
  const auto* data = reinterpret_cast<const std::uint8_t*>(bytes.data());
  flatbuffers::Verifier verifier(data, prefix + 4);
  if (!verifier.VerifySizePrefixedBuffer<T>(identifier)) return nullptr;
  return flatbuffers::GetSizePrefixedRoot<T>(data);
}

using EventVector = flatbuffers::Vector<const fb::Event*>;

/// Where an event stream stands between packets.
struct EventCursor {
  cv::Size resolution{0, 0};  ///< events must lie inside it (0: not checked)
  std::int64_t reorder_tolerance_us = 1000;
  std::int64_t skip_before_t = INT64_MIN;  ///< earlier events are dropped
  std::int64_t latest_t = INT64_MIN;       ///< the newest time handed out
};

/// Timestamps beyond this (146,000 years) are damage: offsets and differences of them in
/// microseconds or nanoseconds would overflow.
inline constexpr std::int64_t max_event_time_us = std::int64_t{1} << 62;

/// Appends a packet's events to `batch`, timestamps that go back within the tolerance clamped.
/// Returns what is wrong with the packet (then `batch` and `cursor` are as before), or "".
/// It is `convert_events`, then `order_events`, for a packet decoded in order.
std::string append_events(const EventVector& elements, EventCursor& cursor, EventBuffer& batch);

/// The part of `append_events` that needs nothing of the packets before (so packets can be
/// decoded at once, on several threads): appends the events as they are, up to the first one
/// outside `resolution` (0: not checked) or beyond the time range, and returns what is wrong
/// with that one, or "". `in_order` says whether the appended events never go back in time.
std::string convert_events(const EventVector& elements, cv::Size resolution, EventBuffer& batch, bool& in_order);

/// The part that depends on the packets before, done in file order: drops the events of
/// `batch[from..]` before `cursor.skip_before_t` and clamps those that go back within the
/// tolerance, advancing `cursor.latest_t`. Returns what is wrong (an event that goes back too
/// far), or "", when `batch` and `cursor` are then to be discarded. O(1) when `in_order` and
/// the first event is in time.
std::string order_events(EventCursor& cursor, EventBuffer& batch, std::size_t from, bool in_order);

}  // namespace evalt::aedat4
