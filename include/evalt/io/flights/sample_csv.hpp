#pragma once
/// @file
/// Readers and writers for the contract's IMU, telemetry and ground-truth CSV files.
///
/// Every file starts with a header naming its columns; columns are found by name, so their
/// order is free and unknown columns are ignored. Lines starting with `#` are comments.
/// Timestamps are integer microseconds and must not decrease. Any problem throws
/// `InputError` naming the file, the line and what was expected. Writers produce the files
/// under their final name only when complete.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "evalt/core/sample_source.hpp"
#include "evalt/core/samples.hpp"
#include "evalt/io/text/headered_csv.hpp"

namespace evalt {

/// Streams one of the files below a row at a time, in constant memory (`Sample`:
/// `ImuSample`, `TelemetrySample` or `GroundTruthSample`), mapping every timestamp through
/// `clock` (another recorder's clock onto the events').
template <class Sample>
class SampleCsvReader final : public SampleSource<Sample> {
public:
  /// Opens `path` and reads its header. Throws `InputError`.
  explicit SampleCsvReader(const std::filesystem::path& path, ClockMap clock = {});
  /// The next row; nullptr at the end. Throws `InputError` at a bad row (a value beyond
  /// `SampleLimits`, or a timestamp a day or more past the previous row's, included),
  /// `ConfigError` when the clock map takes a timestamp out of the int64 range.
  const Sample* next() override;
  const std::string& name() const noexcept { return csv_.name(); }

private:
  HeaderedCsvReader csv_;
  ClockMap clock_;
  Sample sample_{};
  std::optional<std::int64_t> last_t_;  ///< the previous row's time as the file gives it
};
extern template class SampleCsvReader<ImuSample>;
extern template class SampleCsvReader<TelemetrySample>;
extern template class SampleCsvReader<GroundTruthSample>;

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
/// `t,px,py,pz,qx,qy,qz,qw`: poses in their world frame (metres; the body-to-world quaternion).
void write_pose_csv(const std::filesystem::path& path, std::span<const PoseSample> samples);

}  // namespace evalt
