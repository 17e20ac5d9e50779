#pragma once
// FOR TESTS ONLY: encodes events and IMU samples as AEDAT 2.0 (jAER, DAVIS address layout) and
// AEDAT 3.1 (libcaer RAW packets), written from the format descriptions for round trips through
// JaerAedatReader. Not a product writer: no validation beyond what the tests need.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "evalt/core/event.hpp"
#include "evalt/core/samples.hpp"

namespace evalt::test {

inline void put_be32(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out += static_cast<char>((v >> shift) & 0xFFu);
}
inline void put_le32(std::string& out, std::uint32_t v) {
  for (int shift = 0; shift <= 24; shift += 8) out += static_cast<char>((v >> shift) & 0xFFu);
}
inline void put_le16(std::string& out, std::uint16_t v) {
  out += static_cast<char>(v & 0xFFu);
  out += static_cast<char>(v >> 8);
}
inline void put_le_float(std::string& out, float f) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &f, 4);
  put_le32(out, bits);
}

inline void write_file(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// ---------------------------------------------------------------------------------------------
// AEDAT 2.0

/// A DVS word for evalt's pixel (x, y): jAER's word counts both axes from the other side.
inline std::uint32_t davis_dvs_address(int x, int y, int polarity, cv::Size sensor) {
  const auto rx = static_cast<std::uint32_t>(sensor.width - 1 - x),
             ry = static_cast<std::uint32_t>(sensor.height - 1 - y);
  return (ry << 22) | (rx << 12) | (static_cast<std::uint32_t>(polarity & 1) << 11);
}
/// An IMU word: bit 31, bits 11-10 set, the type in bits 28-30, the count in bits 12-27.
inline std::uint32_t davis_imu_address(int type, std::int16_t count) {
  return 0x8000'0000u | (static_cast<std::uint32_t>(type) << 28) |
         (static_cast<std::uint32_t>(static_cast<std::uint16_t>(count)) << 12) | 0x0C00u;
}
/// An APS sample: bit 31, raw x, y as a DVS word, the read (0 reset, 1 signal) in bits 11-10, the
/// 10-bit ADC value in bits 0-9.
inline std::uint32_t davis_aps_address(int raw_x, int raw_y, int read, int adc) {
  return 0x8000'0000u | (static_cast<std::uint32_t>(raw_y) << 22) | (static_cast<std::uint32_t>(raw_x) << 12) |
         (static_cast<std::uint32_t>(read) << 10) | static_cast<std::uint32_t>(adc & 0x3FF);
}

/// One IMU sample as the MPU-6150 counts jAER stores: accel x, y, z, temperature, gyro x, y, z.
struct Aedat2Imu {
  std::int64_t t = 0;
  std::int16_t counts[7] = {};
};

inline std::string aedat2_header(const std::string& chip_class) {
  std::string h = "#!AER-DAT2.0\r\n";
  h += "# This is a raw AE data file - do not edit\r\n";
  h += "# Data format is int32 address, int32 timestamp (8 bytes total), repeated for each event\r\n";
  h += "# Timestamps tick is 1 us\r\n";
  h += "# created Thu Dec 03 14:47:00 CET 2015\r\n";
  if (!chip_class.empty()) h += "# AEChip: " + chip_class + "\r\n";
  return h;
}

inline void put_record(std::string& out, std::uint32_t address, std::int64_t t) {
  put_be32(out, address);
  put_be32(out, static_cast<std::uint32_t>(t));  // the 32-bit counter wraps
}

/// The events and IMU samples (each in time order), merged by time; an APS sample after every
/// `aps_every`-th event when > 0, which the reader skips.
inline std::string aedat2_file(const std::string& chip_class, cv::Size sensor, const EventBuffer& events,
                               const std::vector<Aedat2Imu>& imu = {}, int aps_every = 0) {
  std::string out = aedat2_header(chip_class);
  std::size_t j = 0;
  for (std::size_t i = 0; i <= events.size(); ++i) {
    while (j < imu.size() && (i == events.size() || imu[j].t <= events[i].t)) {
      for (int type = 0; type < 7; ++type) put_record(out, davis_imu_address(type, imu[j].counts[type]), imu[j].t);
      ++j;
    }
    if (i == events.size()) break;
    const Event& e = events[i];
    put_record(out, davis_dvs_address(e.x, e.y, e.polarity, sensor), e.t);
    if (aps_every > 0 && (i + 1) % static_cast<std::size_t>(aps_every) == 0)
      put_record(out, davis_aps_address(static_cast<int>(i % 240), 7, 1, 300), e.t);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// AEDAT 3.1

inline std::string aedat31_header(const std::string& device, int source = 1) {
  std::string h = "#!AER-DAT3.1\r\n#Format: RAW\r\n";
  if (!device.empty()) h += "#Source " + std::to_string(source) + ": " + device + "\r\n";
  h += "#Start-Time: 2017-03-01 12:00:00 (TZ+0100)\r\n#!END-HEADER\r\n";
  return h;
}

/// The 28-byte packet header: type, source, event size, timestamp offset, overflow, capacity,
/// number, valid.
inline void put_packet_header(std::string& out, int type, int source, int size, int overflow, int capacity, int number,
                              int valid) {
  put_le16(out, static_cast<std::uint16_t>(type));
  put_le16(out, static_cast<std::uint16_t>(source));
  put_le32(out, static_cast<std::uint32_t>(size));
  put_le32(out, 4u);
  put_le32(out, static_cast<std::uint32_t>(overflow));
  put_le32(out, static_cast<std::uint32_t>(capacity));
  put_le32(out, static_cast<std::uint32_t>(number));
  put_le32(out, static_cast<std::uint32_t>(valid));
}

/// A polarity event: data word (bit 0 valid, bit 1 polarity, y in bits 2-16, x in 17-31), then
/// the low 31 bits of the time.
inline void put_polarity(std::string& out, const Event& e, bool valid = true) {
  put_le32(out, (std::uint32_t{e.x} << 17) | (std::uint32_t{e.y} << 2) | (std::uint32_t{e.polarity} << 1) |
                    (valid ? 1u : 0u));
  put_le32(out, static_cast<std::uint32_t>(e.t & 0x7FFF'FFFF));
}

/// An IMU6 event: info (valid), time, accel x, y, z in g, gyro x, y, z in deg/s, temperature.
inline void put_imu6(std::string& out, const ImuSample& s, double g = 9.81, float temperature = 25.0f) {
  put_le32(out, 1u);
  put_le32(out, static_cast<std::uint32_t>(s.t & 0x7FFF'FFFF));
  const double deg = 180.0 / std::numbers::pi;
  for (const double a : {s.ax, s.ay, s.az}) put_le_float(out, static_cast<float>(a / g));
  for (const double w : {s.gx, s.gy, s.gz}) put_le_float(out, static_cast<float>(w * deg));
  put_le_float(out, temperature);
}

/// Polarity packets of up to `per_packet` events (a new one where the overflow, t >> 31,
/// changes) and IMU6 packets, one per overflow value, of source 1.
inline std::string aedat31_file(const std::string& device, const EventBuffer& events,
                                const std::vector<ImuSample>& imu = {}, std::size_t per_packet = 4096) {
  std::string out = aedat31_header(device);
  std::size_t i = 0;
  while (i < events.size()) {
    const std::int64_t overflow = events[i].t >> 31;
    std::size_t end = i;
    while (end < events.size() && end - i < per_packet && (events[end].t >> 31) == overflow) ++end;
    const int n = static_cast<int>(end - i);
    put_packet_header(out, 1, 1, 8, static_cast<int>(overflow), n, n, n);
    for (; i < end; ++i) put_polarity(out, events[i]);
  }
  std::size_t j = 0;
  while (j < imu.size()) {
    const std::int64_t overflow = imu[j].t >> 31;
    std::size_t end = j;
    while (end < imu.size() && (imu[end].t >> 31) == overflow) ++end;
    const int n = static_cast<int>(end - j);
    put_packet_header(out, 3, 1, 36, static_cast<int>(overflow), n, n, n);
    for (; j < end; ++j) put_imu6(out, imu[j]);
  }
  return out;
}

}  // namespace evalt::test
