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

/// One topic of a ROS bag, as `evalt info` lists it.
struct EventFileTopic {
  std::string name, type;
  std::int64_t messages = -1;  ///< -1 when the bag does not say
  std::string role;            ///< what evalt reads it as: "events", "imu", "pose", "range", or "" (not read)
};

/// Something a reader skips, counted: "APS samples", "external triggers", "frames".
struct EventFileSkipped {
  std::string what;
  std::int64_t count = 0;
};

struct EventFileInfo {
  /// "csv" (t,x,y,p in us), "txt" (t x y p in seconds), "aedat4", "aedat2.0", "aedat3.1",
  /// "evt2.0", "evt2.1", "evt3.0", "dat", "ros1-bag", "mcap" or "ros2-sqlite"
  std::string format;
  std::string compression;               ///< "none" for text files
  std::string device;                    ///< the camera the file names (jAER, Prophesee), else empty
  std::vector<EventFileStream> streams;  ///< AEDAT4 only
  std::vector<EventFileTopic> topics;    ///< ROS bags only
  /// ROS bags: where message times come from ("header stamp"); empty for other formats.
  std::string time_source;
  /// AEDAT4: the counts and times came from the file data table; ROS bags: the topics' counts
  /// came from the bag's index or summary (false: a scan of a bag cut off before its index).
  bool data_table = false;
  std::int64_t packets = 0;  ///< AEDAT4: packets of all streams
  std::int64_t imu_samples = 0;
  std::int64_t pose_samples = 0;   ///< ROS bags: poses of the pose topic
  std::int64_t range_samples = 0;  ///< ROS bags: ranges of the range topic
  std::vector<EventFileSkipped> skipped;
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
  /// The binary formats: describe what is whole of a truncated or damaged file (always
  /// decoding), and say in `salvaged` what was not.
  bool salvage = false;
  /// ROS bags: the topics to read, as `EventFileOptions`' (empty: found by type).
  std::string events_topic = {}, imu_topic = {}, pose_topic = {};
  /// AEDAT4 and text: threads that decode ahead, as `EventFileOptions::io_threads`.
  int io_threads = 1;
};

/// Describes a recording of any format `EventFileReader` reads, told by its first bytes (see
/// `detect_event_file_format`, whose refusals it shares). AEDAT4 files are described from
/// their data table without decoding any packet, unless decoding is asked for or there is no
/// table. Every other format is decoded (and validated) in one streaming pass, in constant
/// memory. Throws `InputError` on bad input, `ConfigError` on a bag's ambiguous topics.
EventFileInfo describe_event_file(const std::filesystem::path& path, EventFileInfoOptions options = {});

/// The description as `evalt info` prints it for people, one item per line.
std::string event_file_info_text(const std::string& file, const EventFileInfo& info);
/// The description as a JSON object: `file, format, compression, device, data_table, packets,
/// width, height, resolution_declared, events, on_events, first_t_us, last_t_us, duration_s,
/// mean_meps, imu_samples, pose_samples, range_samples, time_source`, `salvaged` (null when
/// whole), `streams` (objects with `id, name, type, width, height, packets, elements`),
/// `topics` (objects with `name, type, messages, role`) and `skipped` (objects with `what,
/// count`).
std::string event_file_info_json(const std::string& file, const EventFileInfo& info);

}  // namespace evalt
