#pragma once
/// @file
/// Sample types of the other sensors: IMU, flight-controller telemetry and ground truth.
/// Timestamps follow the convention of `evalt/core/event.hpp` (int64 microseconds).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace evalt {

/// One IMU sample, in the IMU's own frame (its rotation into the camera frame is part of the
/// camera configuration, `R_cam_imu`).
struct ImuSample {
  std::int64_t t = 0;             ///< microseconds
  double gx = 0, gy = 0, gz = 0;  ///< angular rate, rad/s
  double ax = 0, ay = 0, az = 0;  ///< specific force, m/s^2
};

/// One flight-controller telemetry sample.
/// Airspeed is along the body x axis: it ignores angle of attack, sideslip and wind; a
/// ground-speed source, when the log has one, is kept in `groundspeed`.
struct TelemetrySample {
  std::int64_t t = 0;                                ///< microseconds
  double airspeed = 0;                               ///< m/s
  double roll = 0;                                   ///< rad, right wing down positive
  double pitch = 0;                                  ///< rad, nose up positive
  std::optional<double> yaw = std::nullopt;          ///< rad, clockwise from north seen from above
  std::optional<double> groundspeed = std::nullopt;  ///< m/s
  /// Ground velocity, m/s, north-east-down (PX4's vehicle_local_position vx, vy, vz): with
  /// `yaw` it gives the camera's velocity without the thesis' assumption that the aircraft
  /// flies along its nose through still air.
  std::optional<double> vn = std::nullopt, ve = std::nullopt, vd = std::nullopt;
  bool has_ground_velocity() const noexcept { return yaw && vn && ve && vd; }
};

/// One ground-truth (RTK GPS) sample.
struct GroundTruthSample {
  std::int64_t t = 0;      ///< microseconds
  double altitude = 0;     ///< metres above the ground below the camera
  std::string phase = {};  ///< flight phase (cruise, descent, climb, turn, landing) or empty
};

/// One pose of a body in a world frame, as a dataset's ground truth or a bag's pose topic gives
/// it: the body's position and its orientation (the rotation from body to world axes).
struct PoseSample {
  std::int64_t t = 0;                  ///< microseconds
  double px = 0, py = 0, pz = 0;       ///< position in the world frame, metres
  double qx = 0, qy = 0, qz = 0, qw = 1;  ///< unit quaternion, body to world (Hamilton, as ROS)
};

/// One distance measurement of a range finder (a downward lidar), as a ROS `sensor_msgs/Range`.
struct RangeSample {
  std::int64_t t = 0;  ///< microseconds
  double range = 0;    ///< metres
};

/// The sensor logs of one flight, beside its events: what a flight folder's CSV files hold
/// and what the simulator samples. Each is ordered by time.
struct FlightLogs {
  std::vector<ImuSample> imu;
  std::vector<TelemetrySample> telemetry;
  std::vector<GroundTruthSample> truth;  ///< empty when the flight has no ground truth
};

/// What the sensors can physically report. A value beyond these is damage or a unit slip
/// (degrees logged as radians, millimetres as metres), never a flight: a file reader refuses
/// it, and a live link drops and counts it. Each bound is wide of any real airframe's, so that
/// no real log trips it.
struct SampleLimits {
  static constexpr double max_roll_rad = 3.14159265358979323846;        ///< |roll| <= pi
  static constexpr double max_pitch_rad = 3.14159265358979323846 / 2;   ///< |pitch| <= pi/2
  static constexpr double max_yaw_rad = 2 * 3.14159265358979323846;     ///< |yaw| <= 2 pi (0..2 pi or +-pi)
  static constexpr double max_gyro_rad_s = 70;         ///< 4,000 deg/s: the widest MEMS gyro range is 2,000-4,000
  static constexpr double max_accel_m_s2 = 2000;       ///< about 200 g: MEMS accelerometers end at 16-32 g
  static constexpr double max_speed_m_s = 400;         ///< airspeed, ground speed, each velocity axis
  static constexpr double min_altitude_m = -1000;      ///< truth above the ground: below the Dead Sea's depth
  static constexpr double max_altitude_m = 100'000;    ///< truth above the ground: the Karman line
  /// Two consecutive samples of one sensor log further apart than a day are a damaged
  /// timestamp (a clock jump of years), not a gap in one flight.
  static constexpr std::int64_t max_gap_us = 86'400'000'000;
};

/// Empty when every value of `s` lies within `SampleLimits`, else what does not, naming the
/// value and its bound ("roll 1e+30 rad is beyond +-3.14159").
std::string implausible(const ImuSample& s);
std::string implausible(const TelemetrySample& s);
std::string implausible(const GroundTruthSample& s);

/// `t + offset_us`; throws `ConfigError` naming both when the sum leaves the int64 range.
std::int64_t shifted_time(std::int64_t t, std::int64_t offset_us);

/// Adds `offset_us` to every timestamp of the logs (another clock's offset to the events').
/// Throws `ConfigError` (and changes nothing) when a timestamp would leave the int64 range.
void shift_times(FlightLogs& logs, std::int64_t offset_us);

/// One recorder's clock mapped onto the events': `t + offset_us + drift_ppm 1e-6 (t - anchor_us)`.
/// Two recorders' oscillators differ by tens of ppm, and 20 ppm is 20 ms after 1,000 s: more
/// than a slice's worth on a long flight, so one offset is not enough.
struct ClockMap {
  std::int64_t offset_us = 0;  ///< at `anchor_us`
  double drift_ppm = 0;        ///< |drift| <= 1000: the map keeps the order of times
  std::int64_t anchor_us = 0;  ///< on the mapped clock
  /// Throws `ConfigError` when the result leaves the int64 range.
  std::int64_t operator()(std::int64_t t) const;
};
/// Maps every timestamp of the logs through `clock`; throws `ConfigError` (and changes
/// nothing) when one would leave the int64 range or the drift is out of range.
void map_times(FlightLogs& logs, const ClockMap& clock);

/// Throws like `shifted_time` when shifting the (time-ordered) `samples` would overflow: the
/// two ends bound every sum.
template <class Sample>
void check_shift(const std::vector<Sample>& samples, std::int64_t offset_us) {
  if (samples.empty()) return;
  shifted_time(samples.front().t, offset_us);
  shifted_time(samples.back().t, offset_us);
}
/// The same for one log.
template <class Sample>
void shift_times(std::vector<Sample>& samples, std::int64_t offset_us) {
  check_shift(samples, offset_us);
  for (auto& s : samples) s.t += offset_us;
}
/// The same for one log.
template <class Sample>
void map_times(std::vector<Sample>& samples, const ClockMap& clock) {
  if (clock.drift_ppm == 0) return shift_times(samples, clock.offset_us);
  if (!samples.empty()) clock(samples.front().t), clock(samples.back().t);  // the ends bound the rest
  for (auto& s : samples) s.t = clock(s.t);
}

}  // namespace evalt
