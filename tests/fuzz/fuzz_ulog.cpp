// Fuzz target: PX4 ULog files, through the reader, `evalt info`'s description and the mapping
// to evalt's samples (default topics, and the gyro-only IMU with every GPS fix taken as RTK).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "evalt/core/error.hpp"
#include "evalt/io/ulog.hpp"
#include "evalt/io/ulog_flight.hpp"
#include "fuzz_input.hpp"

using evalt::fuzz::check_ordered;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = evalt::fuzz::write_input(data, size, ".ulg");
  try {
    const evalt::UlogInfo info = evalt::describe_ulog(path);
    (void)evalt::ulog_info_text("f.ulg", info);
    (void)evalt::ulog_info_json("f.ulg", info);
  } catch (const evalt::InputError&) {}
  evalt::UlogMapping gyro_only;
  gyro_only.imu_topic = "vehicle_angular_velocity";
  gyro_only.min_rtk_fix = 0;
  gyro_only.ground_alt_m = 0.0;
  for (const evalt::UlogMapping& mapping : {evalt::UlogMapping{}, gyro_only}) {
    try {
      const evalt::UlogFlight flight = evalt::read_ulog_flight(path, mapping);
      check_ordered(flight.logs.imu);
      check_ordered(flight.logs.telemetry);
      check_ordered(flight.logs.truth);
    } catch (const evalt::InputError&) {
    } catch (const evalt::ConfigError&) {  // RTK truth without a ground altitude
    }
  }
  return 0;
}
