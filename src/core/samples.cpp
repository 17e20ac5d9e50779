#include "evalt/core/samples.hpp"

namespace evalt {

void shift_times(FlightLogs& logs, std::int64_t offset_us) noexcept {
  for (auto& s : logs.imu) s.t += offset_us;
  for (auto& s : logs.telemetry) s.t += offset_us;
  for (auto& s : logs.truth) s.t += offset_us;
}

}  // namespace evalt
