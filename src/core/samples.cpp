#include "evalt/core/samples.hpp"

#include <cmath>
#include <cstdint>
#include <string>

#include "evalt/core/error.hpp"

namespace evalt {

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
