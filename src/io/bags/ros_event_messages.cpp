// The event messages: dvs_msgs/EventArray and prophesee_event_msgs/EventArray (one layout), and
// event_camera_msgs/EventPacket with its encoded payload.
#include <cstring>
#include <limits>

#include "evalt/core/error.hpp"
#include "evalt/io/bags/ros_messages.hpp"

namespace evalt {
namespace {

inline std::uint16_t le16(const std::uint8_t* p) noexcept { return static_cast<std::uint16_t>(p[0] | p[1] << 8); }
inline std::uint32_t le32(const std::uint8_t* p) noexcept {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 | std::uint32_t{p[3]} << 24;
}
inline std::uint16_t be16(const std::uint8_t* p) noexcept { return static_cast<std::uint16_t>(p[0] << 8 | p[1]); }
inline std::uint32_t be32(const std::uint8_t* p) noexcept {
  return std::uint32_t{p[0]} << 24 | std::uint32_t{p[1]} << 16 | std::uint32_t{p[2]} << 8 | std::uint32_t{p[3]};
}

[[noreturn]] void event_outside(const MessageCursor& c, std::size_t at, std::size_t i, unsigned x, unsigned y,
                                std::uint32_t width, std::uint32_t height) {
  c.fail_at(at, "event " + std::to_string(i) + " at (" + std::to_string(x) + ", " + std::to_string(y) +
                    ") is outside the declared " + std::to_string(width) + "x" + std::to_string(height) + " sensor");
}

[[noreturn]] void event_backwards(const MessageCursor& c, std::size_t at, std::size_t i, std::int64_t t,
                                  std::int64_t before) {
  c.fail_at(at, "event " + std::to_string(i) + " at " + std::to_string(t) + " us is earlier than the one before it (" +
                    std::to_string(before) + " us)");
}

// ROS 1: 13 packed bytes an event (uint16 x, uint16 y, uint32 sec, uint32 nsec, uint8 polarity).
void ros1_events(MessageCursor& c, std::uint32_t n, std::uint32_t width, std::uint32_t height, Event* out) {
  const std::uint8_t* p = c.data();
  std::int64_t before = std::numeric_limits<std::int64_t>::min();
  for (std::uint32_t i = 0; i < n; ++i, p += 13) {
    const std::uint16_t x = le16(p), y = le16(p + 2);
    const std::int64_t t = std::int64_t{le32(p + 4)} * 1'000'000 + std::int64_t{le32(p + 8) / 1000};
    if (x >= width || y >= height) [[unlikely]]
      event_outside(c, c.position() + 13 * std::size_t{i}, i, x, y, width, height);
    if (t < before) [[unlikely]]
      event_backwards(c, c.position() + 13 * std::size_t{i}, i, t, before);
    before = t;
    out[i] = Event{t, x, y, static_cast<std::uint8_t>(p[12] != 0)};
  }
  c.advance(13 * std::size_t{n});
}

// CDR: each field aligned to its size from the origin, so the events' stride is not constant
// (x at 2, sec at 4 alignment: 13 bytes, then padding of 1 or 3).
template <bool big_endian>
void cdr_events(MessageCursor& c, std::uint32_t n, std::uint32_t width, std::uint32_t height, Event* out) {
  const std::uint8_t* base = c.data();
  const std::size_t origin = c.aligned_position();  // of `base`
  const std::size_t size = c.remaining();
  std::size_t pos = 0;
  std::int64_t before = std::numeric_limits<std::int64_t>::min();
  for (std::uint32_t i = 0; i < n; ++i) {
    pos += (origin + pos) & 1;
    // From an event whose x lies 2 past a 4-byte boundary on, every event has one layout (x, y,
    // 2 bytes of padding, sec, nsec, polarity, 1 of padding): 16 bytes, offsets fixed. The
    // general loop below takes the first (and a cut array, to name where it ends).
    if ((origin + pos) % 4 == 2 && pos + 16 * std::size_t{n - i} - 1 <= size) {
      for (; i < n; ++i, pos += 16) {
        const std::uint8_t* p = base + pos;
        const std::uint16_t x = big_endian ? be16(p) : le16(p), y = big_endian ? be16(p + 2) : le16(p + 2);
        const auto sec = static_cast<std::int32_t>(big_endian ? be32(p + 6) : le32(p + 6));
        const std::uint32_t nsec = big_endian ? be32(p + 10) : le32(p + 10);
        const std::int64_t t = std::int64_t{sec} * 1'000'000 + std::int64_t{nsec / 1000};
        if (x >= width || y >= height) [[unlikely]]
          event_outside(c, c.position() + pos, i, x, y, width, height);
        if (t < before) [[unlikely]]
          event_backwards(c, c.position() + pos, i, t, before);
        before = t;
        out[i] = Event{t, x, y, static_cast<std::uint8_t>(p[14] != 0)};
      }
      // The last event ends at its polarity: its padding byte may be past the payload's end.
      c.advance(pos - 1);
      return;
    }
    const std::size_t at = pos;
    std::size_t sec_at = pos + 4;
    sec_at += (4 - (origin + sec_at) % 4) % 4;
    if (sec_at + 9 > size) c.fail_at(c.position() + at, "message ends inside event " + std::to_string(i));
    const std::uint8_t* p = base + pos;
    const std::uint16_t x = big_endian ? be16(p) : le16(p), y = big_endian ? be16(p + 2) : le16(p + 2);
    const std::uint8_t* q = base + sec_at;
    const auto sec = static_cast<std::int32_t>(big_endian ? be32(q) : le32(q));
    const std::uint32_t nsec = big_endian ? be32(q + 4) : le32(q + 4);
    const std::int64_t t = std::int64_t{sec} * 1'000'000 + std::int64_t{nsec / 1000};
    if (x >= width || y >= height) [[unlikely]]
      event_outside(c, c.position() + at, i, x, y, width, height);
    if (t < before) [[unlikely]]
      event_backwards(c, c.position() + at, i, t, before);
    before = t;
    out[i] = Event{t, x, y, static_cast<std::uint8_t>(q[8] != 0)};
    pos = sec_at + 9;
  }
  c.advance(pos);
}

void event_array(MessageCursor& c, EventMessageInfo& info, EventBuffer& out) {
  // An event is at least 13 bytes in either serialization.
  const std::uint32_t n = c.count(13);
  if (n > 0 && (info.width == 0 || info.height == 0))
    c.fail("event array of " + std::to_string(n) + " events declares no sensor size (" + std::to_string(info.width) +
           "x" + std::to_string(info.height) + ")");
  if (n > 0 && info.width > 65536) c.fail("event array declares width " + std::to_string(info.width));
  const std::size_t first = out.size();
  out.resize(first + n);
  Event* dst = out.data() + first;
  try {
    if (!c.cdr())
      ros1_events(c, n, info.width, info.height, dst);
    else if (c.big_endian())
      cdr_events<true>(c, n, info.width, info.height, dst);
    else
      cdr_events<false>(c, n, info.width, info.height, dst);
  } catch (...) {
    out.resize(first);
    throw;
  }
  info.events = n;
}

// event_camera_codecs' "mono": one little-endian uint64 an event, bits 0-31 the time in ns
// after time_base, 32-47 x, 48-62 y, 63 the polarity.
void mono_events(MessageCursor& c, const EventPacketFields& packet, std::size_t events_at, EventBuffer& out) {
  if (packet.is_bigendian) c.fail_at(events_at, "big-endian mono EventPacket is not read");
  if (packet.events.size() % 8 != 0)
    c.fail_at(events_at,
              "mono EventPacket of " + std::to_string(packet.events.size()) + " bytes is not whole 8-byte events");
  const std::size_t n = packet.events.size() / 8;
  if (n > 0 && (packet.width == 0 || packet.height == 0)) c.fail_at(events_at, "EventPacket declares no sensor size");
  if (packet.time_base > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()) - 0xFFFFFFFFull)
    c.fail_at(events_at, "EventPacket time_base " + std::to_string(packet.time_base) + " ns is out of range");
  const std::size_t first = out.size();
  out.resize(first + n);
  std::int64_t before = std::numeric_limits<std::int64_t>::min();
  const std::uint8_t* p = packet.events.data();
  for (std::size_t i = 0; i < n; ++i, p += 8) {
    const std::uint32_t dt = le32(p), high = le32(p + 4);
    const auto x = static_cast<std::uint16_t>(high & 0xFFFF), y = static_cast<std::uint16_t>((high >> 16) & 0x7FFF);
    const std::int64_t t = static_cast<std::int64_t>(packet.time_base + dt) / 1000;
    if (x >= packet.width || y >= packet.height) [[unlikely]] {
      out.resize(first);
      event_outside(c, events_at + 8 * i, i, x, y, packet.width, packet.height);
    }
    if (t < before) [[unlikely]] {
      out.resize(first);
      event_backwards(c, events_at + 8 * i, i, t, before);
    }
    before = t;
    out[first + i] = Event{t, x, y, static_cast<std::uint8_t>(high >> 31)};
  }
}

void event_packet(MessageCursor& c, EventMessageInfo& info, EventBuffer& out, const PacketDecoders& decoders) {
  EventPacketFields packet;
  packet.stamp_us = info.stamp_us;
  packet.height = info.height;
  packet.width = info.width;
  packet.seq = c.u64();
  packet.time_base = c.u64();
  packet.encoding = c.string();
  packet.is_bigendian = c.boolean();
  const std::uint32_t n = c.count(1);
  const std::size_t events_at = c.position();
  packet.events = {c.data(), n};
  c.advance(n);
  const std::size_t first = out.size();
  if (packet.encoding == "mono") {
    mono_events(c, packet, events_at, out);
  } else if (packet.encoding == "evt3") {
    if (!decoders.evt3) c.fail_at(events_at, "evt3 EventPacket: no EVT3 decoder was given to read it");
    decoders.evt3->decode(packet, out);
    // What any codec hands back keeps the promises of the others.
    std::int64_t before = std::numeric_limits<std::int64_t>::min();
    for (std::size_t i = first; i < out.size(); ++i) {
      const Event& e = out[i];
      if (e.x >= packet.width || e.y >= packet.height) {
        out.resize(first);
        event_outside(c, events_at, i - first, e.x, e.y, packet.width, packet.height);
      }
      if (e.t < before) {
        out.resize(first);
        event_backwards(c, events_at, i - first, e.t, before);
      }
      before = e.t;
    }
  } else {
    c.fail_at(events_at, "EventPacket encoding '" + std::string(packet.encoding) + "' is not one of mono, evt3");
  }
  info.events = out.size() - first;
}

}  // namespace

EventMessageInfo decode_event_message(RosMessageType type, MessageCursor& c, EventBuffer& out,
                                      const PacketDecoders& decoders) {
  EventMessageInfo info;
  info.stamp_us = c.header().stamp_us;
  info.height = c.u32();
  info.width = c.u32();
  switch (type) {
    case RosMessageType::dvs_event_array:
    case RosMessageType::prophesee_event_array:
      event_array(c, info, out);
      break;
    case RosMessageType::event_packet:
      event_packet(c, info, out, decoders);
      break;
    default:
      c.fail(std::string(ros1_name(type)) + " is not an event message");
  }
  return info;
}

}  // namespace evalt
