#pragma once
/// @file
/// Which reader an event recording needs, told by its first bytes: a file's name says little
/// (`.aedat` is jAER's 2.0 and 3.1 alike, `.raw` is any of three Prophesee encodings, `.bag`
/// could be anything), while every binary format evalt reads opens with its own magic.

#include <filesystem>
#include <string_view>

namespace evalt {

enum class EventFileFormat {
  text,           ///< CSV (t,x,y,p in microseconds) or TXT (t x y p in seconds)
  aedat4,         ///< iniVation DV: `#!AER-DAT4.0`
  jaer_aedat,     ///< jAER and libcaer: `#!AER-DAT2.0`, `#!AER-DAT3.1`
  prophesee_raw,  ///< Prophesee RAW: `%` header lines, then EVT 2.0, 2.1 or 3.0 words
  prophesee_dat,  ///< Prophesee DAT: `% Data file containing Event2D events`
  ros1_bag,       ///< `#ROSBAG V2.0`
  mcap,           ///< ROS 2 MCAP: `\x89MCAP0\r\n`
  ros2_sqlite,    ///< ROS 2 SQLite3: a `.db3` file, or a bag folder with `metadata.yaml`
};

/// The format's name as `evalt info` prints it ("text", "aedat4", "jaer-aedat", ...).
std::string_view to_string(EventFileFormat format) noexcept;

/// The format of `path`, by its first bytes (a folder: a ROS 2 bag folder). Throws
/// `InputError` for what no event reader should read, each named as what it is: a device
/// (/dev/zero would read without end), a folder that is no bag, a PX4 ULog, a ROS bag of a
/// version other than 2.0, an AEDAT of a version evalt does not read, and binary bytes (a NUL
/// among the first 4 KiB) with no magic evalt knows. A file that does not open is left to the
/// reader, which names why.
EventFileFormat detect_event_file_format(const std::filesystem::path& path);

/// Throws `ConfigError` when a topic is named for a recording that is no ROS bag: the choice
/// would be ignored.
void check_topics_are_for_a_bag(EventFileFormat format, std::string_view events_topic, std::string_view imu_topic,
                                std::string_view pose_topic);

}  // namespace evalt
