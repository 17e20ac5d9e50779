// AEDAT 2.0 records of a DAVIS: big-endian int32 address, int32 timestamp (microseconds).
#include <algorithm>

#include "jaer_state.hpp"

namespace evalt::jaer {
namespace {

constexpr std::uint32_t aps_flag = 0x8000'0000u;          // bit 31: APS sample or IMU word, not DVS
constexpr std::uint32_t type_bits = 0x0000'0C00u;         // bits 11-10: the kind of a word
constexpr std::uint32_t external_input = 0x0000'0400u;    // bits 11-10 = 01 on a DVS word
constexpr std::uint32_t imu_word = aps_flag | type_bits;  // bit 31 and bits 11-10 = 11

}  // namespace

void Pass::decode_v2(EventBuffer& batch) {
  const std::size_t want = config.batch_size;
  std::size_t n = batch.size();
  if (n >= want) return;
  batch.resize(want);
  Event* out = batch.data();
  const auto width = static_cast<std::uint32_t>(size.width), height = static_cast<std::uint32_t>(size.height);
  const auto tolerance = config.reorder_tolerance_us;
  std::int64_t events = 0, on = 0;

  // A time behind the newest: within the tolerance clamped, as a stitched reset continued, or
  // an error. Also bounds the clock so that sums never overflow.
  auto late_time = [&](std::int64_t t, std::int64_t at) {
    if (t > max_time_us || t < -max_time_us) fail(at, "timestamp " + std::to_string(t) + " us is beyond +-2^62 us");
    const std::int64_t newest = std::max(latest_event, latest_imu);
    if (config.stitch_timestamp_resets && newest > t &&
        time_behind(newest, t) > static_cast<std::uint64_t>(tolerance)) {
      clock += newest - t;  // the camera's clock was reset: continue from the newest time
      ++counts.timestamp_resets;
      return newest;
    }
    return t;
  };

  while (n < want && !ended) {
    const std::size_t have = in.fill(8);
    if (have < 8) {
      if (in.read_failed()) fail(in.offset(), "read error");
      if (have > 0) truncated(in.offset(), "the last record is cut after " + std::to_string(have) + " of its 8 bytes");
      ended = true;
      break;
    }
    const std::size_t records = std::min(have / 8, want - n);  // a record gives at most one event
    const std::uint8_t* p = in.data();
    std::size_t i = 0;
    for (; i < records; ++i, p += 8) {
      const std::uint32_t address = load_be32(p);
      const std::uint32_t raw = load_be32(p + 4);
      // The 32-bit counter wraps after 35.8 minutes: take each step modulo 2^32.
      if (have_clock) {
        clock += static_cast<std::int32_t>(raw - last_raw);
      } else {
        clock = static_cast<std::int32_t>(raw);
        have_clock = true;
      }
      last_raw = raw;
      if (imu_next_type != 0 && (address & imu_word) != imu_word) {
        counts.imu_incomplete += imu_next_type;  // a run of IMU words broken off
        imu_next_type = 0;
      }
      if ((address & aps_flag) == 0) {
        if ((address & type_bits) == external_input) {
          ++counts.special;
          continue;
        }
        const std::uint32_t rx = (address >> 12) & 0x3FFu, ry = (address >> 22) & 0x1FFu;
        const std::int64_t at = in.offset() + static_cast<std::int64_t>(i * 8);
        if (rx >= width || ry >= height) {
          fail(at, "event (" + std::to_string(rx) + ", " + std::to_string(ry) + ") of the address outside the " +
                       std::to_string(width) + "x" + std::to_string(height) + " sensor");
        }
        std::int64_t t = clock;
        if (t < latest_event || t > max_time_us) {
          t = late_time(t, at);
          t = ordered(t, latest_event, at, "event");
        }
        latest_event = t;
        if (counts.events + events == 0) first_event = t;
        const std::uint32_t polarity = (address >> 11) & 1u;
        out[n++] = Event{t, static_cast<std::uint16_t>(width - 1 - rx), static_cast<std::uint16_t>(height - 1 - ry),
                         static_cast<std::uint8_t>(polarity)};
        ++events;
        on += polarity;
        continue;
      }
      const std::int64_t at = in.offset() + static_cast<std::int64_t>(i * 8);
      if (clock > max_time_us || clock < -max_time_us)
        fail(at, "timestamp " + std::to_string(clock) + " us is beyond +-2^62 us");
      if ((address & imu_word) != imu_word) {
        ++counts.aps_samples;
        continue;
      }
      // An IMU word: type 0-6 in bits 28-30, a two's-complement count in bits 12-27.
      const int type = static_cast<int>((address >> 28) & 7u);
      if (type != imu_next_type) {
        counts.imu_incomplete += imu_next_type;
        imu_next_type = 0;
        if (type != 0) {
          ++counts.imu_incomplete;
          continue;
        }
      }
      if (type == 0) {
        imu_t = late_time(clock, at);
        imu_at = at;
      }
      imu_raw[type] = static_cast<std::int16_t>(static_cast<std::uint16_t>((address >> 12) & 0xFFFFu));
      if (++imu_next_type < 7) continue;
      imu_next_type = 0;
      // Types: 0-2 accel x, y, z; 3 temperature; 4-6 gyro x, y, z.
      add_imu({imu_t, imu_raw[4] * gyro_rad_s_per_count, imu_raw[5] * gyro_rad_s_per_count,
               imu_raw[6] * gyro_rad_s_per_count, imu_raw[0] * accel_m_s2_per_count, imu_raw[1] * accel_m_s2_per_count,
               imu_raw[2] * accel_m_s2_per_count},
              imu_at);
    }
    in.consume(i * 8);
  }
  counts.events += events;
  counts.on_events += on;
  batch.resize(n);
}

}  // namespace evalt::jaer
