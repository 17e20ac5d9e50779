#include "evalt/core/samples.hpp"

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

}  // namespace evalt
