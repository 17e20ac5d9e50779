#pragma once
/// @file
/// A PX4 ULog as a flight's sensor logs: telemetry, IMU and ground truth on the autopilot's
/// clock (microseconds since boot), and `evalt info`'s description of the log.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "evalt/core/samples.hpp"
#include "evalt/io/logs/ulog.hpp"

namespace evalt {

/// Where the ground truth comes from.
enum class UlogTruthSource {
  automatic,  ///< RTK GPS where the log has RTK fixes, else the downward lidar, else none
  rtk,        ///< GPS samples with an RTK fix, minus the ground's altitude
  lidar,      ///< a downward `distance_sensor`, corrected for the tilt
  none,
};

std::string_view to_string(UlogTruthSource s) noexcept;

/// GPS and home altitudes (above mean sea level) outside these bounds are damage, not truth:
/// the lowest land is the Dead Sea's shore at -430 m, and 100 km is the edge of space (the
/// Kármán line). Such samples are left out and counted, as samples that are not finite are. m.
inline constexpr double min_plausible_altitude_m = -1'000;
inline constexpr double max_plausible_altitude_m = 100'000;

/// Which topics and fields give evalt's samples (PX4's names since v1.12), each overridable.
struct UlogMapping {
  /// The multi-instance id read for every topic, unless a topic below is given as `name:N`
  /// (e.g. `airspeed_validated:1` for a second airspeed sensor).
  int instance = 0;
  /// Telemetry rows at the attitude's times, within the airspeed's time span.
  std::string attitude_topic = "vehicle_attitude";           ///< `q[0..3]`: w, x, y, z, body FRD to NED
  std::string airspeed_topic = "airspeed_validated";         ///< interpolated linearly
  std::string airspeed_field = "true_airspeed_m_s";          ///< true airspeed, m/s
  std::string groundspeed_topic = "vehicle_local_position";  ///< |(vx, vy)|, m/s; optional
  /// Airspeed and ground speed are interpolated between samples at most this far apart: across
  /// a longer dropout the telemetry has a gap too, as the log does, instead of a guess. Logging
  /// profiles write airspeed as rarely as every 2 s, us.
  std::int64_t max_gap_us = 5'000'000;
  /// `sensor_combined` (`gyro_rad[3]`, `accelerometer_m_s2[3]`) or `vehicle_angular_velocity`
  /// (`xyz[3]`, no accelerometer: 0), body FRD.
  std::string imu_topic = "sensor_combined";
  /// `gyro_bias[3]`, the EKF's in-run gyro bias (rad/s, body FRD), subtracted from an IMU topic
  /// with `gyro_rad` (PX4 leaves it in `sensor_combined`; `vehicle_angular_velocity` has it
  /// taken out already): interpolated linearly, held before its first and after its last
  /// sample. Empty: nothing subtracted.
  std::string gyro_bias_topic = "estimator_sensor_bias";
  UlogTruthSource truth = UlogTruthSource::automatic;
  /// `fix_type` and `alt` (mm above mean sea level; PX4 from v1.15: `altitude_msl_m`, m)
  std::string gps_topic = "vehicle_gps_position";
  int min_rtk_fix = 5;                 ///< 5: RTK float, 6: RTK fixed
  std::optional<double> ground_alt_m;  ///< the ground's altitude; unset: `home_position.alt`
  std::string home_topic = "home_position";
  std::string lidar_topic = "distance_sensor";  ///< `current_distance`, m; `orientation` 25 (down) when present
};

/// A ULog read as sensor logs, with what the mapping found.
struct UlogFlight {
  FlightLogs logs;  ///< the autopilot's clock
  UlogTruthSource truth_source = UlogTruthSource::none;
  /// GPS samples, and those with an RTK fix (whose altitude may still be left out: `bad_altitudes`)
  std::int64_t gps_samples = 0, rtk_samples = 0;
  std::optional<double> ground_alt_m;  ///< as used for RTK truth
  std::string truncation;              ///< the reader's, when the log was cut off
  std::int64_t out_of_order = 0;       ///< data messages skipped: their time ran back
  std::int64_t time_jumps = 0;         ///< data messages skipped: their time jumped a day ahead
  std::int64_t unknown_messages = 0;   ///< of a type the format does not define, skipped
  /// The EKF's gyro bias samples subtracted from the IMU's rates (0: none), and their mean,
  /// rad/s, body FRD.
  std::int64_t gyro_bias_samples = 0;
  std::array<double, 3> mean_gyro_bias{};
  /// GPS samples with an RTK fix, and home positions, whose altitude is not finite or outside
  /// `min_plausible_altitude_m`..`max_plausible_altitude_m`: left out.
  std::int64_t bad_altitudes = 0;
  /// UTC minus the log's clock from `time_utc_usec` of the GPS topic (the median over its
  /// samples); unset without GPS time.
  std::optional<std::int64_t> utc_offset_us;
};

/// Reads `path` through `mapping`. Samples that are not finite, altitudes beyond the plausible
/// ones, and quaternions that are not rotations, are skipped. Truth topics are read only for
/// the truth asked for (`automatic`: whichever the log has). Throws `InputError` (a damaged
/// log, a topic or field the mapping needs that the log lacks, RTK or lidar truth asked for
/// and absent) or `ConfigError` (RTK truth without a ground altitude).
UlogFlight read_ulog_flight(const std::filesystem::path& path, const UlogMapping& mapping = {});
/// What a user must be told of a log that was read (cut off, messages skipped), one line
/// each, without the file's name.
std::vector<std::string> ulog_warnings(const UlogFlight& flight);

/// One topic instance of a log.
struct UlogTopicInfo {
  std::string topic;
  int instance = 0;
  std::int64_t samples = 0;
  std::int64_t first_us = 0, last_us = 0;
};

/// What `evalt info` says of a ULog.
struct UlogInfo {
  int version = 0;
  std::int64_t start_us = 0;
  std::int64_t file_bytes = 0;
  std::int64_t first_us = 0, last_us = 0;    ///< of the data messages
  std::vector<UlogTopicInfo> topics;         ///< by name, then instance
  std::vector<UlogValue> info;               ///< information messages (not multi)
  std::vector<std::string> multi_info_keys;  ///< of the multi-information values, in order
  std::vector<UlogValue> parameters;         ///< as the log starts (`UlogReader::parameters`)
  std::int64_t parameters_left_out = 0;      ///< `UlogReader::parameters_left_out`
  std::int64_t parameter_changes = 0;
  /// "[t us] text", the first `max_logged_strings` or `max_logged_string_bytes` of them: a log
  /// of nothing but strings must not fill the memory (a 195 MB one took 504 MB).
  std::vector<std::string> logged_strings;
  std::int64_t logged_strings_left_out = 0;  ///< those after the first kept ones
  std::int64_t dropouts = 0, dropout_ms = 0;
  std::int64_t unknown_messages = 0;
  bool appended_data = false;
  std::int64_t airspeed_samples = 0;  ///< of `airspeed_validated`
  std::int64_t gps_samples = 0, rtk_samples = 0;
  int min_fix = -1, max_fix = -1;
  /// UTC minus the autopilot's clock, from `vehicle_gps_position.time_utc_usec` (the median
  /// over its samples); unset when the log has no GPS time.
  std::optional<std::int64_t> utc_offset_us;
  std::string truncation;
  std::int64_t out_of_order = 0;  ///< data messages skipped: their time ran back
  std::int64_t time_jumps = 0;    ///< data messages skipped: their time jumped a day ahead
};

/// How many logged strings `describe_ulog` keeps, and how many bytes of them (each is at most
/// 64 KiB; a real log has a few hundred short ones).
inline constexpr std::size_t max_logged_strings = 4096;
inline constexpr std::size_t max_logged_string_bytes = std::size_t{1} << 20;

/// Reads the whole log once. Throws `InputError`.
UlogInfo describe_ulog(const std::filesystem::path& path);
std::string ulog_info_text(const std::string& file, const UlogInfo& info);
std::string ulog_info_json(const std::string& file, const UlogInfo& info);

/// True when `path` names a ULog file (by its `.ulg` extension).
bool is_ulog_path(const std::filesystem::path& path);

}  // namespace evalt
