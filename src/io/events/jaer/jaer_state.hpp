#pragma once
// One pass over an AEDAT 2.0 or 3.1 file: the state both decoders share. `JaerAedatReader` holds
// one for its events; `imu()` and `describe` run their own.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "block_reader.hpp"
#include "evalt/core/error.hpp"
#include "evalt/core/samples.hpp"
#include "evalt/io/events/jaer_aedat.hpp"
#include "jaer_header.hpp"

namespace evalt::jaer {

/// Beyond this a time is damage, and sums of such times cannot overflow.
inline constexpr std::int64_t max_time_us = std::int64_t{1} << 62;

struct Pass {
  std::string name;
  JaerAedatReaderConfig config;
  BlockReader in;
  JaerHeader header;
  std::string device;
  cv::Size size{0, 0};
  int source_id = -1;  // 3.1: the source whose events are read; -1: any
  JaerAedatCounts counts;
  std::string salvaged;
  bool ended = false;
  std::vector<ImuSample>* imu_sink = nullptr;  // where whole IMU samples go, when collected

  // Event time order: the newest event and IMU sample handed out.
  std::int64_t latest_event = std::numeric_limits<std::int64_t>::min();
  std::int64_t latest_imu = std::numeric_limits<std::int64_t>::min();
  std::int64_t first_event = 0, first_imu = 0;

  // 2.0: the 32-bit clock unwrapped; the time of a record is `clock + stitch`.
  bool have_clock = false;
  std::uint32_t last_raw = 0;
  std::int64_t clock = 0;
  double gyro_rad_s_per_count = 0, accel_m_s2_per_count = 0;
  int imu_next_type = 0;  // IMU words of the current run so far
  std::int16_t imu_raw[7] = {};
  std::int64_t imu_t = 0, imu_at = 0;

  // 3.1: the packet being decoded.
  std::int64_t packet_left = 0;  // events of it still to decode
  std::int64_t packet_skip = 0;  // bytes after them (capacity beyond number)
  std::int32_t packet_size = 0;  // bytes per event
  std::int16_t packet_type = -1;
  std::int64_t packet_overflow = 0;  // TS overflow << 31
  std::int64_t reset_offset = 0;     // times after a timestamp reset continue from here
  std::int64_t cut_at = -1;          // with salvage: the packet the file's end cuts, read last
  std::string cut_what;

  [[noreturn]] void fail(std::int64_t at, const std::string& message) const {
    throw InputError(name, InputError::Unit::byte, at, message);
  }
  /// A cut record or packet: an error, or with salvage the end of the reading.
  void truncated(std::int64_t at, const std::string& what) {
    const std::string message = "truncated file: " + what;
    if (!config.salvage) fail(at, message + " (salvage reads what is whole)");
    salvaged = "byte " + std::to_string(at) + ": " + message;
    ended = true;
  }

  /// Opens the file and reads its header; fixes the device and the sensor size.
  void open(const std::filesystem::path& path);
  /// Appends the next events to `batch` until it holds `config.batch_size` or the file ends.
  void decode(EventBuffer& batch);

  void decode_v2(EventBuffer& batch);
  void decode_v3(EventBuffer& batch);

  /// The time of an event or IMU sample after `latest`, clamped within the tolerance; else an
  /// error at `at`. `what` names it in the message.
  std::int64_t ordered(std::int64_t t, std::int64_t& latest, std::int64_t at, const char* what);
  void add_imu(const ImuSample& s, std::int64_t at);
};

}  // namespace evalt::jaer
