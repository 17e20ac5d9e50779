#pragma once
/// @file
/// A recording with several sensor streams (a ROS bag, a DV or jAER file with its IMU) turned
/// into the files of a flight folder, so that every command that takes a flight folder reads it.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "evalt/io/events/event_file.hpp"

namespace evalt {

/// What `write_recording_folder` wrote.
struct RecordingFolderSummary {
  std::int64_t events = 0, imu_samples = 0, poses = 0;
  /// `imu.csv`, `poses.csv`: left in `dir` by an earlier conversion, removed as this recording
  /// has no such samples.
  std::vector<std::string> removed;
};

/// Writes into `dir` (made if missing) the recording's events as `events.aedat4` (its IMU in
/// the file's IMU stream too), `imu.csv` when it has IMU samples and `poses.csv` (see
/// `write_pose_csv`) when it has poses. A recording holds no camera calibration and no
/// airspeed: `camera.yaml` and `telemetry.csv` are left to add. Streams the events in constant
/// memory; every file appears complete or not at all, and a folder made for a conversion that
/// fails is removed. An `imu.csv` or `poses.csv` already in `dir` that this recording has no
/// samples for is removed. `conversion` says how the recording is
/// read (its compression names the AEDAT4 output's). Throws `InputError` and `ConfigError`.
RecordingFolderSummary write_recording_folder(const std::filesystem::path& in, const std::filesystem::path& dir,
                                              const EventFileConversion& conversion = {});

}  // namespace evalt
