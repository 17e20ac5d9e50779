// Fuzz target: PX4 ULog files, through the reader, `evalt info`'s description and the mapping
// to evalt's samples (default topics, and the gyro-only IMU with every GPS fix taken as RTK).
// Beyond not crashing, what a hostile log must not get past: the description's bounds (so many
// parameters, each once; so many logged strings) and truth only from plausible altitudes.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string_view>

#include "evalt/core/error.hpp"
#include "evalt/io/logs/ulog.hpp"
#include "evalt/io/logs/ulog_flight.hpp"
#include "fuzz_input.hpp"

using evalt::fuzz::check_ordered;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = evalt::fuzz::write_input(data, size, ".ulg");
  try {
    const evalt::UlogInfo info = evalt::describe_ulog(path);
    std::set<std::string_view> names;
    for (const evalt::UlogValue& v : info.parameters) {
      if (!names.insert(v.name).second) std::abort();  // text and JSON would differ on it
    }
    if (info.parameters.size() > evalt::max_ulog_parameters || info.logged_strings.size() > evalt::max_logged_strings)
      std::abort();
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
      // Each truth sample is a plausible altitude minus a plausible ground (or 0).
      const double span = evalt::max_plausible_altitude_m - evalt::min_plausible_altitude_m;
      for (const auto& s : flight.logs.truth) {
        if (flight.truth_source == evalt::UlogTruthSource::rtk && !(std::abs(s.altitude) <= span)) std::abort();
      }
    } catch (const evalt::InputError&) {
    } catch (const evalt::ConfigError&) {  // RTK truth without a ground altitude
    }
  }
  return 0;
}
