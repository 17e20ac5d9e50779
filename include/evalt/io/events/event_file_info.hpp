#pragma once
/// @file
/// A summary of an event file, as `evalt info` prints it.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

namespace evalt {

/// One stream of an AEDAT4 file, as `evalt info` lists it.
struct EventFileStream {
  std::int32_t id = 0;
  std::string name, type;
  cv::Size resolution{0, 0};
  std::int64_t packets = 0;
  std::int64_t elements = -1;  ///< -1 when unknown (no data table and not decoded)
};

struct EventFileInfo {
  std::string format;                    ///< "csv" (t,x,y,p in us), "txt" (t x y p in seconds) or "aedat4"
  std::string compression;               ///< "none" for text files
  std::vector<EventFileStream> streams;  ///< AEDAT4 only
  bool data_table = false;               ///< AEDAT4: the counts and times came from the file data table
  std::int64_t packets = 0;              ///< AEDAT4: packets of all streams
  std::int64_t imu_samples = 0;
  cv::Size resolution{0, 0};  ///< declared by the file, else the bounding box of the events seen
  bool resolution_declared = false;
  std::int64_t event_count = 0;
  std::int64_t on_count = 0;  ///< events of polarity ON; -1 when not decoded
  std::int64_t first_t = 0;   ///< microseconds; meaningful only when event_count > 0
  std::int64_t last_t = 0;    ///< microseconds
  /// AEDAT4 read with salvage: how much was read and what was not whole; empty when whole.
  std::string salvaged;

  /// last_t - first_t, seconds.
  double duration_s() const noexcept {
    // In doubles: times from an undecoded table may span all of int64.
    return event_count > 0 ? (static_cast<double>(last_t) - static_cast<double>(first_t)) * 1e-6 : 0.0;
  }
  /// Mean rate, million events per second; 0 when the duration is 0.
  double mean_meps() const noexcept {
    const double d = duration_s();
    return d > 0 ? double(event_count) / d * 1e-6 : 0.0;
  }
};

/// `describe_event_file`'s choices.
struct EventFileInfoOptions {
  /// AEDAT4: decode every event and IMU packet (checking it against the data table) rather
  /// than report the table's counts and times unchecked.
  bool decode = false;
  /// AEDAT4: describe what is whole of a truncated or damaged file (always decoding), and say
  /// in `salvaged` what was not.
  bool salvage = false;
};

/// Describes a file. Text files are read once (streaming, constant memory). AEDAT4 files are
/// described from their data table without decoding any packet, unless decoding is asked for
/// or there is no table, in which case every event packet is decoded (and validated).
/// Throws `InputError` on bad input; before reading a file not named .aedat4 as text, on a
/// device (/dev/zero would read without end), a PX4 ULog or an AEDAT file by its first bytes,
/// or a NUL byte among the first 4 KiB (binary), each named as what it is.
EventFileInfo describe_event_file(const std::filesystem::path& path, EventFileInfoOptions options = {});

/// The description as `evalt info` prints it for people, one item per line.
std::string event_file_info_text(const std::string& file, const EventFileInfo& info);
/// The description as a JSON object: `file, format, compression, data_table, packets, width,
/// height, resolution_declared, events, on_events, first_t_us, last_t_us, duration_s,
/// mean_meps, imu_samples`, `salvaged` (null when whole) and `streams`, a list of objects with `id, name, type, width,
/// height, packets, elements`.
std::string event_file_info_json(const std::string& file, const EventFileInfo& info);

}  // namespace evalt
