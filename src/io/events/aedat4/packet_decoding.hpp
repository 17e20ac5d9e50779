#pragma once
// What the AEDAT4 file reader and the network stream decoder share: flatbuffer verification
// and the checks on a packet's events.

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
std::string append_events(const EventVector& elements, EventCursor& cursor, EventBuffer& batch);

}  // namespace evalt::aedat4
