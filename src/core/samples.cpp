#include "evalt/core/samples.hpp"

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "evalt/core/error.hpp"

namespace evalt {

namespace {

/// "name value unit is beyond +-bound" when |value| > bound, appended to `out` (the first only).
void check(std::string& out, const char* name, double value, double bound, const char* unit) {
  if (!out.empty() || std::abs(value) <= bound) return;
  out = std::string(name) + " " + number_text(value) + " " + unit + " is beyond +-" + number_text(bound);
}

}  // namespace

std::string implausible(const ImuSample& s) {
  std::string why;
  for (const auto& [name, v] : {std::pair{"gx", s.gx}, {"gy", s.gy}, {"gz", s.gz}}) {
    check(why, name, v, SampleLimits::max_gyro_rad_s, "rad/s");
  }
  for (const auto& [name, v] : {std::pair{"ax", s.ax}, {"ay", s.ay}, {"az", s.az}}) {
    check(why, name, v, SampleLimits::max_accel_m_s2, "m/s^2");
  }
  return why;
}

std::string implausible(const TelemetrySample& s) {
  std::string why;
  check(why, "roll", s.roll, SampleLimits::max_roll_rad, "rad");
  check(why, "pitch", s.pitch, SampleLimits::max_pitch_rad, "rad");
  if (s.yaw) check(why, "yaw", *s.yaw, SampleLimits::max_yaw_rad, "rad");
  check(why, "airspeed", s.airspeed, SampleLimits::max_speed_m_s, "m/s");
  const std::optional<double> speeds[] = {s.groundspeed, s.vn, s.ve, s.vd};
  const char* names[] = {"groundspeed", "vn", "ve", "vd"};
  for (int i = 0; i < 4; ++i) {
    if (speeds[i]) check(why, names[i], *speeds[i], SampleLimits::max_speed_m_s, "m/s");
  }
  return why;
}

std::string implausible(const GroundTruthSample& s) {
  if (s.altitude >= SampleLimits::min_altitude_m && s.altitude <= SampleLimits::max_altitude_m) return {};
  return "altitude " + number_text(s.altitude) + " m is outside " + number_text(SampleLimits::min_altitude_m) +
         ".." + number_text(SampleLimits::max_altitude_m) + " m above the ground";
}

std::int64_t shifted_time(std::int64_t t, std::int64_t offset_us) {
  std::int64_t out = 0;
  if (__builtin_add_overflow(t, offset_us, &out)) {
    throw ConfigError("time offset " + std::to_string(offset_us) + " us takes timestamp " + std::to_string(t) +
                      " us out of range");
  }
  return out;
}

void shift_times(FlightLogs& logs, std::int64_t offset_us) {
  // Check all three before changing any, so that an error leaves the logs as they were.
  check_shift(logs.imu, offset_us);
  check_shift(logs.telemetry, offset_us);
  check_shift(logs.truth, offset_us);
  shift_times(logs.imu, offset_us);
  shift_times(logs.telemetry, offset_us);
  shift_times(logs.truth, offset_us);
}

std::int64_t ClockMap::operator()(std::int64_t t) const {
  if (!(std::abs(drift_ppm) <= 1000)) {
    throw ConfigError("clock drift " + std::to_string(drift_ppm) + " ppm is out of range (at most 1000)");
  }
  if (drift_ppm == 0) return shifted_time(t, offset_us);
  // In long double (a 64-bit mantissa; quad precision on aarch64): far from the anchor the
  // distance neither overflows nor loses the microseconds that keep the order of times, as
  // with |drift| <= 1e-3 one us more moves the rounded term by at most -1.
  const long double since = static_cast<long double>(t) - static_cast<long double>(anchor_us);
  const auto drift = static_cast<std::int64_t>(std::llroundl(static_cast<long double>(drift_ppm) * 1e-6L * since));
  std::int64_t out = 0;
  if (__builtin_add_overflow(t, offset_us, &out) || __builtin_add_overflow(out, drift, &out)) {
    throw ConfigError("time offset " + std::to_string(offset_us) + " us and drift " + std::to_string(drift_ppm) +
                      " ppm take timestamp " + std::to_string(t) + " us out of range");
  }
  return out;
}

void map_times(FlightLogs& logs, const ClockMap& clock) {
  const auto check = [&](const auto& samples) {
    if (!samples.empty()) clock(samples.front().t), clock(samples.back().t);
  };
  check(logs.imu);
  check(logs.telemetry);
  check(logs.truth);
  map_times(logs.imu, clock);
  map_times(logs.telemetry, clock);
  map_times(logs.truth, clock);
}

}  // namespace evalt
