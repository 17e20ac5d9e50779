// AEDAT 3.1 packets (libcaer): a 28-byte little-endian header, then capacity x size bytes.
#include <algorithm>
#include <numbers>

#include "jaer_state.hpp"

namespace evalt::jaer {
namespace {

constexpr std::size_t packet_header_bytes = 28;
constexpr std::int32_t max_event_bytes = 1 << 24;  // a frame event of a 4096 x 4096 RGBA sensor fits

// libcaer's event types.
constexpr std::int16_t special_type = 0, polarity_type = 1, frame_type = 2, imu6_type = 3;
constexpr std::uint32_t timestamp_reset = 1;  // special event type, bits 1-7 of its data word

constexpr double standard_g = 9.81;  // as the AEDAT4 reader
constexpr double deg = std::numbers::pi / 180.0;

std::int32_t load_le32s(const std::uint8_t* p) noexcept { return static_cast<std::int32_t>(load_le32(p)); }

}  // namespace

void Pass::decode_v3(EventBuffer& batch) {
  const std::size_t want = config.batch_size;
  std::size_t n = batch.size();
  if (n >= want) return;
  batch.resize(want);
  Event* out = batch.data();
  const auto width = static_cast<std::uint32_t>(size.width), height = static_cast<std::uint32_t>(size.height);
  std::int64_t events = 0, on = 0;

  while (n < want && !ended) {
    if (packet_left == 0) {
      if (cut_at >= 0) {
        truncated(cut_at, cut_what);
        break;
      }
      if (packet_skip > 0) {
        in.skip(packet_skip);  // within the file: checked with the header
        packet_skip = 0;
      }
      const std::int64_t at = in.offset();
      const std::size_t have = in.fill(packet_header_bytes);
      if (have < packet_header_bytes) {
        if (in.read_failed()) fail(at, "read error");
        if (have > 0) truncated(at, "a packet header is cut after " + std::to_string(have) + " of its 28 bytes");
        ended = true;
        break;
      }
      const std::uint8_t* p = in.data();
      const std::int16_t type = load_le16s(p);
      const std::int16_t source = load_le16s(p + 2);
      const std::int32_t event_bytes = load_le32s(p + 4), ts_offset = load_le32s(p + 8);
      const std::int32_t overflow = load_le32s(p + 12), capacity = load_le32s(p + 16);
      const std::int32_t number = load_le32s(p + 20), valid = load_le32s(p + 24);
      // Built only for a message: a packet header allocates nothing.
      const auto packet = [type] { return "packet of type " + std::to_string(type) + ": "; };
      if (event_bytes < 1 || event_bytes > max_event_bytes)
        fail(at, "damaged packet header: " + packet() + "event size " + std::to_string(event_bytes));
      if (capacity < 0 || number < 0 || number > capacity || valid < 0 || valid > number) {
        fail(at, "damaged packet header: " + packet() + "capacity " + std::to_string(capacity) + ", number " +
                     std::to_string(number) + ", valid " + std::to_string(valid));
      }
      if (overflow < 0)
        fail(at, "damaged packet header: " + packet() + "timestamp overflow " + std::to_string(overflow));
      if (ts_offset < 0 || ts_offset > event_bytes - 4)
        fail(at, "damaged packet header: " + packet() + "timestamp offset " + std::to_string(ts_offset));
      in.consume(packet_header_bytes);
      ++counts.packets;
      const bool ours = source_id < 0 || source == source_id;
      const bool decoded = ours && (type == polarity_type || type == imu6_type || type == special_type);
      if (decoded) {
        const std::int32_t expected = type == imu6_type ? 36 : 8;
        if (event_bytes != expected || ts_offset != 4) {
          fail(at, "damaged packet header: " + packet() + std::to_string(event_bytes) +
                       "-byte events with the time at " + std::to_string(ts_offset) + " (" + std::to_string(expected) +
                       " and 4 expected)");
        }
      }
      const std::int64_t body = std::int64_t{capacity} * event_bytes;
      const std::int64_t left = in.left_in_file();
      std::int64_t events_here = number;
      if (body > left) {
        const std::string what = "the " + packet() + std::to_string(capacity) + " events of " +
                                 std::to_string(event_bytes) + " bytes run " + std::to_string(body - left) +
                                 " bytes past the end of the file";
        if (!config.salvage || !decoded) {
          truncated(at, what);
          break;
        }
        events_here = std::min<std::int64_t>(number, left / event_bytes);  // the whole ones
        cut_at = at;
        cut_what = what;
        packet_skip = 0;
      } else {
        packet_skip = (std::int64_t{capacity} - number) * event_bytes;
      }
      if (!decoded) {
        (type == frame_type && ours ? counts.frames : counts.other) += number;
        packet_skip += std::int64_t{number} * event_bytes;
        continue;
      }
      packet_type = type;
      packet_size = event_bytes;
      packet_overflow = std::int64_t{overflow} << 31;  // at most 2^62 - 2^31
      packet_left = events_here;
      continue;
    }

    const auto step = static_cast<std::size_t>(packet_size);
    const std::size_t have = in.fill(step);
    if (have < step) fail(in.offset(), "read error");  // the packet was checked to lie within the file
    std::size_t k = std::min<std::size_t>(have / step, static_cast<std::size_t>(packet_left));
    if (packet_type == polarity_type) k = std::min(k, want - n);
    const std::uint8_t* p = in.data();
    const std::int64_t base = in.offset();
    for (std::size_t j = 0; j < k; ++j, p += step) {
      const std::uint32_t data = load_le32(p);
      const std::int32_t ts = load_le32s(p + 4);
      const auto at = [&] { return base + static_cast<std::int64_t>(j * step); };
      if ((data & 1u) == 0) {  // the valid mark
        if (packet_type != special_type) ++counts.invalid;
        continue;
      }
      if (ts < 0) fail(at(), "negative timestamp " + std::to_string(ts));
      // At most 2^62 - 1 plus a reset offset of at most 2^62: no overflow.
      const std::int64_t t = packet_overflow + ts + reset_offset;
      if (t > max_time_us) fail(at(), "timestamp " + std::to_string(t) + " us is beyond 2^62 us");
      if (packet_type == polarity_type) {
        const std::uint32_t x = data >> 17, y = (data >> 2) & 0x7FFFu;
        if (x >= width || y >= height) {
          fail(at(), "event (" + std::to_string(x) + ", " + std::to_string(y) + ") outside the " +
                         std::to_string(width) + "x" + std::to_string(height) + " sensor");
        }
        const std::int64_t kept = t < latest_event ? ordered(t, latest_event, at(), "event") : (latest_event = t);
        if (counts.events + events == 0) first_event = kept;
        const std::uint32_t polarity = (data >> 1) & 1u;
        out[n++] = Event{kept, static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y),
                         static_cast<std::uint8_t>(polarity)};
        ++events;
        on += polarity;
      } else if (packet_type == imu6_type) {
        // accel x, y, z (g), gyro x, y, z (deg/s), temperature (deg C).
        add_imu(
            {t, load_le_float(p + 20) * deg, load_le_float(p + 24) * deg, load_le_float(p + 28) * deg,
             load_le_float(p + 8) * standard_g, load_le_float(p + 12) * standard_g, load_le_float(p + 16) * standard_g},
            at());
      } else {
        ++counts.special;
        if (((data >> 1) & 0x7Fu) == timestamp_reset) {
          // The camera's clock restarts from zero: continue from the newest time so far.
          const std::int64_t newest = std::max({latest_event, latest_imu, t});
          reset_offset = std::min(newest, max_time_us);
          ++counts.timestamp_resets;
        }
      }
    }
    in.consume(k * step);
    packet_left -= static_cast<std::int64_t>(k);
  }
  counts.events += events;
  counts.on_events += on;
  batch.resize(n);
}

}  // namespace evalt::jaer
