#pragma once
/// @file
/// Readers and writers for the contract's IMU, telemetry and ground-truth CSV files.
///
/// Every file starts with a header naming its columns; columns are found by name, so their
/// order is free and unknown columns are ignored. Lines starting with `#` are comments.
/// Timestamps are integer microseconds and must not decrease. Any problem throws
/// `InputError` naming the file, the line and what was expected. Writers produce the files
/// under their final name only when complete.

#include <filesystem>
#include <span>
#include <vector>

#include "evalt/core/samples.hpp"

namespace evalt {

/// `t,gx,gy,gz,ax,ay,az`: us; rad/s; m/s^2; in the IMU's own frame.
std::vector<ImuSample> read_imu_csv(const std::filesystem::path& path);
/// `t,airspeed,roll,pitch` and optionally `yaw,groundspeed` (an empty field means absent).
std::vector<TelemetrySample> read_telemetry_csv(const std::filesystem::path& path);
/// `t,altitude` and optionally `phase`.
std::vector<GroundTruthSample> read_ground_truth_csv(const std::filesystem::path& path);

void write_imu_csv(const std::filesystem::path& path, std::span<const ImuSample> samples);
/// Writes the optional columns only when some sample has them.
void write_telemetry_csv(const std::filesystem::path& path, std::span<const TelemetrySample> samples);
/// Writes `phase` only when some sample has one.
void write_ground_truth_csv(const std::filesystem::path& path, std::span<const GroundTruthSample> samples);

}  // namespace evalt
